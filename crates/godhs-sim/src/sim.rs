//! The simulator: the robot in a scene, its sensors and actions, a simulated clock and the
//! episode log.
//!
//! The simulator owns the scene, ground truth included, and hands a searcher only what sensors
//! give: LiDAR scans folded into an occupancy map, doors and carriers recognised during
//! exploration (label, position, track id), camera detections (label, position; items without
//! ids) and carrier point clouds. Time is simulated: every action advances the clock by its
//! documented cost and is written to the log, so the same scene, seed and actions give the same
//! log byte for byte.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::{Arc, Mutex};

use godhs_scene::{CarrierId, DoorKind, Feature, Point2, Point3, Pose2, Scene};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::SimConfig;
use crate::maps::{OccupancyMap, TrueMap};
use crate::world::{Owner, World};
use godhs_robot::{arm_base_in_world, camera_from_hand, PandaModel, RobotState, HOME_JOINTS};
use godhs_robot::{descend, distance_field_until};
use godhs_robot::{
    in_frustum, incidence_to_horizontal, visibility, visible, CameraPose, Detection, DetectionKind,
    Target,
};
pub use godhs_robot::{ActionError, NavError, OPEN_REACH_M};
pub use godhs_robot::{CarrierObservation, CarrierSighting, DoorSighting, LogEntry};

/// Height of the exploration sensors (the head camera used to recognise doors and carriers).
pub const LANDMARK_SENSOR_HEIGHT_M: f64 = 1.0;

/// How far the start may be moved onto free floor, metres.
pub const START_SNAP_M: f64 = 1.0;

/// Why the simulator could not start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// No free floor within [`START_SNAP_M`] of the start pose.
    #[error("the robot starts at ({x:.2}, {y:.2}) inside a wall or furniture, with no free floor within {snap_m} m")]
    StartBlocked {
        /// Start x.
        x: f64,
        /// Start y.
        y: f64,
        /// The snapping distance tried.
        snap_m: f64,
    },
    /// The robot model could not be built.
    #[error("{0}")]
    Robot(String),
}

/// The robot in a scene.
#[derive(Debug, Clone)]
pub struct Simulator {
    scene: Scene,
    config: SimConfig,
    world: World,
    truth: TrueMap,
    map: OccupancyMap,
    panda: PandaModel,
    collision: godhs_robot::ArmCollisionModel,
    state: RobotState,
    time_s: f64,
    log: Vec<LogEntry>,
    /// The LiDAR's range noise (the only draw outside a camera view).
    rng: ChaCha8Rng,
    /// The base of each camera view's draws (see [`Simulator::detect_from`]): the simulator's
    /// seed, or one derived from it and a detector seed ([`Simulator::set_detector_seed`]).
    draws: u64,
    /// The simulator's seed.
    seed: u64,
    /// How many views have been taken from each camera pose (to 0.1 mm and 1e-4 of a
    /// quaternion component): the k-th view from a pose draws anew.
    views_from: BTreeMap<[i64; 7], u64>,
    seen_doors: BTreeSet<usize>,
    seen_carriers: BTreeMap<usize, CarrierSighting>,
    base_path_m: f64,
    item_labels: Vec<String>,
    /// Labels of the scene's items by the label of the carrier they lie on: what a false
    /// detection on a carrier of that kind is labelled from.
    plausible: BTreeMap<String, Vec<String>>,
    /// Labels the detector may take an item's label for (see [`Simulator::with_similar_labels`]).
    similar: Arc<BTreeMap<String, Vec<String>>>,
    start: Pose2,
    trail: Vec<Point2>,
    seen_items: Vec<Detection>,
    /// The exploration under way, between `Robot::explore_step`s.
    pub(crate) frontier: Option<godhs_robot::Frontier>,
    /// Arm motions already checked against the true world, shared by this simulator's clones.
    arm_checks: Arc<ArmChecks>,
    /// Drives already planned on the true map, shared by this simulator's clones.
    routes: Arc<Routes>,
}

/// The base's shortest paths on the true map, memoised exactly: a path depends only on the true
/// map (the same for every clone: it is built once, with the simulator) and the start and goal
/// cells, which key it. `None`: the goal cannot be reached. Bounded: past [`ROUTES_MAX`] paths
/// nothing more is stored.
#[derive(Debug, Default)]
struct Routes {
    map: Mutex<HashMap<(usize, usize), Option<Route>>>,
}

/// A drive's cells from start to goal, and its length in metres.
type Route = (Vec<usize>, f64);

/// Paths a simulator and its clones keep at most (a val path is a few hundred cells: about
/// 20 MB at most).
pub const ROUTES_MAX: usize = 20_000;

/// The arm's collision checks against the true world, memoised exactly: the answer for a motion
/// depends only on the scene (the same for every clone), which carriers stand open, the base
/// pose and the two configurations, keyed here by their exact bits. Bounded: past
/// [`ARM_CHECKS_MAX`] answers nothing more is stored.
#[derive(Debug, Default)]
struct ArmChecks {
    map: Mutex<HashMap<ArmKey, Option<godhs_robot::Collision>>>,
}

type ArmKey = (Vec<u32>, [u64; 3], [u64; 7], [u64; 7]);

/// Arm checks a simulator and its clones keep at most (about 30 MB).
pub const ARM_CHECKS_MAX: usize = 150_000;

