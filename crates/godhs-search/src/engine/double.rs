//! A scripted in-memory robot for unit tests of the search (a test double of
//! `godhs_robot::Robot`: a hand-made map of one 6 m x 4 m kitchen, three carriers, an orange in
//! the closed cabinet and a cup on the table), a reasoner that ranks by a fixed preference, and
//! what the tests read from a trace. Every strategy module tests its order against it; the tests
//! here cover the robot failures a search must survive (navigation aborted, an empty scan, an
//! open refused, a detection with NaN values, a tracker id that disappears): each gives a typed
//! outcome in the trace and the search goes on.

use godhs_reason::EmbeddedReasoner;
use godhs_reason::Prepared;
use godhs_reason::{Decision, OrderReasoner, ReasonError, Reasoner};
use godhs_robot::ArmCollisionModel;
use godhs_robot::GridGeometry;
use godhs_robot::OccupancyMap;
use godhs_robot::RobotSpec;
use godhs_robot::{arm_base_in_world, camera_from_hand, PandaModel, HOME_JOINTS};
use godhs_robot::{in_frustum, CameraPose, Detection, DetectionKind};
use godhs_robot::{ActionError, ExploreOutcome, ExploreStep, NavError, Robot, Travel};
use godhs_robot::{CarrierObservation, CarrierSighting, DoorSighting, LogEntry};
use godhs_robot::{Referee, TrueMap};
use godhs_scene::{Feature, Point2, Point3, Pose2};

use crate::trace::{DecisionRecord, Event};
use crate::{search_robot, Explored, SearchConfig, SearchReport, Strategy};

/// What the double does wrong, if anything.
#[derive(Debug, Clone, Default)]
pub(super) struct Faults {
    /// Navigation to a goal within 1.6 m of this point is aborted.
    pub(super) abort_near: Option<Point2>,
    /// No path leads to a goal within this distance of this point (a pocket of the floor the
    /// base cannot enter).
    pub(super) pocket: Option<(Point2, f64)>,
    /// The focused scan of this track returns no points.
    pub(super) empty_scan: Option<&'static str>,
    /// Opening anything is refused.
    pub(super) refuse_open: bool,
    /// Every view also reports an item with NaN coordinates.
    pub(super) nan_detection: bool,
    /// This track disappears from perception after the first scan.
    pub(super) lose_track: Option<&'static str>,
    /// The base starts 0.28 m from the wall, inside the sensed floor's margin (a real base ends
    /// up so after a map update brings an obstacle nearer).
    pub(super) start_at_the_margin: bool,
    /// The detector reports no true item at all.
    pub(super) blind: bool,
    /// Every view also reports an orange at this point (a false detection that persists).
    pub(super) ghost: Option<[f64; 3]>,
    /// Every view also reports an orange at a point of its own: the cells of a 0.4 m grid, row
    /// after row, never the same twice (no two within [`crate::CONFIRM_RADIUS_M`]; after 150
    /// views the rows lie past the room's far wall).
    pub(super) flicker: bool,
    /// Of the views that frame the orange, only every this-many-th reports it (the first, the
    /// one after this many more, ...): a detector that sees it once in a while.
    pub(super) sparse: Option<usize>,
    /// With [`Faults::sparse`], a view whose camera lies within this distance of the orange
    /// reports it every time (a detector that sees well from close by).
    pub(super) close_m: Option<f64>,
    /// The k-th report of the orange lies k times this far off its place along x (no two
    /// reports nearer than this).
    pub(super) jitter: Option<f64>,
    /// The detector model the spec reports (perfect by default).
    pub(super) detector: Option<godhs_robot::DetectorModel>,
    /// The sensed map holds a wall of one cell across the room at this x, from y = 0 to this
    /// y (a doorway its inflation closed, say); the base drives past it all the same.
    pub(super) sensed_wall: Option<(f64, f64)>,
    /// `(n, m)`: [`Faults::ghost`] is a real lemon: reported as an orange in the last `m` of each
    /// `n` views in a row, else as a lemon (an object the detector confuses now and then).
    pub(super) confuse: Option<(usize, usize)>,
    /// Arm motions the robot refuses ([`ActionError::Collision`]: the arm does not move), as
    /// its own check against a world the sensed map has a little off would.
    pub(super) refuse_arm: Option<RefuseArm>,
}

/// Which arm motions [`Faults::refuse_arm`] refuses.
#[derive(Debug, Clone, Copy)]
pub(super) enum RefuseArm {
    /// Straight home from a configuration the arm did not reach straight from home (a wall the
    /// straight line from a later view crosses); back the way it came is clear.
    HomeFromLaterViews,
    /// Every motion after the first this many.
    AllAfter(usize),
}

/// One 6 m x 4 m room, walls all round, seen whole.
#[derive(Debug, Clone)]
pub(super) struct Double {
    pub(super) spec: RobotSpec,
    panda: PandaModel,
    collision: ArmCollisionModel,
    pub(super) map: OccupancyMap,
    pub(super) carriers: Vec<CarrierSighting>,
    /// Items: label, position, the carrier that must be open to see it.
    items: Vec<(&'static str, [f64; 3], Option<&'static str>)>,
    open: Vec<String>,
    pub(super) pose: Pose2,
    joints: [f64; 7],
    time_s: f64,
    path_m: f64,
    trail: Vec<Point2>,
    log: Vec<LogEntry>,
    scans: usize,
    /// Views so far that framed the orange (for [`Faults::sparse`]), or reports of it (for
    /// [`Faults::jitter`]).
    in_frame: usize,
    /// Views so far with a flickering false detection (for [`Faults::flicker`]).
    flickers: usize,
    /// Views so far with the ghost (for [`Faults::confuse`]).
    ghost_views: usize,
    /// Arm motions made, and the configurations reached straight from home (for
    /// [`Faults::refuse_arm`]).
    arm_moves: usize,
    from_home: Vec<[f64; 7]>,
    /// Drives made with the arm out of its home configuration.
    pub(super) drove_arm_out: usize,
    faults: Faults,
}

