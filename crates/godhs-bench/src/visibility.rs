//! The visibility bound: whether an episode's target could be seen at all, by any strategy.
//!
//! An evaluator-side check on the ground truth (the searcher never sees it): a target counts as
//! *visible* when some instance of it is seen by the hand camera from a camera pose that the arm
//! holds, without collisions, from a base pose the robot can drive to. The protocol keeps every
//! episode; the bound only explains, beside the success over all episodes, which misses no robot
//! with this camera, arm and base could have avoided.
//!
//! For each instance of the target (its label matched as the search matches detections), with
//! its carrier standing open when the instance lies inside it:
//!
//! 1. **Camera poses**, sampled densely round the instance: at [`VisibilityConfig::distances_m`]
//!    from its centre, every [`VisibilityConfig::azimuths`] step of azimuth, at each of
//!    [`VisibilityConfig::elevations_deg`] (negative below it, looking up), each looking at the
//!    centre. A pose below 0.1 m or above the camera's highest reach
//!    ([`VisibilityConfig::camera_top_m`]) is dropped.
//! 2. **Seen**: the simulator's own test ([`godhs_robot::visible`]: within the field of view and
//!    the recognition range, the line of sight clear of every solid of the house, the open
//!    carrier's shell included). Sensor noise is not drawn: the bound asks what could be seen.
//! 3. **Held**: for a pose that sees the instance, base poses on the true floor plan's navigable
//!    cells reachable from the episode's start, within [`VisibilityConfig::base_reach_m`] of the
//!    camera (horizontally), each facing the camera, the nearest to a comfortable 0.5 m first;
//!    those passing the planner's geometric reachability test ([`godhs_plan::reaches`]) are tried
//!    ([`VisibilityConfig::bases_per_view`] of them) with the planner's IK and collision check
//!    ([`Planner::solve_clear`]: the whole arm clear of the house's solids, the open doors, the
//!    floor, the base and itself, there and on the way from home), the arm at home clear first.
//!
//! The first held pose ends the check: the target is visible. A target is not visible when no
//! sampled pose sees it ([`Unseen::NoLineOfSight`]), when the poses that see it are held by no
//! arm configuration tried ([`Unseen::OutOfReach`]), when no instance exists, or when the start
//! lies off the house's grid ([`Unseen::NoStart`]). At most
//! [`VisibilityConfig::ik_budget`] IK problems are solved per instance, so an invisible target
//! costs a bounded time; a visible target the budget cuts short is reported not visible with
//! `budget_spent`, which is why the bound is a lower bound on what can be seen (sampled, not
//! exhaustive): it can only call visible what is.

use godhs_plan::{reaches, EePose, IkOutcome, Planner};
use godhs_robot::{visible, CameraConfig, Referee, Target, HOME_JOINTS};
use godhs_scene::{Feature, Point2, Pose2};
use godhs_search::matches;
use godhs_sim::World;
use serde::{Deserialize, Serialize};

/// How densely the bound samples.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibilityConfig {
    /// Camera distances from the instance's centre, metres, in the order tried (the likeliest
    /// to be held first, so that a visible target costs few IK problems).
    pub distances_m: Vec<f64>,
    /// Azimuth steps round the instance.
    pub azimuths: usize,
    /// Camera elevations above the instance's centre, degrees, in the order tried.
    pub elevations_deg: Vec<f64>,
    /// The highest camera position, metres (the planner's).
    pub camera_top_m: f64,
    /// Farthest base centre from the camera, horizontally, metres (the arm's reach from its
    /// mount, 0.855 m, plus the mount's offset).
    pub base_reach_m: f64,
    /// Base poses tried per camera pose.
    pub bases_per_view: usize,
    /// IK problems at most per instance.
    pub ik_budget: usize,
}