impl Simulator {
    /// Puts the robot at the scene's start pose (moved onto the nearest free floor within
    /// [`START_SNAP_M`] if it stands in an obstacle, as logged) with the arm at home.
    pub fn new(scene: Scene, config: SimConfig, seed: u64) -> Result<Self, SimError> {
        let world = World::new(&scene);
        let truth = crate::maps::true_map(
            &scene,
            &world,
            config.grid_resolution_m.0,
            config.base.body_height_m,
            config.base.inflation_radius_m,
        );
        let map = OccupancyMap::new(truth.geometry);
        let panda = PandaModel::load().map_err(|e| SimError::Robot(e.to_string()))?;
        let collision = godhs_robot::ArmCollisionModel::load(panda.chain(), &config.base)
            .map_err(|e| SimError::Robot(e.to_string()))?;
        let start = scene.layout().robot_start;
        let mut item_labels: Vec<String> =
            scene.ground_truth().items.iter().map(|i| i.label.clone()).collect();
        item_labels.sort();
        item_labels.dedup();
        let mut plausible: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for item in &scene.ground_truth().items {
            if let Some(c) = scene.layout().carriers.iter().find(|c| c.id == item.carrier) {
                plausible.entry(c.label.clone()).or_default().push(item.label.clone());
            }
        }
        for v in plausible.values_mut() {
            v.sort();
            v.dedup();
        }
        let mut sim = Self {
            state: RobotState { base: start, joints: HOME_JOINTS },
            scene,
            config,
            world,
            truth,
            map,
            panda,
            collision,
            time_s: 0.0,
            log: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            draws: seed,
            seed,
            views_from: BTreeMap::new(),
            seen_doors: BTreeSet::new(),
            seen_carriers: BTreeMap::new(),
            base_path_m: 0.0,
            item_labels,
            plausible,
            similar: Arc::default(),
            start,
            trail: vec![start.position()],
            seen_items: Vec::new(),
            frontier: None,
            arm_checks: Arc::default(),
            routes: Arc::default(),
        };
        if !sim.truth.is_navigable(start.position()) {
            let g = sim.truth.geometry;
            let c0 = g.cell_of(start.position());
            let r = (START_SNAP_M / g.resolution_m).ceil() as i32;
            let mut best: Option<(f64, Point2)> = None;
            for dj in -r..=r {
                for di in -r..=r {
                    let c = (c0.0 + di, c0.1 + dj);
                    let Some(idx) = g.index(c) else { continue };
                    if !sim.truth.navigable[idx] {
                        continue;
                    }
                    let p = g.center(c);
                    let d = p.distance(start.position());
                    if d <= START_SNAP_M && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, p));
                    }
                }
            }
            let Some((d, p)) = best else {
                return Err(SimError::StartBlocked {
                    x: start.x,
                    y: start.y,
                    snap_m: START_SNAP_M,
                });
            };
            sim.state.base = Pose2::new(p.x, p.y, start.yaw_rad);
            sim.start = sim.state.base;
            sim.trail = vec![p];
            sim.record(
                "start_adjusted",
                0.0,
                0.0,
                format!(
                    "moved {d:.2} m from ({:.2}, {:.2}) to free floor ({:.2}, {:.2})",
                    start.x, start.y, p.x, p.y
                ),
            );
        }
        Ok(sim)
    }

    fn record(&mut self, action: &str, cost_s: f64, base_m: f64, detail: String) {
        self.log.push(LogEntry {
            t_s: round6(self.time_s),
            action: action.to_owned(),
            cost_s: round6(cost_s),
            base_m: round6(base_m),
            detail,
        });
        self.time_s += cost_s;
        self.base_path_m += base_m;
    }

    /// The settings.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The scene (with its ground truth: for evaluation and rendering, never for searching).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The true occupancy (for evaluation and rendering).
    pub fn true_map(&self) -> &TrueMap {
        &self.truth
    }

    /// The map built so far from LiDAR scans (M_S).
    pub fn map(&self) -> &OccupancyMap {
        &self.map
    }

    /// Where the robot actually started (the scene's start, or the free floor it was moved to).
    pub fn start_pose(&self) -> Pose2 {
        self.start
    }

    /// The robot's state.
    pub fn state(&self) -> RobotState {
        self.state
    }

    /// Simulated time so far, seconds.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Distance the base has driven, metres.
    pub fn base_path_m(&self) -> f64 {
        self.base_path_m
    }

    /// Every position the base has passed through, in order.
    pub fn trail(&self) -> &[Point2] {
        &self.trail
    }

    /// The episode log.
    pub fn log(&self) -> &[LogEntry] {
        &self.log
    }

    /// The episode log as JSON Lines.
    pub fn log_jsonl(&self) -> String {
        self.log.iter().map(|e| serde_json::to_string(e).unwrap_or_default() + "\n").collect()
    }

    /// The world's solids.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The arm's collision model (the compiled-in capsules, this base's box, the default
    /// margin).
    pub fn arm_collision(&self) -> &godhs_robot::ArmCollisionModel {
        &self.collision
    }

    /// The arm's kinematic model.
    pub fn panda(&self) -> &PandaModel {
        &self.panda
    }

    /// Doors recognised so far.
    pub fn seen_doors(&self) -> Vec<DoorSighting> {
        let l = self.scene.layout();
        self.seen_doors
            .iter()
            .filter_map(|&i| {
                let d = &l.doors[i];
                let w = l.walls.iter().find(|w| w.id == d.wall)?;
                let len = w.length_m().max(1e-9);
                Some(DoorSighting {
                    index: i,
                    center: [d.center.x, d.center.y],
                    along: [(w.end.x - w.start.x) / len, (w.end.y - w.start.y) / len],
                    width_m: d.width_m,
                    open_passage: d.kind == DoorKind::OpenPassage,
                })
            })
            .collect()
    }

    /// Items the coarse detector reported during exploration: always empty unless
    /// [`SimConfig::items_only_in_inspection`] is switched off.
    pub fn seen_items(&self) -> &[Detection] {
        &self.seen_items
    }

    /// Carriers recognised so far, by layout index.
    pub fn seen_carriers(&self) -> Vec<CarrierSighting> {
        self.seen_carriers.values().cloned().collect()
    }

    pub(crate) fn map_mut(&mut self) -> &mut OccupancyMap {
        &mut self.map
    }

    /// One LiDAR scan from the current base pose, folded into the map. Returns the beam ranges.
    pub fn lidar_scan(&mut self) -> Vec<f64> {
        let cfg = self.config.lidar;
        let base = self.state.base;
        let n = ((std::f64::consts::TAU / cfg.resolution_rad).round() as usize).max(1);
        let mut ranges = Vec::with_capacity(n);
        let origin = [base.x, base.y, cfg.height_m];
        for k in 0..n {
            let a = base.yaw_rad + k as f64 * std::f64::consts::TAU / n as f64;
            let dir = [a.cos(), a.sin(), 0.0];
            let hit = self.world.body().cast_with_normal(origin, dir, cfg.range_m);
            let mut r = hit.map_or(cfg.range_m, |(t, _)| t);
            if cfg.range_noise_m > 0.0 {
                r = (r + gaussian(&mut self.rng) * cfg.range_noise_m).clamp(0.0, cfg.range_m);
            }
            let end = Point2::new(base.x + a.cos() * r, base.y + a.sin() * r);
            // The cell of a hit is the one just inside the struck surface (against its normal),
            // so that beams grazing a corner do not mark the free side as occupied.
            let end = match hit {
                Some((_, n)) => Point2::new(end.x - n[0] * 0.01, end.y - n[1] * 0.01),
                None => end,
            };
            self.map.integrate_beam(base.position(), end, hit.is_some());
            ranges.push(r);
        }
        let cost = self.config.time.lidar_scan_s;
        self.record(
            "lidar_scan",
            cost,
            0.0,
            format!("{n} beams at ({:.2}, {:.2})", base.x, base.y),
        );
        ranges
    }

    /// Recognises doors and carriers within the exploration detector's range that are in line of
    /// sight from the head sensor. Returns how many new ones were seen.
    pub fn sense_landmarks(&mut self) -> usize {
        let range = self.config.explore.detect_range_m;
        let base = self.state.base;
        let eye = [base.x, base.y, LANDMARK_SENSOR_HEIGHT_M];
        let mut new = 0;
        let layout = self.scene.layout();
        for (i, d) in layout.doors.iter().enumerate() {
            if self.seen_doors.contains(&i) || d.center.distance(base.position()) > range {
                continue;
            }
            if self.world.body().line_of_sight(
                eye,
                [d.center.x, d.center.y, LANDMARK_SENSOR_HEIGHT_M],
                0.05,
                None,
            ) {
                self.seen_doors.insert(i);
                new += 1;
            }
        }
        let mut sightings = Vec::new();
        for (i, c) in layout.carriers.iter().enumerate() {
            if self.seen_carriers.contains_key(&i)
                || c.pose.position().distance(base.position())
                    > range + c.size_m[0].max(c.size_m[1])
            {
                continue;
            }
            let zc = c.elevation_m + c.size_m[2] / 2.0;
            let pts: Vec<[f64; 3]> = std::iter::once([c.pose.x, c.pose.y, zc])
                .chain(c.footprint().iter().map(|p| {
                    let q = Point2::new(p.x + (c.pose.x - p.x) * 0.2, p.y + (c.pose.y - p.y) * 0.2);
                    [q.x, q.y, zc]
                }))
                .chain(std::iter::once([c.pose.x, c.pose.y, c.top_z_m() - 0.02]))
                .collect();
            let seen = pts.iter().any(|p| {
                let d = ((p[0] - eye[0]).powi(2) + (p[1] - eye[1]).powi(2)).sqrt();
                d <= range
                    && self.world.optical().line_of_sight(eye, *p, 0.02, Some(Owner::Carrier(i)))
            });
            if seen {
                sightings.push((i, c.label.clone()));
            }
        }
        if !self.config.items_only_in_inspection.0 {
            let mut items = Vec::new();
            for item in &self.scene.ground_truth().items {
                let p = item.position;
                let d = ((p.x - eye[0]).powi(2) + (p.y - eye[1]).powi(2) + (p.z - eye[2]).powi(2))
                    .sqrt();
                let known = self.seen_items.iter().any(|s| s.position == [p.x, p.y, p.z]);
                if !known
                    && d <= range
                    && self.world.optical().line_of_sight(eye, [p.x, p.y, p.z], 0.01, None)
                {
                    items.push(Detection {
                        kind: DetectionKind::Item,
                        label: item.label.clone(),
                        position: [p.x, p.y, p.z],
                        distance_m: d,
                        track: None,
                    });
                }
            }
            new += items.len();
            self.seen_items.extend(items);
        }
        // Carriers keep their labels (see `maybe_confuse`).
        for (i, label) in sightings {
            let sighting = self.sighting_of(i, label);
            self.seen_carriers.insert(i, sighting);
            new += 1;
        }
        new
    }

    /// What perception reports of the scene's carrier `id` when it sees it (for tests and tools:
    /// a search learns carriers only from [`godhs_robot::Robot::carriers`]).
    pub fn sighting(&self, id: &CarrierId) -> Option<CarrierSighting> {
        let i = self.carrier_index(id.as_str()).ok()?;
        Some(self.sighting_of(i, self.scene.layout().carriers[i].label.clone()))
    }

    /// What perception reports of layout carrier `i` under `label`.
    fn sighting_of(&self, i: usize, label: String) -> CarrierSighting {
        let c = &self.scene.layout().carriers[i];
        CarrierSighting {
            track: c.id.to_string(),
            label,
            position: [c.pose.x, c.pose.y],
            yaw_rad: c.pose.yaw_rad,
            size_m: c.size_m,
            elevation_m: c.elevation_m,
            openable: c.openable,
            features: c.features.iter().collect(),
        }
    }

    /// The table of similar labels the detector confuses items among: for each label, the labels
    /// it may be taken for (the CLI and the benchmark give WordNet's siblings,
    /// `godhs_reason::similar_labels`). Without one, or for a label it lacks, a confusion takes
    /// another item label of the scene.
    pub fn with_similar_labels(mut self, table: Arc<BTreeMap<String, Vec<String>>>) -> Self {
        self.similar = table;
        self
    }

    /// Replaces the detector model (what later views draw from; exploration's sensing of
    /// carriers and doors does not use it). The robot's spec reports the new model.
    pub fn set_noise(&mut self, noise: crate::config::NoiseConfig) {
        self.config.noise = noise;
    }

    /// Draws the detector's noise anew, keeping everything else: with `detector_seed` 0 the
    /// views draw from the simulator's seed alone (the default), with any other value from a
    /// stream derived from both. The same scene, seed and actions then meet another draw of
    /// the same detector model (a benchmark's spread over draws: `godhs bench search
    /// --detector-seed`).
    pub fn set_detector_seed(&mut self, detector_seed: u64) {
        self.draws = if detector_seed == 0 {
            self.seed
        } else {
            mix(mix(self.seed, DETECTOR_SEED_KEY), detector_seed)
        };
    }

    /// The similar-label table of the scene's item labels from `similar` (a label to the labels
    /// a detector may take it for), ready for [`Simulator::with_similar_labels`].
    pub fn similar_table(
        &self,
        similar: impl Fn(&str) -> Vec<String>,
    ) -> Arc<BTreeMap<String, Vec<String>>> {
        Arc::new(self.item_labels.iter().map(|l| (l.clone(), similar(l))).collect())
    }

    /// An item's label as the detector gives it: with [`godhs_robot::DetectorModel::confusion_probability`],
    /// a similar label. Carriers keep theirs (the presets model the detection of small items;
    /// furniture recognition is taken as reliable).
    fn maybe_confuse(&self, rng: &mut ChaCha8Rng, label: &str, carrier: bool) -> String {
        let p = self.config.noise.confusion_probability;
        if carrier || p <= 0.0 || !rng.random_bool(p.clamp(0.0, 1.0)) {
            return label.to_owned();
        }
        let similar = self.similar.get(label).filter(|v| !v.is_empty());
        let pool: Vec<String> = match similar {
            Some(v) => v.clone(),
            None => self.item_labels.iter().filter(|l| *l != label).cloned().collect(),
        };
        if pool.is_empty() {
            return label.to_owned();
        }
        pool[rng.random_range(0..pool.len())].clone()
    }

    /// A Poisson draw with mean `mean` (Knuth's method; means here are small).
    fn poisson(rng: &mut ChaCha8Rng, mean: f64) -> usize {
        if mean <= 0.0 {
            return 0;
        }
        let limit = (-mean).exp();
        let mut k = 0usize;
        let mut prod: f64 = rng.random::<f64>();
        while prod > limit && k < 64 {
            k += 1;
            prod *= rng.random::<f64>();
        }
        k
    }

    /// False detections of one view: a Poisson number, each on the top of a carrier in view, in
    /// the frame, labelled from the items plausible on a carrier of its kind.
    fn false_detections(
        &self,
        rng: &mut ChaCha8Rng,
        camera: &CameraPose,
        carriers: &[usize],
    ) -> Vec<Detection> {
        let n = Self::poisson(rng, self.config.noise.false_per_view);
        let mut out = Vec::new();
        if carriers.is_empty() {
            return out;
        }
        for _ in 0..n {
            let i = carriers[rng.random_range(0..carriers.len())];
            let c = &self.scene.layout().carriers[i];
            let (u, v): (f64, f64) = (rng.random_range(-0.4..0.4), rng.random_range(-0.4..0.4));
            let q = c.pose.transform(Point2::new(u * c.size_m[0], v * c.size_m[1]));
            let p = Point3::new(q.x, q.y, c.top_z_m() + 0.05);
            let Some(d) = in_frustum(&self.config.camera, camera, p) else { continue };
            let pool =
                self.plausible.get(&c.label).filter(|v| !v.is_empty()).unwrap_or(&self.item_labels);
            if pool.is_empty() {
                continue;
            }
            let label = pool[rng.random_range(0..pool.len())].clone();
            out.push(Detection {
                kind: DetectionKind::Item,
                label,
                position: [p.x, p.y, p.z],
                distance_m: d,
                track: None,
            });
        }
        out
    }

    /// Drives the base along cells of the true map's grid (exploration's internal mover),
    /// scanning every `scan_spacing_m`. Returns the distance driven.
    pub(crate) fn drive_cells(&mut self, cells: &[usize], scan: bool) -> f64 {
        let g = self.truth.geometry;
        let spacing = self.config.explore.scan_spacing_m;
        let mut since_scan = 0.0;
        let mut total = 0.0;
        let mut prev = self.state.base.position();
        for (k, &idx) in cells.iter().enumerate().skip(1) {
            let p = g.center(g.cell(idx));
            let step = prev.distance(p);
            total += step;
            since_scan += step;
            let yaw = (p.y - prev.y).atan2(p.x - prev.x);
            self.state.base = Pose2::new(p.x, p.y, yaw);
            self.trail.push(p);
            prev = p;
            if scan && (since_scan >= spacing || k + 1 == cells.len()) {
                let leg = since_scan;
                let cost = leg / self.config.base.linear_speed_mps;
                self.record("drive", cost, leg, format!("to ({:.2}, {:.2})", p.x, p.y));
                since_scan = 0.0;
                self.lidar_scan();
                self.sense_landmarks();
            }
        }
        if !scan && total > 0.0 {
            let cost = total / self.config.base.linear_speed_mps;
            self.record("drive", cost, total, format!("to ({:.2}, {:.2})", prev.x, prev.y));
        } else if scan && since_scan > 0.0 {
            let cost = since_scan / self.config.base.linear_speed_mps;
            self.record("drive", cost, since_scan, format!("to ({:.2}, {:.2})", prev.x, prev.y));
        }
        total
    }

    /// Shortest collision-free path length from the base to `goal`, metres (on the true map,
    /// which exploration has made the robot's own). Does not move.
    pub fn path_length_to(&self, goal: Point2) -> Result<f64, NavError> {
        let (_, len) = self.plan(goal)?;
        Ok(len)
    }

    fn plan(&self, goal: Point2) -> Result<(Vec<usize>, f64), NavError> {
        if !goal.x.is_finite() || !goal.y.is_finite() {
            return Err(NavError::NotFinite);
        }
        let g = self.truth.geometry;
        let Some(gi) = g.index(g.cell_of(goal)).filter(|&i| self.truth.navigable[i]) else {
            return Err(NavError::GoalBlocked { x: goal.x, y: goal.y });
        };
        let here = self.state.base.position();
        let si = g.index(g.cell_of(here)).ok_or(NavError::Unreachable {
            x: goal.x,
            y: goal.y,
            from_x: here.x,
            from_y: here.y,
        })?;
        let known = self.routes.map.lock().ok().and_then(|m| m.get(&(si, gi)).cloned());
        let route = known.unwrap_or_else(|| {
            let mut passable = self.truth.navigable.clone();
            passable[si] = true;
            // Dijkstra stops at the goal: every cell nearer than it is settled, which is all the
            // descent back to the start reads (the same path as from the whole field).
            let (dist, _) = distance_field_until(&g, &passable, &[si], |k| k == gi);
            let route = descend(&g, &passable, &dist, gi).map(|path| (path, dist[gi]));
            if let Ok(mut m) = self.routes.map.lock() {
                if m.len() < ROUTES_MAX {
                    m.insert((si, gi), route.clone());
                }
            }
            route
        });
        route.ok_or(NavError::Unreachable { x: goal.x, y: goal.y, from_x: here.x, from_y: here.y })
    }

    /// Drives the base to `goal` along the shortest collision-free path. Time: path length over
    /// the cruise speed plus the final turn over the turning speed.
    pub fn navigate_to(&mut self, goal: Pose2) -> Result<f64, NavError> {
        if !goal.yaw_rad.is_finite() {
            return Err(NavError::NotFinite);
        }
        let (path, len) = match self.plan(goal.position()) {
            Ok(p) => p,
            Err(e) => {
                self.record("navigate_failed", 0.0, 0.0, e.to_string());
                return Err(e);
            }
        };
        let turn = godhs_scene::normalize_angle(goal.yaw_rad - self.state.base.yaw_rad);
        let cost = self.config.drive_time_s(len, turn);
        let g = self.truth.geometry;
        self.trail.extend(path.iter().skip(1).map(|&k| g.center(g.cell(k))));
        self.state.base = goal;
        self.record(
            "navigate",
            cost,
            len,
            format!("to ({:.2}, {:.2}, {:.2})", goal.x, goal.y, goal.yaw_rad),
        );
        Ok(len)
    }

    /// Moves the arm to joint configuration `q` along the straight joint-space path. Refused
    /// (nothing moves, [`ActionError::Collision`]) when the path or `q` breaks the arm's
    /// collision margin against the true world: walls, carriers as they stand, open doors, the
    /// floor, the base, itself. Time: the largest joint change over that joint's rated speed
    /// times [`crate::config::TimeModel::arm_speed_scale`].
    pub fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError> {
        self.panda.check_limits(&q)?;
        // The same collision model the planner uses, against the true world: a planner bug (or
        // a sensed map that missed something) cannot drive the arm into the furniture.
        let chain = self.panda.chain();
        let base = self.state.base;
        let solids = self.world.arm_solids();
        let key: ArmKey = (
            self.world.open_carriers(),
            [base.x, base.y, base.yaw_rad].map(f64::to_bits),
            self.state.joints.map(f64::to_bits),
            q.map(f64::to_bits),
        );
        let known = self.arm_checks.map.lock().ok().and_then(|m| m.get(&key).cloned());
        let hit = match known {
            Some(hit) => hit,
            None => {
                let hit = self
                    .collision
                    .motion_collision(chain, base, &self.state.joints, &q, solids)
                    .or_else(|| self.collision.collision(chain, base, &q, solids));
                if let Ok(mut m) = self.arm_checks.map.lock() {
                    if m.len() < ARM_CHECKS_MAX {
                        m.insert(key, hit.clone());
                    }
                }
                hit
            }
        };
        if let Some(c) = hit {
            self.record("move_arm_refused", 0.0, 0.0, c.to_string());
            return Err(ActionError::Collision(c.to_string()));
        }
        let speeds = self.panda.max_speeds();
        let cost = self.config.arm_time_s(&speeds, &self.state.joints, &q);
        self.state.joints = q;
        self.record("move_arm", cost, 0.0, format!("{q:.3?}"));
        Ok(cost)
    }

    /// The camera's pose in the world for the current base and arm.
    pub fn camera_pose(&self) -> CameraPose {
        let hand = self.panda.forward(&self.state.joints);
        arm_base_in_world(self.state.base) * camera_from_hand(hand)
    }

    fn carrier_index(&self, id: &str) -> Result<usize, ActionError> {
        self.scene
            .layout()
            .carriers
            .iter()
            .position(|c| c.id.as_str() == id)
            .ok_or_else(|| ActionError::UnknownCarrier(id.to_owned()))
    }

    /// Opens (or, with `open = false`, closes) a carrier's doors or drawers.
    pub fn set_open(&mut self, id: &CarrierId, open: bool) -> Result<(), ActionError> {
        let i = self.carrier_index(id.as_str())?;
        let c = &self.scene.layout().carriers[i];
        if !c.openable {
            return Err(ActionError::NotOpenable(id.to_string()));
        }
        let front = c.pose.transform(Point2::new(c.size_m[0] / 2.0, 0.0));
        let d = front.distance(self.state.base.position());
        if d > OPEN_REACH_M {
            return Err(ActionError::OutOfReach {
                id: id.to_string(),
                distance_m: d,
                reach_m: OPEN_REACH_M,
            });
        }
        if self.world.is_open(i) != open {
            self.world.set_open(i, open);
            let cost = self.config.time.open_close_s;
            self.record(if open { "open" } else { "close" }, cost, 0.0, id.to_string());
        }
        Ok(())
    }

    /// What the hand camera sees from its current pose (one inspection view).
    pub fn look(&mut self) -> Vec<Detection> {
        let cam = self.camera_pose();
        let dets = self.detect_from(&cam);
        // Perception tracks the carriers it sees in a view as it does those seen exploring.
        for d in dets.iter().filter(|d| d.kind == DetectionKind::Carrier) {
            let Some(i) = d.track.as_deref().and_then(|t| self.carrier_index(t).ok()) else {
                continue;
            };
            if !self.seen_carriers.contains_key(&i) {
                let sighting = self.sighting_of(i, d.label.clone());
                self.seen_carriers.insert(i, sighting);
            }
        }
        let cost = self.config.time.look_s;
        let p = cam.translation.vector;
        self.record(
            "look",
            cost,
            0.0,
            format!("from ({:.2}, {:.2}, {:.2}): {} detections", p.x, p.y, p.z, dets.len()),
        );
        dets
    }

    /// What a camera at `camera` would see (no time passes; the planner and tests use this to
    /// evaluate views).
    ///
    /// A noisy detector's draws for this view come from a stream of its own, derived from the
    /// simulator's seed, the camera pose and how many views were taken from that pose before;
    /// within the view, each carrier and item draws from its own stream, and the false
    /// detections from another. So a view's detections do not depend on what was seen before
    /// it elsewhere: a change to a search that adds or moves some views leaves the draws of
    /// the views it does not touch as they were, and a paired comparison measures the change
    /// rather than a new draw of every later view. Views stay independent (a pose seen again
    /// draws anew), as the detector model assumes.
    pub fn detect_from(&mut self, camera: &CameraPose) -> Vec<Detection> {
        let cfg = self.config.camera;
        let mut out = Vec::new();
        let layout = self.scene.layout();
        let mut found: Vec<(usize, Detection)> = Vec::new();
        for (i, c) in layout.carriers.iter().enumerate() {
            let t = Target {
                center: Point3::new(c.pose.x, c.pose.y, c.elevation_m + c.size_m[2] / 2.0),
                half: [c.size_m[0] / 2.0, c.size_m[1] / 2.0, c.size_m[2] / 2.0],
                yaw_rad: c.pose.yaw_rad,
            };
            if let Some(d) =
                visible(&cfg, camera, &t, self.world.optical(), Some(Owner::Carrier(i)))
            {
                found.push((
                    i,
                    Detection {
                        kind: DetectionKind::Carrier,
                        label: c.label.clone(),
                        position: [t.center.x, t.center.y, t.center.z],
                        distance_m: d,
                        track: Some(c.id.to_string()),
                    },
                ));
            }
        }
        let n = self.config.noise;
        let noisy = !n.is_perfect();
        let eye = camera.translation.vector;
        let eye = [eye.x, eye.y, eye.z];
        // Each detection with its hidden share and incidence (zero for carriers and for a
        // perfect detector, which needs neither), and the key of its draws' stream.
        let mut found: Vec<(Detection, f64, f64, u64)> = found
            .into_iter()
            .map(|(i, d)| (d, 0.0, 0.0, stream_key(DetectionKind::Carrier, i)))
            .collect();
        let in_view: Vec<usize> = found
            .iter()
            .filter_map(|(d, _, _, _)| d.track.as_deref())
            .filter_map(|t| layout.carriers.iter().position(|c| c.id.as_str() == t))
            .collect();
        for (k, item) in self.scene.ground_truth().items.iter().enumerate() {
            let t = Target {
                center: item.position,
                half: [item.size_m[0] / 2.0, item.size_m[1] / 2.0, item.size_m[2] / 2.0],
                yaw_rad: 0.0,
            };
            let position = [item.position.x, item.position.y, item.position.z];
            let seen = if noisy {
                visibility(&cfg, camera, &t, self.world.optical(), None)
                    .map(|v| (v.distance_m, v.hidden_share, incidence_to_horizontal(eye, position)))
            } else {
                visible(&cfg, camera, &t, self.world.optical(), None).map(|d| (d, 0.0, 0.0))
            };
            if let Some((d, hidden, incidence)) = seen {
                found.push((
                    Detection {
                        kind: DetectionKind::Item,
                        label: item.label.clone(),
                        position,
                        distance_m: d,
                        track: None,
                    },
                    hidden,
                    incidence,
                    stream_key(DetectionKind::Item, k),
                ));
            }
        }
        if !noisy {
            out.extend(found.into_iter().map(|(d, _, _, _)| d));
            return out;
        }
        let view = self.view_seed(camera);
        for (mut det, hidden, incidence, key) in found {
            let mut rng = ChaCha8Rng::seed_from_u64(mix(view, key));
            let p_miss = n.miss(det.distance_m, incidence, hidden);
            if p_miss > 0.0 && rng.random_bool(p_miss) {
                continue;
            }
            det.label =
                self.maybe_confuse(&mut rng, &det.label, det.kind == DetectionKind::Carrier);
            if n.position_sigma_m > 0.0 && det.kind == DetectionKind::Item {
                for v in &mut det.position {
                    *v += gaussian(&mut rng) * n.position_sigma_m;
                }
            }
            out.push(det);
        }
        if n.false_per_view > 0.0 {
            let mut rng = ChaCha8Rng::seed_from_u64(mix(view, FALSE_DETECTIONS_KEY));
            let extra = self.false_detections(&mut rng, camera, &in_view);
            out.extend(extra);
        }
        out
    }

    /// The seed of one view's draws: the simulator's seed, the camera pose (to 0.1 mm and
    /// 1e-4 of a unit quaternion's components) and the number of views from that pose
    /// before this one, which it counts.
    fn view_seed(&mut self, camera: &CameraPose) -> u64 {
        let t = camera.translation.vector;
        let q = camera.rotation.coords;
        let k = |v: f64| (v * 1e4).round() as i64;
        let key = [k(t.x), k(t.y), k(t.z), k(q.x), k(q.y), k(q.z), k(q.w)];
        let count = self.views_from.entry(key).or_insert(0);
        let nth = *count;
        *count += 1;
        key.iter().fold(mix(self.draws, nth), |h, &v| mix(h, v as u64))
    }

    /// Focused scanning of a carrier (Algorithm 1, line 12): its surface points visible from the
    /// given camera positions (by default, from the base at two heights), sampled every grid
    /// cell, and the floor cells it occupies (M_C*: the projected points, holes filled). Takes
    /// [`crate::config::TimeModel::focused_scan_s`] and is logged.
    pub fn focused_scan(
        &mut self,
        id: &CarrierId,
        viewpoints: Option<&[Point3]>,
    ) -> Result<CarrierObservation, ActionError> {
        let obs = self.scan_of(id, viewpoints)?;
        let cost = self.config.time.focused_scan_s;
        self.record(
            "focused_scan",
            cost,
            0.0,
            format!("{}: {} points", obs.track, obs.points.len()),
        );
        Ok(obs)
    }

    /// What [`Simulator::focused_scan`] sees, without the time it takes or its log entry (a
    /// depth camera streaming beside the robot's actions: the ROS 2 server's carrier clouds).
    pub fn scan_of(
        &self,
        id: &CarrierId,
        viewpoints: Option<&[Point3]>,
    ) -> Result<CarrierObservation, ActionError> {
        let i = self.carrier_index(id.as_str())?;
        let c = self.scene.layout().carriers[i].clone();
        let base = self.state.base;
        let default_views = [Point3::new(base.x, base.y, 0.8), Point3::new(base.x, base.y, 1.4)];
        let views: &[Point3] = viewpoints.unwrap_or(&default_views);
        let step = self.truth.geometry.resolution_m;
        let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
        let (z0, z1) = (c.elevation_m, c.top_z_m());
        let mut points = Vec::new();
        // (local point, outward local normal) samples on the top and four side faces.
        let mut samples: Vec<([f64; 3], [f64; 3])> = Vec::new();
        let n = |len: f64| ((len / step).ceil() as usize).max(1);
        for a in 0..=n(2.0 * hx) {
            for b in 0..=n(2.0 * hy) {
                let x = -hx + 2.0 * hx * a as f64 / n(2.0 * hx) as f64;
                let y = -hy + 2.0 * hy * b as f64 / n(2.0 * hy) as f64;
                samples.push(([x, y, z1], [0.0, 0.0, 1.0]));
            }
        }
        for k in 0..=n(z1 - z0) {
            let z = z0 + (z1 - z0) * k as f64 / n(z1 - z0) as f64;
            for a in 0..=n(2.0 * hx) {
                let x = -hx + 2.0 * hx * a as f64 / n(2.0 * hx) as f64;
                samples.push(([x, -hy, z], [0.0, -1.0, 0.0]));
                samples.push(([x, hy, z], [0.0, 1.0, 0.0]));
            }
            for b in 0..=n(2.0 * hy) {
                let y = -hy + 2.0 * hy * b as f64 / n(2.0 * hy) as f64;
                samples.push(([-hx, y, z], [-1.0, 0.0, 0.0]));
                samples.push(([hx, y, z], [1.0, 0.0, 0.0]));
            }
        }
        let (s, co) = c.pose.yaw_rad.sin_cos();
        for (lp, ln) in samples {
            let wp = c.pose.transform(Point2::new(lp[0], lp[1]));
            let wn = [co * ln[0] - s * ln[1], s * ln[0] + co * ln[1], ln[2]];
            let p = [wp.x, wp.y, lp[2]];
            let seen = views.iter().any(|v| {
                let to_view = [v.x - p[0], v.y - p[1], v.z - p[2]];
                let facing = to_view[0] * wn[0] + to_view[1] * wn[1] + to_view[2] * wn[2] > 0.0;
                facing
                    && self.world.optical().line_of_sight(
                        [v.x, v.y, v.z],
                        p,
                        0.02,
                        Some(Owner::Carrier(i)),
                    )
            });
            if seen {
                points.push([round6(p[0]), round6(p[1]), round6(p[2])]);
            }
        }
        let g = self.truth.geometry;
        let set: Vec<usize> =
            points.iter().filter_map(|p| g.index(g.cell_of(Point2::new(p[0], p[1])))).collect();
        // Fill the footprint between the seen boundary points (holes only; a local window).
        let footprint_cells: Vec<(i32, i32)> =
            godhs_robot::fill_holes_of_cells(&g, &set).into_iter().map(|k| g.cell(k)).collect();
        Ok(CarrierObservation {
            track: c.id.to_string(),
            points,
            footprint_cells,
            resolution_m: step,
        })
    }

    /// Whether any item of `label` is inside the camera's current view (ground-truth check for
    /// evaluation, never for searching).
    pub fn truth_items_in_view(&self, camera: &Isometry3<f64>, label: &str) -> Vec<usize> {
        let cfg = self.config.camera;
        self.scene
            .ground_truth()
            .items
            .iter()
            .enumerate()
            .filter(|(_, i)| i.label == label)
            .filter(|(_, i)| {
                let t = Target {
                    center: i.position,
                    half: [i.size_m[0] / 2.0, i.size_m[1] / 2.0, i.size_m[2] / 2.0],
                    yaw_rad: 0.0,
                };
                visible(&cfg, camera, &t, self.world.optical(), None).is_some()
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// The features of carriers, for convenience.
    pub fn carrier_features(&self, id: &CarrierId) -> Option<Vec<Feature>> {
        self.scene.layout().carrier(id).map(|c| c.features.iter().collect())
    }
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// The stream key of a view's false detections (carriers and items use their index, with the
/// kind in the top bits).
const FALSE_DETECTIONS_KEY: u64 = u64::MAX;

/// The key that sets a detector seed's draws apart from the simulator's own.
const DETECTOR_SEED_KEY: u64 = 0xde7e_c7a5_eed0_0001;

/// The stream key of a carrier's or an item's draws in a view.
fn stream_key(kind: DetectionKind, index: usize) -> u64 {
    let tag = if kind == DetectionKind::Carrier { 1u64 << 62 } else { 2u64 << 62 };
    tag | index as u64
}

/// Folds `v` into the hash `h` ([`splitmix64`] over their combination): stable across
/// platforms and Rust versions, unlike the standard library's hashers.
fn mix(h: u64, v: u64) -> u64 {
    splitmix64(h ^ v.wrapping_add(0x9e37_79b9_7f4a_7c15).wrapping_add(h << 6).wrapping_add(h >> 2))
}

/// SplitMix64's finaliser: a well-mixed 64-bit value from `z` (the simulator's view seeds, the
/// benchmark's episode seeds).
pub fn splitmix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A standard normal draw (Box-Muller) from the seeded generator.
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