fn sighting(
    track: &str,
    label: &str,
    at: [f64; 3],
    size: [f64; 3],
    openable: bool,
) -> CarrierSighting {
    let features = if openable {
        vec![Feature::Top, Feature::Sides, Feature::Inside]
    } else {
        vec![Feature::Top, Feature::Bottom, Feature::Sides]
    };
    CarrierSighting {
        track: track.into(),
        label: label.into(),
        position: [at[0], at[1]],
        yaw_rad: at[2],
        size_m: size,
        elevation_m: 0.0,
        openable,
        features,
    }
}

impl Double {
    pub(super) fn new(faults: Faults) -> Self {
        let g = GridGeometry::covering(Point2::new(-0.5, -0.5), Point2::new(6.5, 4.5), 0.05);
        let mut map = OccupancyMap::new(g);
        // Free floor row by row, then the walls.
        for j in 0..g.height as i32 {
            let y = g.center((0, j)).y;
            if (0.0..4.0).contains(&y) {
                map.integrate_beam(Point2::new(0.0, y), Point2::new(5.99, y), false);
                map.integrate_beam(Point2::new(0.0, y), Point2::new(5.99, y), false);
            }
        }
        let walls: Vec<usize> = (0..g.len())
            .filter(|&k| {
                let c = g.center(g.cell(k));
                let inside = (0.0..6.0).contains(&c.x) && (0.0..4.0).contains(&c.y);
                let near = (-0.1..6.1).contains(&c.x) && (-0.1..4.1).contains(&c.y);
                near && !inside
            })
            .collect();
        map.observe_obstacles(&walls);
        if let Some((x, y_max)) = faults.sensed_wall {
            let across: Vec<usize> = (0..g.len())
                .filter(|&k| {
                    let c = g.center(g.cell(k));
                    (c.x - x).abs() < 0.03 && c.y <= y_max
                })
                .collect();
            map.observe_obstacles(&across);
        }
        let panda = PandaModel::load().unwrap();
        let spec =
            RobotSpec { detector: faults.detector.unwrap_or_default(), ..RobotSpec::default() };
        Self {
            collision: ArmCollisionModel::load(panda.chain(), &spec.base).unwrap(),
            spec,
            panda,
            map,
            carriers: vec![
                sighting("cabinet", "cabinet", [0.35, 2.0, 0.0], [0.6, 0.8, 0.9], true),
                sighting("table", "dining table", [3.0, 2.0, 0.0], [0.9, 1.4, 0.75], false),
                sighting(
                    "counter",
                    "kitchen counter",
                    [5.6, 1.0, std::f64::consts::PI],
                    [0.6, 1.5, 0.9],
                    false,
                ),
            ],
            items: vec![
                ("orange", [0.35, 2.0, 0.45], Some("cabinet")),
                ("cup", [3.0, 2.0, 0.8], None),
            ],
            open: Vec::new(),
            pose: Pose2::new(3.0, if faults.start_at_the_margin { 0.28 } else { 0.6 }, 0.0),
            joints: HOME_JOINTS,
            time_s: 0.0,
            path_m: 0.0,
            trail: vec![Point2::new(3.0, 0.6)],
            log: Vec::new(),
            scans: 0,
            in_frame: 0,
            flickers: 0,
            ghost_views: 0,
            arm_moves: 0,
            from_home: Vec::new(),
            drove_arm_out: 0,
            faults,
        }
    }

    fn record(&mut self, action: &str, cost_s: f64, base_m: f64, detail: String) {
        self.log.push(LogEntry { t_s: self.time_s, action: action.into(), cost_s, base_m, detail });
        self.time_s += cost_s;
    }

    /// The evaluator's view of the same room: the scene and the floor as the double has it.
    pub(super) fn referee(&self) -> Referee {
        let text = r#"{"format": "godhs-scene/1", "name": "double",
          "robot_start": {"x": 3.0, "y": 0.6, "yaw_rad": 0.0},
          "rooms": [{"id": "k", "type": "kitchen", "polygon": [[0,0],[6,0],[6,4],[0,4]]}],
          "doors": [],
          "carriers": [
            {"id": "cabinet", "label": "cabinet", "room": "k", "pose": {"x": 0.35, "y": 2.0, "yaw_rad": 0.0},
             "size_m": [0.6, 0.8, 0.9], "openable": true, "features": ["top", "sides", "inside"]},
            {"id": "table", "label": "dining table", "room": "k", "pose": {"x": 3.0, "y": 2.0, "yaw_rad": 0.0},
             "size_m": [0.9, 1.4, 0.75], "openable": false, "features": ["top", "bottom", "sides"]},
            {"id": "counter", "label": "kitchen counter", "room": "k", "pose": {"x": 5.6, "y": 1.0, "yaw_rad": 3.14159265},
             "size_m": [0.6, 1.5, 0.9], "openable": false, "features": ["top", "bottom", "sides"]}],
          "items": [
            {"id": "orange", "label": "orange", "carrier": "cabinet", "feature": "inside", "position": [0.35, 2.0, 0.45]},
            {"id": "cup", "label": "cup", "carrier": "table", "feature": "top", "position": [3.0, 2.0, 0.8]}]}"#;
        let scene = godhs_scene::scene_from_str(text, "double.json").unwrap();
        let navigable = godhs_robot::navigable(&self.map, &self.carriers, &self.spec.base, &[]);
        let g = self.map.geometry;
        let truth = TrueMap {
            geometry: g,
            occupied: (0..g.len()).map(|k| !navigable[k]).collect(),
            inside: vec![true; g.len()],
            navigable,
        };
        Referee { scene, truth }
    }
}