impl Default for VisibilityConfig {
    fn default() -> Self {
        Self {
            distances_m: vec![0.7, 0.5, 1.0, 1.4, 0.35, 2.0, 2.6],
            azimuths: 24,
            elevations_deg: vec![30.0, 50.0, 10.0, 70.0, -10.0, 89.0, -30.0],
            camera_top_m: 1.9,
            base_reach_m: 1.0,
            bases_per_view: 3,
            ik_budget: 600,
        }
    }
}

/// Why a target is not visible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unseen {
    /// The house holds no instance of it.
    NoInstance,
    /// The episode's start lies off the house's grid.
    NoStart,
    /// No sampled camera pose sees any instance (hidden behind solids, or on a top above the
    /// camera's reach).
    NoLineOfSight,
    /// Camera poses see it, but no arm configuration tried holds one without collisions from a
    /// reachable base pose.
    OutOfReach,
}

impl Unseen {
    /// The snake-case name (as serialised).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NoInstance => "no_instance",
            Self::NoStart => "no_start",
            Self::NoLineOfSight => "no_line_of_sight",
            Self::OutOfReach => "out_of_reach",
        }
    }
}

/// The bound's verdict on one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Visibility {
    /// Whether the target can be seen.
    pub visible: bool,
    /// Why not, when not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub why: Option<Unseen>,
    /// The carrier of the instance seen, when visible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carrier: Option<String>,
    /// The camera position that sees it, when visible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<[f64; 3]>,
    /// The base pose that holds it, when visible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 3]>,
    /// Sampled camera poses that see some instance.
    pub poses_seeing: usize,
    /// IK problems solved.
    pub ik_calls: usize,
    /// Whether some instance's IK budget ran out.
    pub budget_spent: bool,
}

/// Runs the bound for `target` from `start` (see the module docs).
pub fn visibility(
    referee: &Referee,
    start: Pose2,
    planner: &Planner,
    camera: &CameraConfig,
    target: &str,
    cfg: &VisibilityConfig,
) -> Visibility {
    visibility_by(referee, start, planner, camera, &|label| matches(target, label), cfg)
}

