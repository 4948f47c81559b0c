//! Connecting the planner to the simulator: the planner's view of the world, a carrier's model
//! and own shape, and executing an ordered plan (drive, arm, look) with a stop condition.

use godhs_scene::Feature;
use godhs_scene::Point2;
use godhs_sim::camera::Detection;
use godhs_sim::robot::HOME_JOINTS;
use godhs_sim::sim::{ActionError, NavError, OPEN_REACH_M};
use godhs_sim::world::{carrier_optical_shape, Solid};
use godhs_sim::Simulator;
use serde::Serialize;

use crate::features::CarrierModel;
use crate::plan::{Stop, World};

/// The planner's view of the simulator's world: the navigable map and the optical solids.
pub fn world_of(sim: &Simulator) -> World<'_> {
    World {
        map: &sim.true_map().geometry,
        navigable: &sim.true_map().navigable,
        solids: sim.world().optical().solids(),
    }
}

/// The model of layout carrier `id`, if there is one.
pub fn carrier_model(sim: &Simulator, id: &str) -> Option<CarrierModel> {
    let l = sim.scene().layout();
    let i = l.carriers.iter().position(|c| c.id.as_str() == id)?;
    Some(CarrierModel::from_layout(i, &l.carriers[i]))
}

/// The carrier's own optical shape as it will be when `feature` is looked at (open for the inside
/// of an openable carrier).
pub fn own_shape(sim: &Simulator, carrier: &CarrierModel, feature: Feature) -> Vec<Solid> {
    let c = &sim.scene().layout().carriers[carrier.index];
    carrier_optical_shape(carrier.index, c, feature == Feature::Inside && carrier.openable)
}

/// Why executing a plan stopped short.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
pub enum ExecError {
    /// A stop could not be reached.
    #[error(transparent)]
    Nav(#[from] NavError),
    /// An arm or carrier action failed.
    #[error(transparent)]
    Action(#[from] ActionError),
    /// The carrier must be opened but no stop stands within reach of its front.
    #[error("carrier {0} must be opened, but no stop of the plan is within reach of its front")]
    CannotOpen(String),
}

/// What executing a plan did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Execution {
    /// Views taken.
    pub views: usize,
    /// Whether the stop condition held after some view.
    pub stopped_early: bool,
    /// Simulated time spent, seconds.
    pub time_s: f64,
    /// Base travel, metres.
    pub base_m: f64,
}

/// Executes `stops` in order: for each stop, tuck the arm home, drive there, then move the arm to
/// each view and look; `stop_when` sees every view's detections and ends the execution when it
/// returns true. For the inside of an openable carrier, the carrier is opened at the first stop
/// within reach of its front, before any view.
pub fn execute(
    sim: &mut Simulator,
    carrier: &CarrierModel,
    feature: Feature,
    stops: &[Stop],
    mut stop_when: impl FnMut(&[Detection]) -> bool,
) -> Result<Execution, ExecError> {
    let t0 = sim.time_s();
    let b0 = sim.base_path_m();
    let id = sim.scene().layout().carriers[carrier.index].id.clone();
    let needs_open = feature == Feature::Inside && carrier.openable;
    let front = carrier.pose.transform(Point2::new(carrier.size_m[0] / 2.0, 0.0));
    if needs_open && !stops.iter().any(|s| s.base.position().distance(front) <= OPEN_REACH_M) {
        return Err(ExecError::CannotOpen(id.to_string()));
    }
    let mut views = 0;
    let mut opened = false;
    for s in stops {
        if sim.state().joints != HOME_JOINTS {
            sim.move_arm(HOME_JOINTS)?;
        }
        sim.navigate_to(s.base)?;
        if needs_open && !opened {
            if s.base.position().distance(front) > OPEN_REACH_M {
                continue;
            }
            sim.set_open(&id, true)?;
            opened = true;
        }
        for v in &s.views {
            sim.move_arm(v.joints)?;
            let dets = sim.look();
            views += 1;
            if stop_when(&dets) {
                return Ok(Execution {
                    views,
                    stopped_early: true,
                    time_s: sim.time_s() - t0,
                    base_m: sim.base_path_m() - b0,
                });
            }
        }
    }
    if sim.state().joints != HOME_JOINTS {
        sim.move_arm(HOME_JOINTS)?;
    }
    Ok(Execution {
        views,
        stopped_early: false,
        time_s: sim.time_s() - t0,
        base_m: sim.base_path_m() - b0,
    })
}

/// Where to focus-scan a carrier from: 0.8 m before the middle of each face of its box, and the
/// approach pose, at the head camera's two heights (0.8 and 1.6 m), where the base can stand and
/// no wall stands between the spot and the carrier (a face against a wall is seen from the
/// room, not from the next room).
pub fn scan_viewpoints(sim: &Simulator, carrier: &CarrierModel) -> Vec<godhs_scene::Point3> {
    let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
    let mid_z = (carrier.elevation_m + carrier.size_m[2] / 2.0).clamp(0.2, 1.8);
    let faces = [[hx + 0.8, 0.0], [-hx - 0.8, 0.0], [0.0, hy + 0.8], [0.0, -hy - 0.8]];
    let mut spots: Vec<Point2> =
        faces.iter().map(|f| carrier.pose.transform(Point2::new(f[0], f[1]))).collect();
    spots.extend(approach_pose(sim, carrier).map(|p| p.position()));
    let walled = |p: Point2| {
        let c = carrier.pose.position();
        let (from, d) = ([p.x, p.y, 1.0], [c.x - p.x, c.y - p.y, mid_z - 1.0]);
        sim.world()
            .optical()
            .cast(from, d, 1.0, Some(godhs_sim::world::Owner::Carrier(carrier.index)))
            .is_some_and(|(_, o)| matches!(o, godhs_sim::world::Owner::Wall(_)))
    };
    let mut out = Vec::new();
    for p in spots {
        if !sim.true_map().is_navigable(p) || walled(p) {
            continue;
        }
        for z in [0.8, 1.6] {
            out.push(godhs_scene::Point3::new(p.x, p.y, z));
        }
    }
    out
}

/// Where the robot goes to see a carrier: the navigable cell within 1.5 m of its box nearest to
/// the point 0.7 m before its front, facing the carrier's centre. `None` when the base can stand
/// nowhere that close.
pub fn approach_pose(sim: &Simulator, carrier: &CarrierModel) -> Option<godhs_scene::Pose2> {
    let map = sim.true_map();
    let g = &map.geometry;
    let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
    let want = carrier.pose.transform(Point2::new(hx + 0.7, 0.0));
    let reach = hx.max(hy) + 1.5;
    let lo = g.cell_of(Point2::new(carrier.pose.x - reach, carrier.pose.y - reach));
    let hi = g.cell_of(Point2::new(carrier.pose.x + reach, carrier.pose.y + reach));
    let mut best: Option<(f64, Point2)> = None;
    for j in lo.1..=hi.1 {
        for i in lo.0..=hi.0 {
            let Some(k) = g.index((i, j)) else { continue };
            if !map.navigable[k] {
                continue;
            }
            let c = g.center((i, j));
            let l = carrier.to_local([c.x, c.y, 0.0]);
            let d_box = (l[0] - l[0].clamp(-hx, hx)).hypot(l[1] - l[1].clamp(-hy, hy));
            if d_box > 1.5 {
                continue;
            }
            let d = c.distance(want);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, c));
            }
        }
    }
    best.map(|(_, c)| {
        godhs_scene::Pose2::new(c.x, c.y, (carrier.pose.y - c.y).atan2(carrier.pose.x - c.x))
    })
}