impl Robot for Double {
    fn spec(&self) -> RobotSpec {
        self.spec
    }
    fn panda(&self) -> &PandaModel {
        &self.panda
    }
    fn arm_collision(&self) -> &ArmCollisionModel {
        &self.collision
    }
    fn pose(&self) -> Pose2 {
        self.pose
    }
    fn joints(&self) -> [f64; 7] {
        self.joints
    }
    fn map(&self) -> &OccupancyMap {
        &self.map
    }
    fn explore_step(&mut self) -> ExploreStep {
        // The room is mapped whole from the start.
        ExploreStep::Finished(ExploreOutcome::Complete)
    }
    fn carriers(&self) -> Vec<CarrierSighting> {
        let lost = self.faults.lose_track.filter(|_| self.scans > 0);
        self.carriers.iter().filter(|c| Some(c.track.as_str()) != lost).cloned().collect()
    }
    fn doors(&self) -> Vec<DoorSighting> {
        Vec::new()
    }
    fn navigate_to(&mut self, goal: Pose2) -> Result<Travel, NavError> {
        if !(goal.x.is_finite() && goal.y.is_finite() && goal.yaw_rad.is_finite()) {
            return Err(NavError::NotFinite);
        }
        if self.faults.abort_near.is_some_and(|p| p.distance(goal.position()) < 1.6) {
            self.record("navigate_failed", 0.0, 0.0, "aborted".into());
            return Err(NavError::Aborted("the controller gave up".into()));
        }
        if self.faults.pocket.is_some_and(|(p, r)| p.distance(goal.position()) < r) {
            self.record("navigate_failed", 0.0, 0.0, "unreachable".into());
            let here = self.pose;
            return Err(NavError::Unreachable {
                x: goal.x,
                y: goal.y,
                from_x: here.x,
                from_y: here.y,
            });
        }
        let length_m = self.pose.position().distance(goal.position());
        let time_s = self.spec.drive_time_s(length_m, goal.yaw_rad - self.pose.yaw_rad);
        self.drove_arm_out += usize::from(self.joints != HOME_JOINTS);
        self.pose = goal;
        self.path_m += length_m;
        self.trail.push(goal.position());
        self.record("navigate", time_s, length_m, format!("{} {}", goal.x, goal.y));
        Ok(Travel { length_m, time_s })
    }
    fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError> {
        let refused = match self.faults.refuse_arm {
            None => false,
            Some(RefuseArm::AllAfter(n)) => self.arm_moves >= n,
            Some(RefuseArm::HomeFromLaterViews) => {
                q == HOME_JOINTS
                    && self.joints != HOME_JOINTS
                    && !self.from_home.contains(&self.joints)
            }
        };
        if refused {
            self.record("move_arm_refused", 0.0, 0.0, String::new());
            return Err(ActionError::Collision("panda_hand within 0.010 m of a wall".into()));
        }
        self.arm_moves += 1;
        if self.joints == HOME_JOINTS && !self.from_home.contains(&q) {
            self.from_home.push(q);
        }
        let cost = self.spec.arm_time_s(&self.panda.max_speeds(), &self.joints, &q);
        self.joints = q;
        self.record("move_arm", cost, 0.0, String::new());
        Ok(cost)
    }
    fn set_open(&mut self, track: &str, open: bool) -> Result<(), ActionError> {
        if self.faults.refuse_open {
            return Err(ActionError::NotOpenable(track.into()));
        }
        if open {
            self.open.push(track.into());
        } else {
            self.open.retain(|o| o != track);
        }
        self.record("open", self.spec.time.open_close_s, 0.0, track.into());
        Ok(())
    }
    fn look(&mut self) -> Vec<Detection> {
        let cam = self.camera_pose();
        let blind = self.faults.blind;
        let mut out: Vec<Detection> = self
            .items
            .iter()
            .filter(|_| !blind)
            .filter(|(_, _, inside)| inside.is_none_or(|c| self.open.iter().any(|o| o == c)))
            .filter_map(|(label, p, _)| {
                let d = in_frustum(&self.spec.camera, &cam, Point3::new(p[0], p[1], p[2]))?;
                Some(Detection {
                    kind: DetectionKind::Item,
                    label: (*label).into(),
                    position: *p,
                    distance_m: d,
                    track: None,
                })
            })
            .collect();
        if let Some(every) = self.faults.sparse.filter(|_| out.iter().any(|d| d.label == "orange"))
        {
            let k = self.in_frame;
            self.in_frame += 1;
            let eye = cam.translation.vector;
            let close = self.faults.close_m.is_some_and(|m| {
                self.items.iter().any(|(label, p, _)| {
                    *label == "orange"
                        && ((eye.x - p[0]).powi(2)
                            + (eye.y - p[1]).powi(2)
                            + (eye.z - p[2]).powi(2))
                        .sqrt()
                            <= m
                })
            });
            if !close && !k.is_multiple_of(every.max(1)) {
                out.retain(|d| d.label != "orange");
            }
        }
        if let Some(j) = self.faults.jitter {
            for d in out.iter_mut().filter(|d| d.label == "orange") {
                d.position[0] += j * self.in_frame as f64;
                self.in_frame += 1;
            }
        }
        let ghost = self.faults.ghost.or_else(|| {
            self.faults.flicker.then(|| {
                let k = self.flickers;
                self.flickers += 1;
                [0.2 + 0.4 * (k % 15) as f64, 0.2 + 0.4 * (k / 15) as f64, 0.8]
            })
        });
        if let Some(p) = ghost {
            let label = match self.faults.confuse {
                Some((n, m)) if self.ghost_views % n.max(1) + m < n => "lemon",
                _ => "orange",
            };
            self.ghost_views += 1;
            out.push(Detection {
                kind: DetectionKind::Item,
                label: label.into(),
                position: p,
                distance_m: 1.0,
                track: None,
            });
        }
        if self.faults.nan_detection {
            out.insert(
                0,
                Detection {
                    kind: DetectionKind::Item,
                    label: "orange".into(),
                    position: [f64::NAN, 0.0, 0.0],
                    distance_m: f64::NAN,
                    track: None,
                },
            );
        }
        self.record("look", self.spec.time.look_s, 0.0, String::new());
        out
    }
    fn camera_pose(&self) -> CameraPose {
        arm_base_in_world(self.pose) * camera_from_hand(self.panda.forward(&self.joints))
    }
    fn focused_scan(
        &mut self,
        track: &str,
        _viewpoints: &[Point3],
    ) -> Result<CarrierObservation, ActionError> {
        let c = self
            .carriers
            .iter()
            .find(|c| c.track == track)
            .cloned()
            .ok_or_else(|| ActionError::UnknownCarrier(track.into()))?;
        self.scans += 1;
        self.record("focused_scan", self.spec.time.focused_scan_s, 0.0, track.into());
        let g = self.map.geometry;
        let mut points = Vec::new();
        let mut cells = Vec::new();
        if self.faults.empty_scan != Some(track) {
            let pose = Pose2::new(c.position[0], c.position[1], c.yaw_rad);
            let (hx, hy, top) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0, c.elevation_m + c.size_m[2]);
            let n = 12;
            for a in 0..=n {
                for b in 0..=n {
                    let l = Point2::new(
                        -hx + 2.0 * hx * a as f64 / n as f64,
                        -hy + 2.0 * hy * b as f64 / n as f64,
                    );
                    let w = pose.transform(l);
                    points.push([w.x, w.y, top]);
                    cells.push(g.cell_of(w));
                    if a == 0 || a == n || b == 0 || b == n {
                        for k in 1..6 {
                            points.push([w.x, w.y, top * k as f64 / 6.0]);
                        }
                    }
                }
            }
            cells.sort();
            cells.dedup();
        }
        Ok(CarrierObservation {
            track: track.into(),
            points,
            footprint_cells: cells,
            resolution_m: g.resolution_m,
        })
    }
    fn time_s(&self) -> f64 {
        self.time_s
    }
    fn base_path_m(&self) -> f64 {
        self.path_m
    }
    fn trail(&self) -> &[Point2] {
        &self.trail
    }
    fn log(&self) -> &[LogEntry] {
        &self.log
    }
}