/// [`visibility`] of the items whose label `is_target` accepts (a category's members, a request's
/// target).
pub fn visibility_by(
    referee: &Referee,
    start: Pose2,
    planner: &Planner,
    camera: &CameraConfig,
    is_target: &dyn Fn(&str) -> bool,
    cfg: &VisibilityConfig,
) -> Visibility {
    let scene = &referee.scene;
    let mut out = Visibility {
        visible: false,
        why: Some(Unseen::NoInstance),
        carrier: None,
        camera: None,
        base: None,
        poses_seeing: 0,
        ik_calls: 0,
        budget_spent: false,
    };
    let Some(field) = godhs_search::field_from(referee, start) else {
        out.why = Some(Unseen::NoStart);
        return out;
    };
    let map = &referee.truth;
    let g = &map.geometry;
    let carriers = &scene.layout().carriers;
    let mut any_seen = false;
    for item in scene.ground_truth().items.iter().filter(|i| is_target(&i.label)) {
        if out.why == Some(Unseen::NoInstance) {
            out.why = Some(Unseen::NoLineOfSight);
        }
        let mut world = World::new(scene);
        let owner = carriers.iter().position(|c| c.id == item.carrier);
        if item.feature == Feature::Inside {
            if let Some(i) = owner {
                world.set_open(i, true);
            }
        }
        let t = Target {
            center: item.position,
            half: [item.size_m[0] / 2.0, item.size_m[1] / 2.0, item.size_m[2] / 2.0],
            yaw_rad: 0.0,
        };
        let c = [item.position.x, item.position.y, item.position.z];
        // The arm's obstacles within its reach of any base pose tried.
        let reach = cfg.distances_m.iter().copied().fold(0.0, f64::max) + cfg.base_reach_m + 1.0;
        let solids: Vec<godhs_robot::Solid> = world
            .arm_solids()
            .iter()
            .filter(|s| {
                (s.aabb.maxs.x as f64) >= c[0] - reach
                    && (s.aabb.mins.x as f64) <= c[0] + reach
                    && (s.aabb.maxs.y as f64) >= c[1] - reach
                    && (s.aabb.mins.y as f64) <= c[1] + reach
            })
            .cloned()
            .collect();
        let mut budget = cfg.ik_budget;
        for &r in &cfg.distances_m {
            for &el in &cfg.elevations_deg {
                for a in 0..cfg.azimuths.max(1) {
                    let az = std::f64::consts::TAU * a as f64 / cfg.azimuths.max(1) as f64;
                    let el = el.to_radians();
                    let pos = [
                        c[0] + r * el.cos() * az.cos(),
                        c[1] + r * el.cos() * az.sin(),
                        c[2] + r * el.sin(),
                    ];
                    if pos[2] < 0.1 || pos[2] > cfg.camera_top_m {
                        continue;
                    }
                    let ee = EePose::looking_at(pos, c);
                    if visible(camera, &ee.camera(), &t, world.optical(), None).is_none() {
                        continue;
                    }
                    out.poses_seeing += 1;
                    any_seen = true;
                    if budget == 0 {
                        out.budget_spent = true;
                        continue;
                    }
                    // Base cells within reach of the camera, a comfortable 0.5 m first.
                    let mut bases: Vec<(f64, Pose2)> = Vec::new();
                    let cell = g.cell_of(Point2::new(pos[0], pos[1]));
                    let span = (cfg.base_reach_m / g.resolution_m).ceil() as i32;
                    let stride = ((0.1 / g.resolution_m).round() as i32).max(1);
                    for j in (cell.1 - span..=cell.1 + span).step_by(stride as usize) {
                        for i in (cell.0 - span..=cell.0 + span).step_by(stride as usize) {
                            let Some(k) = g.index((i, j)) else { continue };
                            if !map.navigable[k] || !field[k].is_finite() {
                                continue;
                            }
                            let p = g.center((i, j));
                            let d = (p.x - pos[0]).hypot(p.y - pos[1]);
                            if d > cfg.base_reach_m {
                                continue;
                            }
                            let yaw = (pos[1] - p.y).atan2(pos[0] - p.x);
                            let base = Pose2::new(p.x, p.y, yaw);
                            if reaches(base, &ee) {
                                bases.push(((d - 0.5).abs(), base));
                            }
                        }
                    }
                    bases.sort_by(|a, b| a.0.total_cmp(&b.0));
                    for (_, base) in bases.into_iter().take(cfg.bases_per_view) {
                        if budget == 0 {
                            out.budget_spent = true;
                            break;
                        }
                        let model = planner.collision_model();
                        if model.collision(planner.chain(), base, &HOME_JOINTS, &solids).is_some() {
                            continue;
                        }
                        for roll in [0.0, std::f64::consts::PI] {
                            if budget == 0 {
                                break;
                            }
                            budget -= 1;
                            out.ik_calls += 1;
                            let mut kinds = godhs_plan::CollisionCounts::default();
                            let view = ee.rolled(roll);
                            let (solved, _) =
                                planner.solve_clear(base, &view, HOME_JOINTS, &solids, &mut kinds);
                            if matches!(solved, IkOutcome::Converged { .. }) {
                                out.visible = true;
                                out.why = None;
                                out.carrier = Some(item.carrier.to_string());
                                out.camera = Some(pos);
                                out.base = Some([base.x, base.y, base.yaw_rad]);
                                return out;
                            }
                        }
                    }
                }
            }
        }
    }
    if any_seen {
        out.why = Some(Unseen::OutOfReach);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_names_are_the_serialised_ones() {
        for u in [Unseen::NoInstance, Unseen::NoStart, Unseen::NoLineOfSight, Unseen::OutOfReach] {
            assert_eq!(serde_json::to_value(u).unwrap(), u.as_str());
        }
    }
}
