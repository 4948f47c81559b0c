//! A confirming view aimed at one reported point (issue 26: verified finds).
//!
//! When a look reports the target once and no other of its views sees it again, the sighting
//! is to be settled where it was made: one more view, looking straight at the reported point,
//! from a pose other than the reporting view's. [`Planner::aimed_view`] plans it with the
//! planner's own checks:
//!
//! 1. **Chassis candidates** as for a plan (step 2 of [`crate::plan`]): free, reachable floor
//!    [`crate::PlanConfig::chassis_min_m`] to [`crate::PlanConfig::chassis_max_m`] from the
//!    carrier's box (over the whole map when the window cuts the ring off), where the arm at
//!    home keeps the margin; for the inside of an openable carrier only those within
//!    [`godhs_robot::OPEN_REACH_M`] of its front (the executor opens it from there).
//! 2. **Camera positions** on spheres round the point ([`AIM_DISTANCES_M`], elevations
//!    [`AIM_ELEVATIONS_DEG`] above the horizontal, every [`AIM_AZIMUTH_STEP_DEG`]), kept when the
//!    camera is in free space, the ray to the point strikes no solid, it lies at least
//!    [`AIM_APART_M`] from the reporting camera (a different pose), and some chassis candidate
//!    passes the geometric reachability test with neither camera nor wrist inside its base.
//! 3. **Order**: least miss probability by the detector model (distance and incidence; the
//!    hidden share is not known before the picture), then the shortest drive from the start.
//! 4. **IK** with the collision checks of a plan's views, for the first
//!    [`AIM_IK_TRIES`] positions in that order, at most [`AIM_TRIES_PER_RING`] of each sphere
//!    and elevation (a ring the arm cannot enter, close views inside a cabinet, does not use
//!    up the tries), from the nearest [`AIM_CHASSIS_TRIES`] chassis poses that reach
//!    each, roll 0 then pi: the first solution is the view.
//!
//! The view covers no feature point (its `covers` is 0): it confirms a sighting and says
//! nothing of the rest of the unit.

use std::collections::BTreeMap;

use godhs_robot::{incidence_to_horizontal, DetectorModel, Solid, HOME_JOINTS, OPEN_REACH_M};
use godhs_scene::{Feature, Point2, Pose2};

use crate::features::CarrierModel;
use crate::ik::IkOutcome;
use crate::plan::{
    carrier_occluders, dist3, BaseReach, CollisionCounts, EeReach, Planner, Stop, View, World,
    CAMERA_TOP_M,
};
use crate::view::EePose;

/// Distances of an aimed camera from the point, metres: from just beyond the camera's near
/// range plus its margin (0.2 + 0.1 m) out to about the ring views' distance from a top, so
/// that an aimed view is no farther than the views that made the sighting.
pub const AIM_DISTANCES_M: [f64; 3] = [0.4, 0.6, 0.8];

/// Elevations of an aimed camera above the point, degrees: from nearly straight down (items
/// rest on horizontal surfaces) to a low view under a shelf above; below 30 degrees the
/// detector model's grazing term grows, so those come last by the order.
pub const AIM_ELEVATIONS_DEG: [f64; 4] = [75.0, 55.0, 35.0, 15.0];

/// Step of the aimed camera's azimuth round the point, degrees (12 directions).
pub const AIM_AZIMUTH_STEP_DEG: f64 = 30.0;

/// How far an aimed camera lies at least from the camera that made the sighting, metres: a new
/// pose, not the same picture again (the same view's lattice spacing, the ring step of 0.35 m,
/// would also do; 0.2 m keeps the close views above a small top).
pub const AIM_APART_M: f64 = 0.2;

/// How many camera positions, best first, are tried with IK before the aim gives up.
pub const AIM_IK_TRIES: usize = 24;

/// How many positions of one sphere and elevation are tried with IK at most: two of the 12
/// round a ring, so that every ring gets its turn within [`AIM_IK_TRIES`].
pub const AIM_TRIES_PER_RING: usize = 2;

/// How many chassis poses (nearest drive first) IK tries for one aimed camera position.
pub const AIM_CHASSIS_TRIES: usize = 3;

/// Why no aimed view could be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AimError {
    /// No free floor near the carrier is reachable from the start.
    #[error(
        "carrier {carrier}: no free floor within {max_m} m of it is reachable for an aimed view"
    )]
    NoChassisPose {
        /// The carrier.
        carrier: String,
        /// The farthest chassis distance tried, metres.
        max_m: f64,
    },
    /// No camera position round the point passed the checks and IK.
    #[error("carrier {carrier}: no camera pose sees the point ({positions} positions in free space with a clear ray and a reaching base, {tried} tried with IK)")]
    NoView {
        /// The carrier.
        carrier: String,
        /// Positions that passed the geometric checks.
        positions: usize,
        /// Positions tried with IK.
        tried: usize,
    },
}

/// What an aimed view looks at, and from where it must not.
#[derive(Debug, Clone, Copy)]
pub struct Aim {
    /// The reported point, world frame.
    pub point: [f64; 3],
    /// The camera position of the view that reported it.
    pub reported_from: [f64; 3],
}