/// A reasoner that ranks candidates by the first entry of `prefer` their label contains
/// (those matching none keep their order, after the others) and selects every candidate; no
/// probabilities, so godhs-plus weighs by rank.
pub(super) struct Prefer(pub(super) Vec<&'static str>);

impl Reasoner for Prefer {
    fn name(&self) -> &str {
        "prefer"
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        let rank =
            |label: &str| self.0.iter().position(|p| label.contains(p)).unwrap_or(usize::MAX);
        let mut order: Vec<usize> = (0..prepared.query.candidates.len()).collect();
        order.sort_by_key(|&i| rank(&prepared.query.candidates[i].label));
        let mut ranked = prepared.clone();
        ranked.query.candidates =
            order.iter().map(|&i| prepared.query.candidates[i].clone()).collect();
        ranked.keys = order.iter().map(|&i| prepared.keys[i].clone()).collect();
        OrderReasoner.decide(&ranked)
    }
}

/// One search of the double.
pub(super) fn search_with(
    faults: Faults,
    strategy: Strategy,
    target: &str,
    reasoner: &dyn Reasoner,
    seed: u64,
) -> SearchReport {
    searched(faults, strategy, target, reasoner, seed).0
}

/// One search of the double with the embedded reasoner and settings `cfg`.
pub(super) fn search_config(faults: Faults, target: &str, cfg: &SearchConfig) -> SearchReport {
    let explored = explored(faults, cfg.seed);
    let mut robot = explored.robot.clone();
    search_robot(&mut robot, &explored, &EmbeddedReasoner, target, cfg)
        .expect("the double searches")
}

/// The double as exploration leaves it (it is seen whole from the start).
fn explored(faults: Faults, seed: u64) -> Explored<Double> {
    let robot = Double::new(faults);
    Explored {
        referee: robot.referee(),
        robot,
        time_s: 0.0,
        path_m: 0.0,
        coverage: 1.0,
        seed,
        plan_cache: Default::default(),
    }
}

/// One search of the double, and the robot after it.
pub(super) fn searched(
    faults: Faults,
    strategy: Strategy,
    target: &str,
    reasoner: &dyn Reasoner,
    seed: u64,
) -> (SearchReport, Double) {
    let explored = explored(faults, seed);
    let mut robot = explored.robot.clone();
    let cfg = SearchConfig { strategy, seed, ..SearchConfig::default() };
    let report =
        search_robot(&mut robot, &explored, reasoner, target, &cfg).expect("the double searches");
    (report, robot)
}

/// The goals the robot navigated to, in order.
pub(super) fn goals(robot: &Double) -> Vec<Point2> {
    robot
        .log
        .iter()
        .filter(|e| e.action == "navigate")
        .filter_map(|e| {
            let (x, y) = e.detail.split_once(' ')?;
            Some(Point2::new(x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// One search of the double with the embedded reasoner and seed 0.
pub(super) fn search(faults: Faults, strategy: Strategy, target: &str) -> SearchReport {
    search_with(faults, strategy, target, &EmbeddedReasoner, 0)
}

/// The units looked at (planned or skipped), in order, each once.
pub(super) fn units(r: &SearchReport) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for e in &r.trace {
        let u = match e {
            Event::Plan { carrier, feature, .. } | Event::Skip { carrier, feature, .. } => {
                (carrier.clone(), feature.clone())
            }
            _ => continue,
        };
        if !out.contains(&u) {
            out.push(u);
        }
    }
    out
}

/// The carriers in the order their units were first looked at.
pub(super) fn carrier_order(r: &SearchReport) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (c, _) in units(r) {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// The decisions of query `query` (`sort_carriers`, ...).
pub(super) fn decisions(r: &SearchReport, query: &str) -> Vec<DecisionRecord> {
    r.trace
        .iter()
        .filter_map(|e| match e {
            Event::Decision { record, .. } if record.query == query => Some(record.clone()),
            _ => None,
        })
        .collect()
}

/// Why units or carriers were skipped.
pub(super) fn skips(r: &SearchReport) -> Vec<String> {
    r.trace
        .iter()
        .filter_map(|e| match e {
            Event::Skip { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use godhs_scene::Point2;

    use super::*;
    use crate::trace::Event;
    use crate::Outcome;

    #[test]
    fn every_strategy_finds_the_orange_in_the_cabinet_of_the_scripted_robot() {
        for s in Strategy::ALL {
            let r = search(Faults::default(), s, "orange");
            assert!(
                matches!(&r.outcome, Outcome::Found { carrier, feature, .. } if carrier == "cabinet" && feature == "inside"),
                "{s:?}: {:?} {:?}",
                r.outcome,
                skips(&r)
            );
        }
        // The Oracle reads the referee and goes straight there: one unit.
        let oracle = search(Faults::default(), Strategy::Oracle, "orange");
        assert_eq!(oracle.metrics.units[0], 1);
    }

    #[test]
    fn an_arm_the_robot_will_not_send_straight_home_goes_back_the_way_it_came_before_the_base_drives(
    ) {
        // The robot refuses the straight motion home from a later view of a stop: every strategy
        // still finds the orange, the arm goes home by the views it came through, and the base
        // never drives with the arm out.
        for s in Strategy::ALL {
            let faults =
                Faults { refuse_arm: Some(RefuseArm::HomeFromLaterViews), ..Faults::default() };
            let (r, robot) = searched(faults, s, "orange", &EmbeddedReasoner, 0);
            assert!(r.metrics.success, "{s:?}: {:?} {:?}", r.outcome, skips(&r));
            assert_eq!(robot.drove_arm_out, 0, "{s:?}");
            let refused = robot.log.iter().filter(|e| e.action == "move_arm_refused").count();
            if s != Strategy::Oracle {
                assert!(refused > 0, "{s:?}: the fault never came up");
            }
        }
    }

    #[test]
    fn an_arm_the_robot_will_not_move_again_stops_the_search_as_a_fault_without_driving() {
        // After its first two motions the robot refuses every one: the arm is out at a view
        // and will not come home; the search ends as a robot fault where the base stands.
        let mut faulted = 0;
        for s in Strategy::ALL {
            let faults = Faults { refuse_arm: Some(RefuseArm::AllAfter(2)), ..Faults::default() };
            let (r, robot) = searched(faults, s, "orange", &EmbeddedReasoner, 0);
            assert_eq!(robot.drove_arm_out, 0, "{s:?}");
            if robot.joints == HOME_JOINTS {
                continue; // the orange was found before the arm was left out (the Oracle's unit)
            }
            assert!(
                matches!(&r.outcome, Outcome::RobotFault { reason } if reason.contains("could not be brought home")),
                "{s:?}: {:?} {:?}",
                r.outcome,
                skips(&r)
            );
            faulted += 1;
        }
        assert!(faulted > 0, "no strategy met the fault");
    }

    #[test]
    fn an_aborted_navigation_is_recorded_and_the_search_goes_on() {
        // Every goal near the cabinet is refused: the orange cannot be found, the cup still can.
        let faults = Faults { abort_near: Some(Point2::new(0.35, 2.0)), ..Faults::default() };
        let r = search(faults.clone(), Strategy::Coverage, "orange");
        assert!(!r.metrics.success);
        assert!(skips(&r).iter().any(|s| s.contains("navigation aborted")), "{:?}", skips(&r));
        let cup = search(faults, Strategy::Coverage, "cup");
        assert!(cup.metrics.success, "{:?}", skips(&cup));
    }

    #[test]
    fn a_carrier_whose_approach_pose_lies_in_a_pocket_is_approached_from_another() {
        // The cell the robot first drives to, to see the cabinet, lies in a pocket: the search
        // drives to another and finds the orange there.
        let (_, clean) =
            searched(Faults::default(), Strategy::Coverage, "orange", &EmbeddedReasoner, 0);
        let cabinet = Point2::new(0.35, 2.0);
        let first = goals(&clean)
            .into_iter()
            .find(|g| g.distance(cabinet) < 1.6)
            .expect("a goal near the cabinet");
        let faults = Faults { pocket: Some((first, 0.1)), ..Faults::default() };
        let (r, robot) = searched(faults, Strategy::Coverage, "orange", &EmbeddedReasoner, 0);
        assert!(r.metrics.success, "{:?}", skips(&r));
        assert!(robot.log.iter().any(|e| e.action == "navigate_failed"), "the pocket was met");
        assert!(goals(&robot).iter().all(|g| g.distance(first) >= 0.1));
    }

    #[test]
    fn a_carrier_no_approach_pose_reaches_is_skipped_after_a_bounded_number_of_tries() {
        // Every cell within reach of the cabinet lies in the pocket: a few other approach poses
        // are tried, then the cabinet is skipped saying so, and the search ends typed.
        let faults = Faults { pocket: Some((Point2::new(0.35, 2.0), 2.3)), ..Faults::default() };
        let r = search(faults, Strategy::Coverage, "orange");
        assert_eq!(r.outcome, Outcome::NotFound);
        let reason = skips(&r)
            .into_iter()
            .find(|s| s.contains("other approach poses failed too"))
            .unwrap_or_else(|| panic!("{:?}", skips(&r)));
        let tried: usize = reason
            .split("; ")
            .nth(1)
            .and_then(|t| t.split(' ').next())
            .and_then(|n| n.parse().ok())
            .expect("a count");
        assert!((1..=crate::APPROACH_TRIES).contains(&tried), "{reason}");
    }

    #[test]
    fn an_empty_scan_skips_the_carrier_with_a_typed_reason() {
        // The table's scan comes back empty: nothing to plan its units on, each skipped with the
        // planner's reason; the other carriers are still searched.
        let r = search(
            Faults { empty_scan: Some("table"), ..Faults::default() },
            Strategy::Coverage,
            "cup",
        );
        assert!(!r.metrics.success);
        let table_skips = r
            .trace
            .iter()
            .filter(|e| matches!(e, Event::Skip { carrier, .. } if carrier == "table"))
            .count();
        assert_eq!(table_skips, 3, "{}", crate::trace::to_jsonl(&r.trace));
        assert_eq!(r.metrics.carriers[0], 3, "every carrier was tried");
    }

    #[test]
    fn a_refused_open_leaves_the_inside_unsearched_and_says_why() {
        let r =
            search(Faults { refuse_open: true, ..Faults::default() }, Strategy::Godhs, "orange");
        assert!(!r.metrics.success);
        assert!(skips(&r).iter().any(|s| s.contains("cannot be opened")), "{:?}", skips(&r));
        assert!(matches!(r.outcome, Outcome::NotFound), "{:?}", r.outcome);
    }

    #[test]
    fn detections_with_nan_values_are_dropped_not_found() {
        let r = search(
            Faults { nan_detection: true, ..Faults::default() },
            Strategy::Coverage,
            "orange",
        );
        // The NaN "orange" of every view is never taken for the target: the real one is found, at
        // finite coordinates, in the cabinet.
        let Outcome::Found { position, carrier, .. } = &r.outcome else {
            panic!("{:?}", r.outcome)
        };
        assert!(position.iter().all(|v| v.is_finite()) && carrier == "cabinet");
        assert!(skips(&r).iter().any(|s| s.contains("non-finite")), "{:?}", skips(&r));
    }

    #[test]
    fn a_track_that_disappears_is_skipped_and_the_search_goes_on() {
        // The cabinet is lost after the first focused scan (of another carrier, nearer the start).
        let r = search(
            Faults { lose_track: Some("cabinet"), ..Faults::default() },
            Strategy::Coverage,
            "cup",
        );
        assert!(r.metrics.success, "{:?}", skips(&r));
        let lost = search(
            Faults { lose_track: Some("cabinet"), ..Faults::default() },
            Strategy::Coverage,
            "orange",
        );
        assert!(!lost.metrics.success);
        assert!(skips(&lost).iter().any(|s| s.contains("not tracked")), "{:?}", skips(&lost));
    }

    #[test]
    fn the_same_script_gives_the_same_trace() {
        let a = search(Faults::default(), Strategy::Godhs, "orange");
        let b = search(Faults::default(), Strategy::Godhs, "orange");
        assert_eq!(crate::trace::to_jsonl(&a.trace), crate::trace::to_jsonl(&b.trace));
    }

    #[test]
    fn a_base_standing_in_the_sensed_floors_margin_still_measures_its_way_from_there() {
        let faults = Faults { start_at_the_margin: true, ..Faults::default() };
        let robot = Double::new(faults.clone());
        let nav = godhs_robot::navigable(&robot.map, &robot.carriers, &robot.spec.base, &[]);
        let g = robot.map.geometry;
        let start = robot.pose.position();
        let s0 = g.index(g.cell_of(start)).unwrap();
        assert!(!nav[s0], "the start is in the margin");
        // From its own cell alone the base could reach nothing; from the cells around it, the room.
        let far = g.index(g.cell_of(Point2::new(1.5, 3.4))).unwrap();
        let mut own = nav.clone();
        own[s0] = true;
        assert!(godhs_robot::distance_field(&g, &own, &[s0])[far].is_infinite());
        assert!(godhs_robot::field_from(&g, &nav, start)[far].is_finite());
        // godhs-plus drops units it cannot reach: from a blocked cell it would have dropped them all.
        let r = search(faults, Strategy::GodhsPlus, "orange");
        assert!(r.trace.iter().any(|e| matches!(e, Event::Belief { .. })));
        assert!(r.metrics.success, "{:?}", skips(&r));
    }

    fn noisy() -> Option<godhs_robot::DetectorModel> {
        godhs_robot::DetectorModel::preset("realistic").ok()
    }

    #[test]
    fn with_a_perfect_detector_nothing_is_confirmed_or_looked_again() {
        for s in [Strategy::Godhs, Strategy::GodhsPlus] {
            let r = search(Faults::default(), s, "orange");
            assert!(r.metrics.success);
            assert_eq!((r.metrics.confirm_views, r.metrics.relooks), (0, 0));
            assert!(!r
                .trace
                .iter()
                .any(|e| matches!(e, Event::Unconfirmed { .. } | Event::LookAgain { .. })));
        }
    }

    #[test]
    fn under_a_noisy_detector_model_a_find_is_seen_twice_before_it_ends_the_search() {
        // The double's detector is perfect but its spec says it is not: every find is confirmed.
        for s in [Strategy::Godhs, Strategy::GodhsPlus, Strategy::Coverage] {
            let faults = Faults { detector: noisy(), ..Faults::default() };
            let r = search(faults, s, "orange");
            assert!(r.metrics.success, "{s:?}: {:?}", r.outcome);
            let seen = r
                .trace
                .iter()
                .filter(|e| matches!(e, Event::View { target_seen: true, .. }))
                .count();
            assert!(seen >= 2, "{s:?}: the find was seen in {seen} views");
        }
    }

    #[test]
    fn a_target_seen_once_in_each_of_two_looks_is_confirmed_by_the_second() {
        // The orange is reported in one view of four that frame it: never twice in one look.
        for s in [Strategy::Godhs, Strategy::GodhsPlus] {
            let faults = Faults { detector: noisy(), sparse: Some(4), ..Faults::default() };
            let r = search(faults, s, "orange");
            assert!(r.metrics.success, "{s:?}: {:?}", r.outcome);
            let t = &r.trace;
            let unconfirmed = t.iter().position(|e| matches!(e, Event::Unconfirmed { .. }));
            let found = t.iter().position(|e| matches!(e, Event::Found { .. })).unwrap();
            // The look that found it: a look again at the unit of the sighting, after it.
            let plan = t[..found].iter().rposition(|e| matches!(e, Event::Plan { .. })).unwrap();
            let unit = |e: &Event| match e {
                Event::Unconfirmed { carrier, feature, .. }
                | Event::LookAgain { carrier, feature, .. } => {
                    Some((carrier.clone(), feature.clone()))
                }
                _ => None,
            };
            let Some(u) = unconfirmed.filter(|u| *u < plan) else {
                panic!("{s:?}: no sighting before the look that found it")
            };
            assert!(plan > 0 && unit(&t[plan - 1]).is_some(), "{s:?}: not a look again");
            assert_eq!(unit(&t[plan - 1]), unit(&t[u]), "{s:?}");
            // That look saw it in one view only: the earlier look's sighting confirmed it.
            let seen = t[plan..found]
                .iter()
                .filter(|e| matches!(e, Event::View { target_seen: true, .. }))
                .count();
            assert_eq!(seen, 1, "{s:?}");
        }
    }

    #[test]
    fn a_sighting_no_other_view_saw_is_settled_by_a_view_aimed_at_it() {
        // The orange is reported by the first view that frames it and then only from within
        // 0.65 m: the unit's views, taken again, never see it twice.
        let faults = || Faults {
            detector: noisy(),
            sparse: Some(usize::MAX),
            close_m: Some(0.65),
            ..Faults::default()
        };
        for s in [Strategy::Godhs, Strategy::GodhsPlus] {
            let aimed = search_config(
                faults(),
                "orange",
                &SearchConfig {
                    strategy: s,
                    confirm_view: crate::ConfirmView::Aimed,
                    ..SearchConfig::default()
                },
            );
            assert!(aimed.metrics.success, "{s:?}: {:?} {:?}", aimed.outcome, skips(&aimed));
            let t = &aimed.trace;
            let found = t.iter().position(|e| matches!(e, Event::Found { .. })).unwrap();
            let Event::Found { position, .. } = &t[found] else { unreachable!() };
            // Found in the look that made the sighting, by its confirming view, which looks at the
            // sighting from one of the aim's distances.
            let plan = t[..found].iter().rposition(|e| matches!(e, Event::Plan { .. })).unwrap();
            assert!(!t[..plan].iter().any(|e| matches!(e, Event::Unconfirmed { .. })), "{s:?}");
            let views: Vec<[f64; 3]> = t[plan..found]
                .iter()
                .filter_map(|e| match e {
                    Event::View { camera, target_seen: true, .. } => Some(*camera),
                    _ => None,
                })
                .collect();
            assert_eq!(views.len(), 2, "{s:?}");
            let d = |a: [f64; 3], b: [f64; 3]| {
                (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
            };
            assert!(d(views[1], *position) <= 0.65, "{s:?}: {views:?} {position:?}");
            assert!(d(views[1], views[0]) >= godhs_plan::AIM_APART_M, "{s:?}: {views:?}");
            assert_eq!(aimed.metrics.confirm_views, 1, "{s:?}");
            // Taking the unit's views again instead never sees it twice in one look.
            let cfg = SearchConfig {
                strategy: s,
                confirm_view: crate::ConfirmView::Again,
                ..SearchConfig::default()
            };
            let again = search_config(faults(), "orange", &cfg);
            assert!(!again.metrics.success, "{s:?}: {:?}", again.outcome);
            assert!(again.trace.iter().any(|e| matches!(e, Event::Unconfirmed { .. })), "{s:?}");
        }
    }

    #[test]
    fn godhs_plus_takes_a_sighting_as_evidence_for_its_unit() {
        // The report weighs for its unit (plus::update_after_report): the look after it is a
        // look again at the unit, with more of the belief's mass on it than the look that made
        // the report had.
        let faults = Faults { detector: noisy(), sparse: Some(4), ..Faults::default() };
        let r = search(faults, Strategy::GodhsPlus, "orange");
        let t = &r.trace;
        let belief = |e: &Event| match e {
            Event::Belief { carrier, feature, p, .. } => {
                Some((carrier.clone(), feature.clone(), *p))
            }
            _ => None,
        };
        let mut checked = 0;
        for (k, e) in t.iter().enumerate() {
            let Event::Unconfirmed { carrier, feature, .. } = e else { continue };
            let before = t[..k].iter().rev().find_map(belief).expect("a look made the report");
            let Some(after) = t[k..].iter().find_map(belief) else { continue };
            assert_eq!(
                (&after.0, &after.1),
                (carrier, feature),
                "the look after the sighting at {k}"
            );
            assert_eq!((&before.0, &before.1), (carrier, feature));
            assert!(
                after.2 > before.2,
                "the sighting at {k} did not weigh: {before:?} then {after:?}"
            );
            checked += 1;
        }
        assert!(checked > 0, "no sighting was followed by a look: {:?}", r.outcome);
    }

    #[test]
    fn the_confirmation_radius_follows_the_detectors_position_noise() {
        use godhs_robot::DetectorModel;
        let r = |name: &str| crate::confirm_radius_m(&DetectorModel::preset(name).unwrap());
        assert!((r("realistic") - 0.113).abs() < 1e-3, "{}", r("realistic"));
        assert!((r("harsh") - 0.283).abs() < 1e-3, "{}", r("harsh"));
        assert_eq!(r("none"), crate::CONFIRM_FLOOR_M);
        for sigma in [1.0, f64::NAN, f64::INFINITY] {
            let d = DetectorModel { position_sigma_m: sigma, ..DetectorModel::default() };
            assert_eq!(crate::confirm_radius_m(&d), crate::CONFIRM_RADIUS_M, "{sigma}");
        }
        // Reports of the orange 0.2 m apart or more: the first two within harsh's radius, none
        // within realistic's.
        for (preset, confirmed) in [("harsh", true), ("realistic", false)] {
            let detector = DetectorModel::preset(preset).ok();
            let faults = Faults { detector, jitter: Some(0.2), ..Faults::default() };
            let r = search(faults, Strategy::Godhs, "orange");
            assert_eq!(r.metrics.success, confirmed, "{preset}: {:?}", r.outcome);
            if !confirmed {
                assert!(matches!(r.outcome, Outcome::NotFound), "{preset}: {:?}", r.outcome);
                assert!(r.trace.iter().any(|e| matches!(e, Event::Unconfirmed { .. })));
            }
        }
    }

    #[test]
    fn a_confused_object_outvoted_by_its_own_label_is_never_a_find() {
        // A lemon on the table, reported in every view: as a lemon in the first ten of each
        // twelve views in a row, as an orange (a label the detector takes a lemon for) in the
        // last two.
        // Each two orange reports lie within the confirmation radius, but the lemon's reports
        // there outweigh them (vote.rs), so no pair confirms: the search goes on to the orange
        // in the cabinet.
        let lemon = Some([3.0, 2.3, 0.8]);
        for s in [Strategy::Godhs, Strategy::GodhsPlus] {
            let faults = Faults {
                detector: noisy(),
                ghost: lemon,
                confuse: Some((12, 2)),
                ..Faults::default()
            };
            let r = search(faults, s, "orange");
            assert!(
                matches!(&r.outcome, Outcome::Found { carrier, .. } if carrier == "cabinet"),
                "{s:?}: {:?}",
                r.outcome
            );
            let held = |e: &Event| match e {
                Event::Unconfirmed { .. } => true,
                Event::Skip { reason, .. } => reason.contains("taken for a confusion"),
                _ => false,
            };
            assert!(r.trace.iter().any(held), "{s:?}: no report of the lemon was held back");
        }
        // Reported as an orange in three views of four, it is an orange there as far as the
        // reports tell: a pair confirms, a false find (the vote is no blanket veto).
        let faults =
            Faults { detector: noisy(), ghost: lemon, confuse: Some((4, 3)), ..Faults::default() };
        let r = search(faults, Strategy::Godhs, "orange");
        assert!(matches!(r.outcome, Outcome::FalseFind { .. }), "{:?}", r.outcome);
    }

    #[test]
    fn a_false_detection_that_persists_is_a_false_find_never_a_success() {
        // Nothing true is seen; an orange is reported on the table in every view.
        let faults = Faults { blind: true, ghost: Some([3.0, 2.3, 0.8]), ..Faults::default() };
        let cfg = SearchConfig { confirm_finds: crate::Confirm::Always, ..SearchConfig::default() };
        let r = search_config(faults, "orange", &cfg);
        assert!(matches!(r.outcome, Outcome::FalseFind { .. }), "{:?}", r.outcome);
        assert!(!r.metrics.success);
        assert_eq!(r.metrics.false_finds, 1);
        assert_eq!(r.metrics.osr, 1.0, "a failed search counts the whole house");
    }

    #[test]
    fn a_detector_of_only_false_or_no_detections_ends_by_exhaustion_with_a_typed_outcome() {
        for (flicker, s) in
            [(true, Strategy::Godhs), (true, Strategy::GodhsPlus), (false, Strategy::GodhsPlus)]
        {
            let faults = Faults { blind: true, flicker, detector: noisy(), ..Faults::default() };
            let r = search(faults, s, "orange");
            assert!(matches!(r.outcome, Outcome::NotFound), "{s:?}: {:?}", r.outcome);
            assert!(!r.metrics.success);
            // Every unit is looked at a bounded number of times.
            let units = r.metrics.units[1];
            assert!(r.metrics.relooks <= units * (crate::MAX_LOOKS - 1), "{:?}", r.metrics);
            if flicker {
                assert!(r.trace.iter().any(|e| matches!(e, Event::Unconfirmed { .. })));
            }
        }
    }

    #[test]
    fn godhs_plus_with_the_units_objective_prices_looks_in_osr() {
        let cfg = SearchConfig {
            strategy: Strategy::GodhsPlus,
            objective: crate::Objective::Units,
            ..SearchConfig::default()
        };
        let r = search_config(Faults::default(), "orange", &cfg);
        assert!(r.metrics.success);
        let costs: Vec<f64> = r
            .trace
            .iter()
            .filter_map(|e| match e {
                Event::Belief { cost_s, .. } => Some(*cost_s),
                _ => None,
            })
            .collect();
        // The first look adds a unit, its carrier and its room: 0.5/9 + 0.3/3 + 0.2/1, about 0.36; then a
        // unit of a carrier searched costs 0.5/9.
        assert!(!costs.is_empty() && costs.iter().all(|c| *c > 0.0 && *c < 0.5), "{costs:?}");
        assert!((costs[0] - (0.5 / 9.0 + 0.3 / 3.0 + 0.2)).abs() < 1e-3, "{costs:?}");
    }
}