impl Planner {
    /// One view of `aim.point` (see the module docs), as a stop of its own, from `start`;
    /// `obstacles` are the look's arm obstacles (the carrier as it is looked at: open for the
    /// inside), `own_shape` the carrier's shape that can hide the point.
    #[allow(clippy::too_many_arguments)]
    pub fn aimed_view(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: Vec<Solid>,
        obstacles: &[Solid],
        feature: Feature,
        aim: Aim,
        detector: &DetectorModel,
        start: Pose2,
    ) -> Result<Stop, AimError> {
        let cfg = &self.config;
        let ring = (cfg.chassis_min_m, cfg.chassis_max_m);
        let (_, _, mut chassis, _) = self.ring_chassis(world, carrier, start, ring);
        chassis.retain(|c| self.home_clear(c.pose, obstacles));
        if feature == Feature::Inside && carrier.openable {
            let front = carrier.pose.transform(Point2::new(carrier.size_m[0] / 2.0, 0.0));
            chassis.retain(|c| c.pose.position().distance(front) <= OPEN_REACH_M);
        }
        if chassis.is_empty() {
            return Err(AimError::NoChassisPose {
                carrier: carrier.id.clone(),
                max_m: cfg.chassis_max_m,
            });
        }
        chassis.sort_by(|a, b| a.drive_m.total_cmp(&b.drive_m));
        let occ = carrier_occluders(world, carrier, own_shape);
        let bases: Vec<BaseReach> = chassis.iter().map(|c| BaseReach::new(c.pose)).collect();
        let mut found: Vec<Spot> = Vec::new();
        for (pos, ring) in aim_positions(aim.point) {
            if pos[2] < 0.1
                || pos[2] > CAMERA_TOP_M
                || dist3(pos, aim.reported_from) < AIM_APART_M
                || occ.contains(pos)
                || !occ.clear(pos, aim.point, 0.03)
            {
                continue;
            }
            let ee = EePose::looking_at(pos, aim.point);
            let at = EeReach::new(&ee);
            let reached_by: Vec<usize> = (0..chassis.len())
                .filter(|&k| bases[k].reaches(&at) && self.clear_of_base(&bases[k], &at))
                .take(AIM_CHASSIS_TRIES)
                .collect();
            let Some(&nearest) = reached_by.first() else { continue };
            let d = dist3(pos, aim.point);
            let miss = detector.miss(d, incidence_to_horizontal(pos, aim.point), 0.0);
            found.push(Spot { miss, drive_m: chassis[nearest].drive_m, ee, reached_by, ring });
        }
        found.sort_by(|a, b| a.miss.total_cmp(&b.miss).then(a.drive_m.total_cmp(&b.drive_m)));
        let positions = found.len();
        // The best few of each sphere and elevation, so that a ring the arm cannot enter (close
        // views inside a cabinet) does not use up the tries.
        let mut per_ring: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        let tries: Vec<&Spot> = found
            .iter()
            .filter(|f| {
                let k = per_ring.entry(f.ring).or_insert(0);
                *k += 1;
                *k <= AIM_TRIES_PER_RING
            })
            .take(AIM_IK_TRIES)
            .collect();
        let tried = tries.len();
        let memo = self.cache().map(|c| (c, c.obstacles_id(obstacles)));
        for Spot { ee, reached_by, .. } in tries {
            for &k in reached_by {
                let base = chassis[k].pose;
                for roll in [0.0, std::f64::consts::PI] {
                    let ee = ee.rolled(roll);
                    let out = match memo {
                        Some((cache, id)) => {
                            cache
                                .ik(id, base, &ee, &HOME_JOINTS, || {
                                    let mut kinds = CollisionCounts::default();
                                    let (o, c) = self.solve_clear(
                                        base,
                                        &ee,
                                        HOME_JOINTS,
                                        obstacles,
                                        &mut kinds,
                                    );
                                    (o, c, kinds)
                                })
                                .0
                        }
                        None => {
                            let mut kinds = CollisionCounts::default();
                            self.solve_clear(base, &ee, HOME_JOINTS, obstacles, &mut kinds).0
                        }
                    };
                    if let IkOutcome::Converged { joints, .. } = out {
                        return Ok(Stop { base, views: vec![View { ee, joints, covers: 0 }] });
                    }
                }
            }
        }
        Err(AimError::NoView { carrier: carrier.id.clone(), positions, tried })
    }
}

/// A camera position that passed the geometric checks.
struct Spot {
    /// The detector model's miss there (distance and incidence).
    miss: f64,
    /// The drive to the nearest base that reaches it, metres.
    drive_m: f64,
    ee: EePose,
    /// The bases that reach it (indices into the chassis candidates), nearest first.
    reached_by: Vec<usize>,
    /// Its sphere and elevation (indices into [`AIM_DISTANCES_M`], [`AIM_ELEVATIONS_DEG`]).
    ring: (usize, usize),
}

/// The camera positions round `point`, nearest and steepest first, each with its sphere and
/// elevation.
fn aim_positions(point: [f64; 3]) -> Vec<([f64; 3], (usize, usize))> {
    let steps = (360.0 / AIM_AZIMUTH_STEP_DEG).round() as usize;
    let mut out = Vec::with_capacity(AIM_DISTANCES_M.len() * AIM_ELEVATIONS_DEG.len() * steps);
    for (i, d) in AIM_DISTANCES_M.into_iter().enumerate() {
        for (j, el) in AIM_ELEVATIONS_DEG.into_iter().enumerate() {
            let (se, ce) = el.to_radians().sin_cos();
            for k in 0..steps {
                let (sa, ca) = (k as f64 * AIM_AZIMUTH_STEP_DEG).to_radians().sin_cos();
                let p = [point[0] + d * ce * ca, point[1] + d * ce * sa, point[2] + d * se];
                out.push((p, (i, j)));
            }
        }
    }
    out
}
