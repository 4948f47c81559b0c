//! The planner pipeline (paper Sec. III-B, Fig. 4): feature -> EE poses -> chassis poses ->
//! IK-checked pairs -> ordered stops.
//!
//! 1. **Feature points** from the carrier's scan ([`crate::features`]).
//! 2. **Chassis candidates**: navigable cells of the map (the base's centre, its footprint
//!    inflated, so every candidate is collision-free) at [`PlanConfig::chassis_min_m`] to
//!    [`PlanConfig::chassis_max_m`] from the carrier's box, on a lattice of
//!    [`PlanConfig::chassis_step_m`], reachable from the start; each faces the nearest point of
//!    the box (the arm is mounted forward). Distances are searched in a window around the box
//!    and the start, and over the whole map when some free cell of the ring is out of reach
//!    within it (the way from the start can leave the window: in val house 38 a dresser 4 m
//!    from the robot, whose window's way was blocked by a dining table and six chairs, was
//!    skipped and never searched; in val house 99 only a dresser's back was reachable in the
//!    window, and its inside was skipped).
//! 3. **EE candidates**: camera positions on rings around the box (above it for the top, beside
//!    it at several heights for the sides, low for the bottom, before the opening for the
//!    inside at five heights from its floor to above its top), each looking at the centroids
//!    of 0.5 m tiles of the feature and at its centroid;
//!    kept when the camera is in free space, some chassis candidate passes the geometric
//!    reachability test ([`reaches`]) and neither the camera nor the wrist behind it lies
//!    inside that chassis pose's base. Each covers the feature points of
//!    [`crate::view::covers`].
//! 4. **Greedy set cover** of the feature points by EE candidates until
//!    [`PlanConfig::coverage_target`] of them are covered or no candidate adds any.
//! 5. **Greedy chassis cover** (deterministic: most uncovered EE poses reached, ties to the
//!    shorter drive from the start, then the lower index) until every selected EE pose is
//!    reached geometrically.
//! 6. **IK** (Levenberg-Marquardt, [`crate::ik`]) for every pair of a selected chassis pose and an
//!    EE pose it reaches; an EE pose is assigned to the first chassis pose (in greedy order) with
//!    a converged solution. The camera's field of view is symmetric, so a view rolled by pi
//!    covers the same points: IK tries roll 0, then pi. A view that none of the picked chassis
//!    poses solves is tried from the nearest [`PlanConfig::extra_chassis_tries`] other chassis
//!    candidates that reach it (added to the stops when one does). EE poses still unsolved are dropped
//!    and steps 4 to 6 repeat once more without them (at most [`PlanConfig::rounds`] rounds), so
//!    the coverage lost to failed IK is won back where other views can.
//! 7. **Fallback tier**: when steps 2 to 6 leave the feature below the coverage target (the
//!    ring has no free floor, a table ringed by chairs; no view from it survived IK and the
//!    collision checks; or its views cover only part), the planner goes on from what the ring
//!    covered with chassis poses from [`PlanConfig::chassis_max_m`] out to
//!    [`PlanConfig::far_max_m`] (the ring's lattice, free and reachable cells, which includes
//!    the gaps between chairs) and camera positions farther from the box (sides 1.1 and 1.4 m,
//!    bottoms 0.85 and 1.1 m, insides 1.05 and 1.3 m before the opening) and, for tops, rings
//!    0.5 and 0.9 m above the top and at the arm's highest poses (1.8 m), all looking down.
//!    Steps 4 to 6 run again over the ring's and the new candidates together (failed views
//!    stay failed). The cost: a second candidate pass and up to [`PlanConfig::rounds`] more
//!    rounds, paid only by features the ring leaves short; [`PlanStats::fallback`] says why it
//!    ran and [`PlanStats::far_views`] what it added. Nothing the ring reached is replaced, so
//!    a plan is never worse than the ring's.
//! 8. **Partial views**: a feature below the target is planned with the best views found and
//!    its coverage reported ([`PoseMap::coverage`], [`PoseMap::coverage_met`]); it fails only
//!    when no view sees any of it ([`PlanError::NothingReachable`]) or no free floor lies within
//!    [`PlanConfig::far_max_m`] ([`PlanError::NoChassisPose`]).
//!    For the inside of an openable carrier, when no view's stop is within
//!    [`godhs_robot::OPEN_REACH_M`] of its front, the nearest such chassis candidate joins the
//!    plan as a stop without views, where the executor opens it first.
//! 9. **Ordering** ([`PoseMap::ordered`]) of the stops and of the views at each stop.
//!
//! The outcome says what was achieved: coverage of the feature's points, whether the target was
//! met, and counts for every stage. Typed errors cover what cannot be planned at all
//! ([`PlanError`]). Every kept view's arm configuration keeps the robot's collision margin from
//! the solids within the arm's reach (the carrier open for the inside, its doors standing open
//! at 90 degrees: [`godhs_robot::open_door_solids`]), the
//! floor, the base and itself ([`godhs_robot::ArmCollisionModel`]; the paper leaves this to
//! MoveIt): a colliding IK solution sends IK on to its other seeds and restarts before the pair
//! is dropped. The base's collisions are checked by the inflated map. The arm's motions between
//! views are not checked yet.

use std::sync::Arc;

use godhs_robot::CarrierObservation;
use godhs_robot::GridGeometry;
use godhs_robot::RobotSpec;
use godhs_robot::Solid;
use godhs_robot::OPEN_REACH_M;
use godhs_robot::{arm_base_in_world, camera_from_hand, PandaModel, ARM_MOUNT, HOME_JOINTS};
use godhs_robot::{ArmCollisionModel, Collision, CollisionModelError, PandaChain};
use godhs_scene::{Feature, Point2, Pose2};
use nalgebra::Isometry3;
use serde::Serialize;

use crate::cache::PlanCache;
use crate::features::{extract, CarrierModel, FeatureConfig, FeatureError, FeatureRegion};
use crate::ik::{IkConfig, IkOutcome, Joints, PandaIk};
use crate::nav::{NavWindow, WINDOW_MARGIN_M};
use crate::order;
use crate::view::{covers, EePose, Occluders, ViewConfig};

/// Planner settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanConfig {
    /// Feature extraction.
    pub features: FeatureConfig,
    /// Coverage conditions.
    pub view: ViewConfig,
    /// Share of the feature's points to cover.
    pub coverage_target: f64,
    /// IK settings for planning (fewer restarts than the acceptance test: a failed pair costs
    /// little, another view or chassis pose usually serves).
    pub ik: IkConfig,
    /// Nearest chassis pose to the carrier's box (base centre to box), metres.
    pub chassis_min_m: f64,
    /// Farthest chassis pose from the carrier's box, metres.
    pub chassis_max_m: f64,
    /// Lattice spacing of chassis candidates, metres.
    pub chassis_step_m: f64,
    /// Spacing of camera positions along a ring, metres.
    pub ring_step_m: f64,
    /// Set-cover / chassis / IK rounds per tier (each round replaces the chosen views that no
    /// chassis pose solved). 16, chosen on the first 10 ProcTHOR *train* houses (`godhs bench
    /// planner --scenes houses-train.jsonl --limit 10`, fallback tier on): 763 of 975 carrier
    /// features planned with 16 against 739 with 8, coverage of planned features 90.6% with
    /// both, median planning time 10.3 ms with both (p90 68 against 50 ms). Before, 8 had been
    /// chosen on our test room's fridge inside (coverage 43.8% with 3 rounds, over 80% with 8).
    pub rounds: usize,
    /// Whether a view's arm configuration must keep the robot's collision margin from the
    /// world's solids, the floor, the base and itself ([`godhs_robot::ArmCollisionModel`]); off
    /// only to measure what the check costs.
    pub arm_collisions: bool,
    /// Chassis poses beyond the greedy cover's tried for a view that none of those solves (the
    /// nearest by drive that reach it geometrically), before the view is dropped: a view
    /// refused for collisions from one side is often clear from another. 3 is a guess, not
    /// fitted: it did not change that test room's coverage, and no split was scored for it.
    pub extra_chassis_tries: usize,
    /// The farthest chassis pose of the fallback tier (base centre to box), metres: when the
    /// ring ([`Self::chassis_min_m`] to [`Self::chassis_max_m`]) leaves the feature below
    /// [`Self::coverage_target`], the planner goes on from farther out with views farther from
    /// the carrier and from the arm's highest poses (see the module docs); at most
    /// [`Self::chassis_max_m`] turns it off. 1.8 m: the camera sits up to 0.9 m ahead of the base
    /// (the arm's reach), so views from there are still within 1 m of the box, far inside the
    /// camera's 3 m range, and every obstacle the arm could touch still lies within the
    /// occluder and obstacle windows. From the geometry, not fitted on any split.
    pub far_max_m: f64,
}

impl Default for PlanConfig {
    fn default() -> Self {
        Self {
            features: FeatureConfig::default(),
            view: ViewConfig::default(),
            coverage_target: 0.95,
            ik: IkConfig { restarts: 6, ..IkConfig::default() },
            chassis_min_m: 0.3,
            chassis_max_m: 1.0,
            chassis_step_m: 0.15,
            ring_step_m: 0.35,
            rounds: 16,
            arm_collisions: true,
            extra_chassis_tries: 3,
            far_max_m: 1.8,
        }
    }
}

impl PlanConfig {
    /// The planner as it was before whole-arm collision checking landed (issue 28): no arm
    /// collision checks, 3 rounds, no chassis tries beyond the greedy cover's. For before and
    /// after figures only: its views may drive the arm into the furniture.
    pub fn without_arm_collisions() -> Self {
        Self {
            arm_collisions: false,
            rounds: 3,
            extra_chassis_tries: 0,
            far_max_m: 1.0,
            ..Self::default()
        }
    }
}

/// Why a feature could not be planned at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
#[serde(tag = "error", rename_all = "snake_case")]
pub enum PlanError {
    /// The feature could not be extracted.
    #[error(transparent)]
    Feature(#[from] FeatureError),
    /// No free floor near the carrier is reachable from the start (a carrier boxed in, or in a
    /// corner with no free side).
    #[error("carrier {carrier}: no free floor within {max_m} m of it is reachable from the start")]
    NoChassisPose {
        /// The carrier.
        carrier: String,
        /// The distance searched, metres.
        max_m: f64,
    },
    /// No camera pose that sees the feature is reachable by the arm from any free floor (for
    /// example, a feature too low for the arm: the paper's failure mode (i)).
    #[error("carrier {carrier}: no reachable camera pose sees its {feature} (points at z {z_min:.2}..{z_max:.2} m; {candidates} candidate views, {ik_failed} failed IK, {collided} IK solutions refused for collisions)")]
    NothingReachable {
        /// The carrier.
        carrier: String,
        /// The feature.
        feature: Feature,
        /// Lowest feature point, metres.
        z_min: f64,
        /// Highest feature point, metres.
        z_max: f64,
        /// Camera candidates that saw any point.
        candidates: usize,
        /// Views whose IK failed from every chassis pose tried.
        ik_failed: usize,
        /// Converged IK solutions refused because the arm would collide.
        collided: usize,
    },
}

/// One camera view at a stop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct View {
    /// The camera pose.
    pub ee: EePose,
    /// Arm joints reaching it from the stop.
    pub joints: Joints,
    /// Feature points this view covers.
    pub covers: usize,
}

/// One chassis pose and the views taken from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stop {
    /// Base pose.
    pub base: Pose2,
    /// Views from this base.
    pub views: Vec<View>,
}

/// Counts of every stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PlanStats {
    /// Feature points.
    pub points: usize,
    /// Chassis candidates.
    pub chassis_candidates: usize,
    /// Camera candidates that see at least one point and are reachable geometrically.
    pub ee_candidates: usize,
    /// Views chosen by set cover (all rounds).
    pub ee_selected: usize,
    /// Chassis poses chosen by the greedy cover (all rounds).
    pub chassis_selected: usize,
    /// IK problems solved (pairs times rolls tried).
    pub ik_calls: usize,
    /// Of which converged to a configuration free of collisions.
    pub ik_converged: usize,
    /// Converged IK solutions refused because the arm would collide (each problem tries its
    /// other seeds and restarts after a refusal).
    pub ik_collisions: usize,
    /// Those refusals by what the arm would hit.
    pub collisions: CollisionCounts,
    /// Chosen views dropped because no pair solved.
    pub ee_dropped: usize,
    /// Rounds run (both tiers).
    pub rounds: usize,
    /// Why the fallback tier ran, if it did.
    pub fallback: Option<Fallback>,
    /// Chassis candidates of the fallback tier.
    pub far_chassis_candidates: usize,
    /// Camera candidates of the fallback tier.
    pub far_ee_candidates: usize,
    /// Views of the plan taken from the fallback tier's camera candidates.
    pub far_views: usize,
}

/// Why the planner went beyond the ring of chassis poses round a carrier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// No free floor of the ring is reachable (a table ringed by chairs, a carrier in a
    /// corner), or none where the arm at home keeps its margin.
    NoRingPose,
    /// The ring has poses, but no view from them survived IK and the collision checks.
    RingNothingReachable,
    /// The ring's views cover some of the feature, less than the coverage target.
    RingBelowTarget,
}

impl Fallback {
    /// The name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NoRingPose => "no_ring_pose",
            Self::RingNothingReachable => "ring_nothing_reachable",
            Self::RingBelowTarget => "ring_below_target",
        }
    }
}

/// Refused IK solutions by what the arm would hit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct CollisionCounts {
    /// A wall or carrier (doors included).
    pub world: usize,
    /// The floor.
    pub floor: usize,
    /// The robot's base.
    pub base: usize,
    /// The arm itself.
    pub self_collision: usize,
    /// A configuration that is not a finite number.
    pub invalid: usize,
}

impl CollisionCounts {
    /// Counts one refusal.
    pub fn add(&mut self, c: &Collision) {
        match c {
            Collision::World { .. } => self.world += 1,
            Collision::Floor { .. } => self.floor += 1,
            Collision::Base { .. } => self.base += 1,
            Collision::SelfCollision { .. } => self.self_collision += 1,
            Collision::NotFinite => self.invalid += 1,
        }
    }

    /// Adds another count.
    pub fn merge(&mut self, o: &Self) {
        self.world += o.world;
        self.floor += o.floor;
        self.base += o.base;
        self.self_collision += o.self_collision;
        self.invalid += o.invalid;
    }
}

/// The planner's unordered result: stops in generation order (greedy selection), each with its
/// views in generation order (the dictionary P_CH^EE of the paper).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseMap {
    /// The carrier.
    pub carrier: String,
    /// The feature.
    pub feature: Feature,
    /// Where the robot stands when planning starts.
    pub start: Pose2,
    /// Centroid of M_C (eq. 7).
    pub centroid: [f64; 2],
    /// Stops in generation order.
    pub stops: Vec<Stop>,
    /// Feature points covered by the views.
    pub covered: usize,
    /// `covered / points`.
    pub coverage: f64,
    /// The coverage asked for.
    pub coverage_target: f64,
    /// Whether it was reached.
    pub coverage_met: bool,
    /// Navigation distances: node 0 the start, node `i + 1` stop `i`.
    pub ch_distances: Vec<Vec<f64>>,
    /// The camera position at each stop with the arm at home (where each stop's views start).
    pub home_cameras: Vec<[f64; 3]>,
    /// Stage counts.
    pub stats: PlanStats,
}

/// How to order the views at each stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EeOrder {
    /// As generated (set-cover order).
    Generation,
    /// The paper's lexicographic sort by z, y, x, psi, theta, phi (ascending: lowest view first).
    Lexicographic,
    /// The same keys, descending: highest view first. The paper does not say which way its sort
    /// runs; the arm's home view (1.14 m up) is above most views, so this one starts nearer it.
    LexicographicDown,
    /// Shortest open path from the arm's home view (exact up to 12 views).
    Shortest,
}

/// How to order the stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChOrder {
    /// As generated (greedy-cover order).
    Generation,
    /// The paper's polar angle sort (eq. 7), clockwise.
    Polar,
    /// Polar, entered nearest the start, the shorter way round, cut at a wall gap.
    StartAwarePolar,
    /// Shortest open path from the start over navigation distances (exact up to 12 stops).
    Shortest,
}

/// Lengths and time of one ordering.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathMetrics {
    /// Camera travel: from each stop's home view through its views, summed, metres.
    pub ee_path_m: f64,
    /// Base travel: from the start through the stops, by navigation distance, metres.
    pub ch_path_m: f64,
    /// Execution time by the simulator's time model, seconds.
    pub time_s: f64,
}

/// The carrier's doors, standing open, when `feature` is its inside and it opens.
fn open_doors(carrier: &CarrierModel, feature: Feature) -> Vec<Solid> {
    if feature != Feature::Inside || !carrier.openable {
        return Vec::new();
    }
    godhs_robot::open_door_solids(carrier.index, &carrier.shape())
}

/// IK's seeds for a view: the previous view's joints at this stop (when not home), then home.
fn seeds(seed: &Joints) -> Vec<Joints> {
    if *seed == HOME_JOINTS {
        vec![HOME_JOINTS]
    } else {
        vec![*seed, HOME_JOINTS]
    }
}

/// Margin round a carrier's box within which occluders and arm obstacles are gathered, metres.
pub(crate) const WINDOW_REACH_M: f64 = 1.5;

/// How far the arm reaches from its mount, metres (the Panda: 0.855 m; rounded up).
const ARM_REACH_M: f64 = 0.9;

/// The robot-dependent parts of planning, built once.
#[derive(Debug, Clone)]
pub struct Planner {
    /// Settings.
    pub config: PlanConfig,
    ik: PandaIk,
    chain: PandaChain,
    collision: ArmCollisionModel,
    speeds: Vec<f64>,
    sim: RobotSpec,
    hand_from_camera: Isometry3<f64>,
    /// The memo shared by the searches of one house, if any.
    cache: Option<Arc<PlanCache>>,
}

/// Wall time of a plan's phases (accumulated over calls), for benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanTimes {
    /// Surface points of the feature from the scan.
    pub features: std::time::Duration,
    /// The navigation window, chassis candidates and camera candidates.
    pub candidates: std::time::Duration,
    /// Set cover with IK and the collision checks.
    pub ik: std::time::Duration,
    /// Navigation distances between the stops, and ordering (the caller adds its own).
    pub ordering: std::time::Duration,
    /// Looking the plan up in the house's memo, and storing it ([`PlanCache`]).
    pub memo: std::time::Duration,
}

/// Why a planner could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PlannerError {
    /// The arm's kinematic model did not load.
    #[error(transparent)]
    Robot(#[from] godhs_robot::RobotModelError),
    /// The arm's collision model did not load.
    #[error(transparent)]
    Collision(#[from] CollisionModelError),
}

/// What the planner needs of the world: the navigable map and the solids that hide things.
#[derive(Debug, Clone, Copy)]
pub struct World<'a> {
    /// The map's grid.
    pub map: &'a GridGeometry,
    /// Navigable cells (the base's centre; the footprint is inflated in).
    pub navigable: &'a [bool],
    /// Solids that hide things from the camera.
    pub solids: &'a [Solid],
}

impl Planner {
    /// A planner for the robot of `sim` (its camera, base, time model) with the compiled-in
    /// Panda model and collision capsules (default margin) and `config`.
    pub fn new(sim: &RobotSpec, config: PlanConfig) -> Result<Self, PlannerError> {
        let model = PandaModel::load()?;
        let collision = ArmCollisionModel::load(model.chain(), &sim.base)?;
        Ok(Self::for_arm(sim, &model, &collision, config))
    }

    /// A planner for a robot described by `sim` whose arm is `model` with the collision model
    /// `collision` (a robot's own [`godhs_robot::Robot::panda`] and
    /// [`godhs_robot::Robot::arm_collision`]: nothing is read again).
    pub fn for_arm(
        sim: &RobotSpec,
        model: &PandaModel,
        collision: &ArmCollisionModel,
        config: PlanConfig,
    ) -> Self {
        let ik = PandaIk::new(model, config.ik);
        let mut config = config;
        config.view.camera = sim.camera;
        Self {
            config,
            ik,
            chain: model.chain().clone(),
            collision: collision.clone(),
            speeds: model.max_speeds(),
            sim: *sim,
            hand_from_camera: camera_from_hand(Isometry3::identity()).inverse(),
            cache: None,
        }
    }

    /// This planner answering its pure computations from `cache` where it can (the answers are
    /// the same, bit for bit; see [`PlanCache`]).
    pub fn with_cache(mut self, cache: Arc<PlanCache>) -> Self {
        self.cache = Some(cache);
        self
    }

    /// The memo this planner uses, if any.
    pub fn cache(&self) -> Option<&Arc<PlanCache>> {
        self.cache.as_ref()
    }

    /// The IK solver.
    pub fn ik(&self) -> &PandaIk {
        &self.ik
    }

    /// The camera pose at `base` with the arm at home.
    pub fn home_camera(&self, base: Pose2) -> [f64; 3] {
        let c = arm_base_in_world(base) * camera_from_hand(self.ik.forward(&HOME_JOINTS));
        let v = c.translation.vector;
        [v.x, v.y, v.z]
    }

    /// Plans `feature` of `carrier`: unordered stops and views (see the module docs).
    /// `own_shape` is the carrier's optical shape as it will be when looked at (open for the
    /// inside of an openable carrier).
    pub fn plan(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: Vec<Solid>,
        obs: &CarrierObservation,
        feature: Feature,
        start: Pose2,
    ) -> Result<PoseMap, PlanError> {
        let obstacles = if self.config.arm_collisions {
            self.arm_obstacles(world, carrier, &own_shape, feature)
        } else {
            Vec::new()
        };
        self.plan_among(world, carrier, own_shape, &obstacles, obs, feature, start)
    }

    /// [`Self::plan`] with the arm's obstacles already gathered ([`Self::arm_obstacles`]), for a
    /// caller that also checks the plan's motions against them.
    #[allow(clippy::too_many_arguments)]
    pub fn plan_among(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: Vec<Solid>,
        obstacles: &[Solid],
        obs: &CarrierObservation,
        feature: Feature,
        start: Pose2,
    ) -> Result<PoseMap, PlanError> {
        let mut times = PlanTimes::default();
        self.plan_among_timed(world, carrier, own_shape, obstacles, obs, feature, start, &mut times)
    }

    /// [`Self::plan_among`], adding the wall time of each phase to `times` (for benchmarks; the
    /// plan does not depend on it).
    #[allow(clippy::too_many_arguments)]
    pub fn plan_among_timed(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: Vec<Solid>,
        obstacles: &[Solid],
        obs: &CarrierObservation,
        feature: Feature,
        start: Pose2,
        times: &mut PlanTimes,
    ) -> Result<PoseMap, PlanError> {
        let Some(cache) = &self.cache else {
            return self.plan_fresh(
                world, carrier, own_shape, obstacles, None, obs, feature, start, times,
            );
        };
        let clock = std::time::Instant::now();
        let obstacles_id = cache.obstacles_id(obstacles);
        let settings = format!("{:?}", self.config);
        let problem = cache.plan_key(
            &settings,
            world,
            carrier,
            &own_shape,
            obstacles_id,
            obs,
            feature,
            start,
        );
        let hit = problem.as_ref().and_then(|p| cache.plan(p));
        times.memo += clock.elapsed();
        if let Some(plan) = hit {
            return plan;
        }
        let memo = Some((cache, obstacles_id));
        let plan =
            self.plan_fresh(world, carrier, own_shape, obstacles, memo, obs, feature, start, times);
        if let Some(problem) = problem {
            let clock = std::time::Instant::now();
            cache.store_plan(problem, &plan);
            times.memo += clock.elapsed();
        }
        plan
    }

    /// [`Self::plan_among_timed`] computed (the house's memo answers its IK solves).
    #[allow(clippy::too_many_arguments)]
    fn plan_fresh(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: Vec<Solid>,
        obstacles: &[Solid],
        memo: Option<(&Arc<PlanCache>, u32)>,
        obs: &CarrierObservation,
        feature: Feature,
        start: Pose2,
        times: &mut PlanTimes,
    ) -> Result<PoseMap, PlanError> {
        let cfg = &self.config;
        let clock = std::time::Instant::now();
        let region = extract(feature, carrier, obs, world.map, &cfg.features);
        times.features += clock.elapsed();
        let clock = std::time::Instant::now();
        let region = region?;
        let sp = start.position();
        let ring = (cfg.chassis_min_m, cfg.chassis_max_m);
        let (window, from_start, mut chassis, lattice) =
            self.ring_chassis(world, carrier, start, ring);
        let far_on = cfg.far_max_m > cfg.chassis_max_m;
        if chassis.is_empty() && !far_on {
            return Err(PlanError::NoChassisPose {
                carrier: carrier.id.clone(),
                max_m: cfg.chassis_max_m,
            });
        }
        // The arm is at home at every stop (the base drives with it there): a chassis pose
        // where home does not keep the margin is no stop.
        let home_clear = |c: &Chassis| self.home_clear(c.pose, obstacles);
        chassis.retain(home_clear);
        if chassis.is_empty() && !far_on {
            return Err(PlanError::NoChassisPose {
                carrier: carrier.id.clone(),
                max_m: cfg.chassis_max_m,
            });
        }
        let occluders = carrier_occluders(world, carrier, own_shape);
        let positions = camera_positions(carrier, region.feature, cfg.ring_step_m);
        let mut cands = self.ee_candidates(&positions, &region, &occluders, &chassis);
        times.candidates += clock.elapsed();
        let clock = std::time::Instant::now();
        let n_points = region.points.len();
        let mut st = Cover {
            stats: PlanStats {
                points: n_points,
                chassis_candidates: chassis.len(),
                ee_candidates: cands.len(),
                ..PlanStats::default()
            },
            covered: vec![0u64; n_points.div_ceil(64)],
            failed: vec![false; cands.len()],
            assigned: Vec::new(),
            stop_order: Vec::new(),
            ik_failed: 0,
        };
        let ring_cands = cands.len();
        self.cover_rounds(&cands, &chassis, obstacles, memo, usize::MAX, &mut st);
        let met = |st: &Cover| count(&st.covered) as f64 >= cfg.coverage_target * n_points as f64;
        if far_on && !met(&st) {
            // The fallback tier: farther chassis poses, farther and higher views, going on from
            // what the ring covered.
            times.ik += clock.elapsed();
            let clock = std::time::Instant::now();
            st.stats.fallback = Some(if chassis.is_empty() {
                Fallback::NoRingPose
            } else if st.assigned.is_empty() {
                Fallback::RingNothingReachable
            } else {
                Fallback::RingBelowTarget
            });
            let far = (cfg.chassis_max_m + 1e-9, cfg.far_max_m);
            let (mut far_chassis, _) =
                self.chassis_candidates(&window, &from_start, carrier, far, lattice);
            far_chassis.retain(home_clear);
            st.stats.far_chassis_candidates = far_chassis.len();
            st.stats.chassis_candidates += far_chassis.len();
            chassis.extend(far_chassis);
            let positions = far_camera_positions(carrier, region.feature, cfg.ring_step_m);
            let far_cands = self.ee_candidates(&positions, &region, &occluders, &chassis);
            st.stats.far_ee_candidates = far_cands.len();
            st.stats.ee_candidates += far_cands.len();
            cands.extend(far_cands);
            st.failed.resize(cands.len(), false);
            times.candidates += clock.elapsed();
            let clock2 = std::time::Instant::now();
            self.cover_rounds(&cands, &chassis, obstacles, memo, ring_cands, &mut st);
            times.ik += clock2.elapsed();
        } else {
            times.ik += clock.elapsed();
        }
        if chassis.is_empty() {
            return Err(PlanError::NoChassisPose {
                carrier: carrier.id.clone(),
                max_m: if far_on { cfg.far_max_m } else { cfg.chassis_max_m },
            });
        }
        let Cover { stats, covered, assigned, stop_order, ik_failed, .. } = st;
        if assigned.is_empty() {
            let z_min = region.points.iter().map(|p| p.p[2]).fold(f64::MAX, f64::min);
            let z_max = region.points.iter().map(|p| p.p[2]).fold(f64::MIN, f64::max);
            return Err(PlanError::NothingReachable {
                carrier: carrier.id.clone(),
                feature,
                z_min,
                z_max,
                candidates: cands.len(),
                ik_failed,
                collided: stats.ik_collisions,
            });
        }
        let mut stops: Vec<Stop> = stop_order
            .iter()
            .map(|&ci| Stop {
                base: chassis[ci].pose,
                views: assigned.iter().filter(|(c, _)| *c == ci).map(|(_, v)| *v).collect(),
            })
            .collect();
        if feature == Feature::Inside && carrier.openable {
            // The carrier is opened from a stop within reach of its front: when no view's stop
            // is, the nearest such chassis pose (by drive) joins the plan as a stop with no
            // views (the executor opens there first).
            let front = carrier.pose.transform(Point2::new(carrier.size_m[0] / 2.0, 0.0));
            let in_reach = |p: Pose2| p.position().distance(front) <= OPEN_REACH_M;
            if !stops.iter().any(|s| in_reach(s.base)) {
                let open_at = chassis
                    .iter()
                    .filter(|c| in_reach(c.pose))
                    .min_by(|a, b| a.drive_m.total_cmp(&b.drive_m));
                if let Some(c) = open_at {
                    stops.push(Stop { base: c.pose, views: Vec::new() });
                }
            }
        }
        let clock = std::time::Instant::now();
        let mut nodes = vec![sp];
        nodes.extend(stops.iter().map(|s| s.base.position()));
        let ch_distances = window.matrix(&nodes);
        times.ordering += clock.elapsed();
        let home_cameras = stops.iter().map(|s| self.home_camera(s.base)).collect();
        let n_cov = count(&covered);
        let coverage = n_cov as f64 / n_points.max(1) as f64;
        Ok(PoseMap {
            carrier: carrier.id.clone(),
            feature,
            start,
            centroid: region.centroid,
            stops,
            covered: n_cov,
            coverage,
            coverage_target: cfg.coverage_target,
            coverage_met: coverage + 1e-12 >= cfg.coverage_target,
            ch_distances,
            home_cameras,
            stats,
        })
    }

    /// IK for a camera pose from a base pose (no collision check).
    pub fn solve(&self, base: Pose2, ee: &EePose, seed: Joints) -> IkOutcome {
        let target = arm_base_in_world(base).inverse() * ee.camera() * self.hand_from_camera;
        self.ik.solve(&target, &seeds(&seed))
    }

    /// IK for a camera pose from a base pose whose solution keeps the arm clear of `obstacles`,
    /// the floor, the base and itself, there and all the way from home (when
    /// [`PlanConfig::arm_collisions`] holds): a colliding solution sends IK on to its other
    /// seeds and restarts. Also returns how many converged
    /// solutions collided.
    pub fn solve_clear(
        &self,
        base: Pose2,
        ee: &EePose,
        seed: Joints,
        obstacles: &[Solid],
        kinds: &mut CollisionCounts,
    ) -> (IkOutcome, usize) {
        if !self.config.arm_collisions {
            return (self.solve(base, ee, seed), 0);
        }
        let target = arm_base_in_world(base).inverse() * ee.camera() * self.hand_from_camera;
        // Clear there, and on the way from home: the arm can always reach the view from home
        // (the detour execution falls back on).
        let clear = |q: &Joints| {
            let hit = self.collision.collision(&self.chain, base, q, obstacles).or_else(|| {
                self.collision.motion_collision(&self.chain, base, &HOME_JOINTS, q, obstacles)
            });
            match hit {
                None => true,
                Some(c) => {
                    kinds.add(&c);
                    false
                }
            }
        };
        self.ik.solve_accepting(&target, &seeds(&seed), clear)
    }

    /// The arm's collision model.
    pub fn collision_model(&self) -> &ArmCollisionModel {
        &self.collision
    }

    /// The arm's kinematic chain.
    pub fn chain(&self) -> &PandaChain {
        &self.chain
    }

    /// What the arm must keep clear of when it looks at `feature` of `carrier`: every solid of
    /// `world` within its reach of a chassis pose (the carrier's own excluded), the carrier as
    /// it will be (`own_shape`: open for the inside), and its doors standing open when it opens.
    pub fn arm_obstacles(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: &[Solid],
        feature: Feature,
    ) -> Vec<Solid> {
        let (bmin, bmax) = box_bounds(carrier);
        let reach =
            WINDOW_REACH_M + self.config.chassis_max_m.max(self.config.far_max_m) + ARM_REACH_M;
        let mut solids = Occluders::near(
            world.solids,
            [bmin[0] - reach, bmin[1] - reach],
            [bmax[0] + reach, bmax[1] + reach],
            carrier.index,
            own_shape.to_vec(),
        )
        .into_solids();
        solids.extend(open_doors(carrier, feature));
        solids
    }

    /// Step 2's chassis candidates at `range` from `carrier`'s box, with the navigation window
    /// they were found in and its distance field from `start`: the window round the box and the
    /// start, or the whole map when free cells of the ring are out of the window's reach. Last,
    /// the corner the candidates' lattice is counted from (the window's, in both cases, so the
    /// whole map's candidates are the window's and more).
    pub(crate) fn ring_chassis(
        &self,
        world: World<'_>,
        carrier: &CarrierModel,
        start: Pose2,
        range: (f64, f64),
    ) -> (NavWindow, Arc<Vec<f64>>, Vec<Chassis>, Point2) {
        let (bmin, bmax) = box_bounds(carrier);
        let sp = start.position();
        let wmin = Point2::new(
            (bmin[0] - WINDOW_MARGIN_M).min(sp.x - 0.5),
            (bmin[1] - WINDOW_MARGIN_M).min(sp.y - 0.5),
        );
        let wmax = Point2::new(
            (bmax[0] + WINDOW_MARGIN_M).max(sp.x + 0.5),
            (bmax[1] + WINDOW_MARGIN_M).max(sp.y + 0.5),
        );
        let mut window = NavWindow::new(world.map, world.navigable, wmin, wmax);
        let mut from_start = Arc::new(window.field_from(sp));
        let lattice = Point2::new(window.geometry.x0, window.geometry.y0);
        let (mut chassis, cut_off) =
            self.chassis_candidates(&window, &from_start, carrier, range, lattice);
        if chassis.is_empty() || cut_off > 0 {
            // The way from the start may leave the window (round a wall, through a door beyond
            // it): when free cells of the ring are out of the window's reach, search the whole
            // map (val house 99: only the dresser's back was reachable in the window, and its
            // inside was skipped).
            let whole = NavWindow::whole(world.map, world.navigable);
            // The whole map's field from the start, shared by every feature planned from it.
            let field = match &self.cache {
                Some(c) => c.field_from(world.map, world.navigable, sp),
                None => Arc::new(whole.field_from(sp)),
            };
            let (more, _) = self.chassis_candidates(&whole, &field, carrier, range, lattice);
            if more.len() > chassis.len() {
                (window, from_start, chassis) = (whole, field, more);
            }
        }
        (window, from_start, chassis, lattice)
    }

    /// Free, reachable cells of the lattice whose distance to the carrier's box lies in
    /// `range` (metres, both ends included), each facing the box; and how many free cells in
    /// range the field does not reach. The lattice takes every [`PlanConfig::chassis_step_m`]
    /// of cells counted from the cell whose corner is `lattice` (a corner of the map's grid),
    /// so that windows of one map share their candidates where they overlap.
    pub(crate) fn chassis_candidates(
        &self,
        window: &NavWindow,
        from_start: &[f64],
        carrier: &CarrierModel,
        range: (f64, f64),
        lattice: Point2,
    ) -> (Vec<Chassis>, usize) {
        let g = &window.geometry;
        let stride = ((self.config.chassis_step_m / g.resolution_m).round() as usize).max(1);
        // The first column and row of the lattice in this window.
        let phase = |offset_m: f64| {
            let cells = (offset_m / g.resolution_m).round() as i64;
            cells.rem_euclid(stride as i64) as usize
        };
        let (pi, pj) = (phase(lattice.x - g.x0), phase(lattice.y - g.y0));
        let mut out = Vec::new();
        let mut cut_off = 0;
        let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
        for j in (pj..g.height).step_by(stride) {
            for i in (pi..g.width).step_by(stride) {
                let k = j * g.width + i;
                if !window.navigable[k] {
                    continue;
                }
                let c = g.center((i as i32, j as i32));
                let l = carrier.to_local([c.x, c.y, 0.0]);
                let nearest = [l[0].clamp(-hx, hx), l[1].clamp(-hy, hy)];
                let dist = (l[0] - nearest[0]).hypot(l[1] - nearest[1]);
                if dist < range.0 || dist > range.1 {
                    continue;
                }
                if !from_start[k].is_finite() {
                    cut_off += 1;
                    continue;
                }
                let w = carrier.to_world([nearest[0], nearest[1], 0.0]);
                let yaw = (w[1] - c.y).atan2(w[0] - c.x);
                out.push(Chassis { pose: Pose2::new(c.x, c.y, yaw), drive_m: from_start[k] });
            }
        }
        (out, cut_off)
    }

    /// Whether the arm at home on `base` keeps the margin from `obstacles` (always, without the
    /// arm collision check): a chassis pose where it does not is no stop.
    pub(crate) fn home_clear(&self, base: Pose2, obstacles: &[Solid]) -> bool {
        !self.config.arm_collisions
            || self.collision.collision(&self.chain, base, &HOME_JOINTS, obstacles).is_none()
    }

    /// Whether the camera at `ee`, and the wrist behind it, lie outside the body of the base at
    /// `base` (its footprint box up to its height). A view with either inside the base is
    /// no view from that pose: its IK would end, every time, in a collision with the base. An
    /// exact necessary condition, so it only spares IK calls (on the low views into a
    /// dresser's bottom from a base standing close, 60% of the refused solutions were the base).
    pub(crate) fn clear_of_base(&self, base: &BaseReach, ee: &EeReach) -> bool {
        if !self.config.arm_collisions {
            // Without the collision check nothing is refused, so nothing is spared.
            return true;
        }
        let b = &self.sim.base;
        let (hx, hy, h) = (b.length_m / 2.0, b.width_m / 2.0, b.body_height_m);
        let inside = |p: [f64; 3]| {
            let l = base.local(p);
            p[2] <= h && l.x.abs() <= hx && l.y.abs() <= hy
        };
        !inside(ee.position) && !inside(ee.wrist)
    }

    /// Camera candidates at `positions` (step 3).
    fn ee_candidates(
        &self,
        positions: &[[f64; 3]],
        region: &FeatureRegion,
        occ: &Occluders,
        chassis: &[Chassis],
    ) -> Vec<Candidate> {
        let aims = aim_points(region);
        let cam = &self.config.view.camera;
        let words = region.points.len().div_ceil(64);
        let bases: Vec<BaseReach> = chassis.iter().map(|c| BaseReach::new(c.pose)).collect();
        let mut out = Vec::new();
        for &pos in positions {
            if pos[2] < 0.1 || pos[2] > CAMERA_TOP_M || occ.contains(pos) {
                continue;
            }
            let mut near: Vec<([f64; 3], f64)> = aims
                .iter()
                .map(|a| (*a, dist3(*a, pos)))
                .filter(|(_, d)| *d >= cam.near_m + 0.1 && *d <= cam.far_m - 0.3)
                .collect();
            near.sort_by(|a, b| a.1.total_cmp(&b.1));
            near.truncate(4);
            for (aim, _) in near {
                let ee = EePose::looking_at(pos, aim);
                let at = EeReach::new(&ee);
                let reached_by: Vec<usize> = bases
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| b.reaches(&at) && self.clear_of_base(b, &at))
                    .map(|(k, _)| k)
                    .collect();
                if reached_by.is_empty() {
                    continue;
                }
                let camera = ee.camera();
                let mut bits = vec![0u64; words];
                let mut any = false;
                for (k, sp) in region.points.iter().enumerate() {
                    if covers(&self.config.view, &camera, pos, sp, occ) {
                        bits[k / 64] |= 1 << (k % 64);
                        any = true;
                    }
                }
                if any {
                    out.push(Candidate { ee, bits, reached_by });
                }
            }
        }
        out
    }
}

/// The state of the set cover over both tiers.
struct Cover {
    stats: PlanStats,
    covered: Vec<u64>,
    failed: Vec<bool>,
    /// (chassis index, view).
    assigned: Vec<(usize, View)>,
    stop_order: Vec<usize>,
    ik_failed: usize,
}

impl Planner {
    /// Steps 4 to 6, at most [`PlanConfig::rounds`] rounds, going on from `st`. Views from
    /// candidates at `far_from` or beyond count as the fallback tier's (`usize::MAX`: none).
    #[allow(clippy::too_many_arguments)]
    fn cover_rounds(
        &self,
        cands: &[Candidate],
        chassis: &[Chassis],
        obstacles: &[Solid],
        memo: Option<(&Arc<PlanCache>, u32)>,
        far_from: usize,
        st: &mut Cover,
    ) {
        let cfg = &self.config;
        let n_points = st.stats.points;
        let target_met = |cov: &[u64]| count(cov) as f64 >= cfg.coverage_target * n_points as f64;
        for _round in 0..cfg.rounds.max(1) {
            st.stats.rounds += 1;
            // 4. Greedy set cover.
            let mut chosen: Vec<usize> = Vec::new();
            let mut cov = st.covered.clone();
            loop {
                if target_met(&cov) {
                    break;
                }
                let mut best: Option<(usize, usize)> = None;
                for (k, c) in cands.iter().enumerate() {
                    if st.failed[k] || chosen.contains(&k) {
                        continue;
                    }
                    let gain = gain(&c.bits, &cov);
                    if gain > 0 && best.is_none_or(|(_, g)| gain > g) {
                        best = Some((k, gain));
                    }
                }
                let Some((k, _)) = best else { break };
                chosen.push(k);
                or_into(&mut cov, &cands[k].bits);
            }
            if chosen.is_empty() {
                break;
            }
            st.stats.ee_selected += chosen.len();
            // 5. Greedy chassis cover of the chosen views.
            let mut unreached: Vec<usize> = chosen.clone();
            let mut picked: Vec<usize> = Vec::new();
            while !unreached.is_empty() {
                let mut best: Option<(usize, usize, f64)> = None;
                for (ci, ch) in chassis.iter().enumerate() {
                    if picked.contains(&ci) {
                        continue;
                    }
                    let n =
                        unreached.iter().filter(|&&e| cands[e].reached_by.contains(&ci)).count();
                    if n == 0 {
                        continue;
                    }
                    let better = match best {
                        None => true,
                        Some((_, bn, bd)) => n > bn || (n == bn && ch.drive_m < bd),
                    };
                    if better {
                        best = Some((ci, n, ch.drive_m));
                    }
                }
                let Some((ci, _, _)) = best else { break };
                picked.push(ci);
                unreached.retain(|&e| !cands[e].reached_by.contains(&ci));
            }
            st.stats.chassis_selected += picked.len();
            // 6. IK for every pair; assign each view to the first chassis that solves it.
            let mut any_failed = false;
            for &e in &chosen {
                let mut done = false;
                // The picked chassis poses that reach the view, then the nearest others that do.
                let mut tries: Vec<usize> =
                    picked.iter().copied().filter(|ci| cands[e].reached_by.contains(ci)).collect();
                let mut others: Vec<usize> =
                    cands[e].reached_by.iter().copied().filter(|ci| !picked.contains(ci)).collect();
                others.sort_by(|a, b| {
                    chassis[*a].drive_m.total_cmp(&chassis[*b].drive_m).then(a.cmp(b))
                });
                tries.extend(others.into_iter().take(cfg.extra_chassis_tries));
                for ci in tries {
                    let base = chassis[ci].pose;
                    let seed = st
                        .assigned
                        .iter()
                        .rev()
                        .find(|(c, _)| *c == ci)
                        .map_or(HOME_JOINTS, |(_, v)| v.joints);
                    for roll in [0.0, std::f64::consts::PI] {
                        let ee = cands[e].ee.rolled(roll);
                        st.stats.ik_calls += 1;
                        let (out, collided) = match memo {
                            Some((cache, id)) => {
                                let (out, collided, kinds) = cache.ik(id, base, &ee, &seed, || {
                                    let mut kinds = CollisionCounts::default();
                                    let (o, c) =
                                        self.solve_clear(base, &ee, seed, obstacles, &mut kinds);
                                    (o, c, kinds)
                                });
                                st.stats.collisions.merge(&kinds);
                                (out, collided)
                            }
                            None => self.solve_clear(
                                base,
                                &ee,
                                seed,
                                obstacles,
                                &mut st.stats.collisions,
                            ),
                        };
                        st.stats.ik_collisions += collided;
                        if let IkOutcome::Converged { joints, .. } = out {
                            st.stats.ik_converged += 1;
                            let gained = gain(&cands[e].bits, &st.covered);
                            if gained > 0 {
                                or_into(&mut st.covered, &cands[e].bits);
                                if !st.stop_order.contains(&ci) {
                                    st.stop_order.push(ci);
                                }
                                if !picked.contains(&ci) {
                                    picked.push(ci);
                                    st.stats.chassis_selected += 1;
                                }
                                if e >= far_from {
                                    st.stats.far_views += 1;
                                }
                                st.assigned.push((ci, View { ee, joints, covers: gained }));
                            }
                            done = true;
                            break;
                        }
                    }
                    if done {
                        break;
                    }
                }
                if !done {
                    st.failed[e] = true;
                    any_failed = true;
                    st.ik_failed += 1;
                    st.stats.ee_dropped += 1;
                }
            }
            if !any_failed || target_met(&st.covered) {
                break;
            }
        }
    }
}

/// What can hide `carrier`'s points from a camera: the world's solids within
/// [`WINDOW_REACH_M`] of its box (but its own), and its own shape `own_shape`.
pub(crate) fn carrier_occluders(
    world: World<'_>,
    carrier: &CarrierModel,
    own_shape: Vec<Solid>,
) -> Occluders {
    let (bmin, bmax) = box_bounds(carrier);
    Occluders::near(
        world.solids,
        [bmin[0] - WINDOW_REACH_M, bmin[1] - WINDOW_REACH_M],
        [bmax[0] + WINDOW_REACH_M, bmax[1] + WINDOW_REACH_M],
        carrier.index,
        own_shape,
    )
}

/// Bounds of a carrier's box in the plane.
pub(crate) fn box_bounds(c: &CarrierModel) -> ([f64; 2], [f64; 2]) {
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let mut lo = [f64::MAX; 2];
    let mut hi = [f64::MIN; 2];
    for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let w = c.to_world([sx * hx, sy * hy, 0.0]);
        lo = [lo[0].min(w[0]), lo[1].min(w[1])];
        hi = [hi[0].max(w[0]), hi[1].max(w[1])];
    }
    (lo, hi)
}

#[derive(Debug, Clone)]
pub(crate) struct Chassis {
    pub(crate) pose: Pose2,
    pub(crate) drive_m: f64,
}

#[derive(Debug, Clone)]
struct Candidate {
    ee: EePose,
    bits: Vec<u64>,
    reached_by: Vec<usize>,
}

fn count(bits: &[u64]) -> usize {
    bits.iter().map(|w| w.count_ones() as usize).sum()
}

fn gain(bits: &[u64], covered: &[u64]) -> usize {
    bits.iter().zip(covered).map(|(b, c)| (b & !c).count_ones() as usize).sum()
}

fn or_into(acc: &mut [u64], bits: &[u64]) {
    for (a, b) in acc.iter_mut().zip(bits) {
        *a |= b;
    }
}

pub(crate) fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Height of the Panda's shoulder (joint 2) above `panda_link0`, metres (URDF joint 1 origin).
const SHOULDER_M: f64 = 0.333;
/// Camera to wrist along the view direction: flange (0.107) plus the camera offset, metres.
const WRIST_BACK_M: f64 = 0.107 + godhs_robot::CAMERA_OFFSET_M;

/// The fast geometric reachability test (paper stage 3): whether the arm on `base` could hold the
/// camera at `ee`. The wrist (the camera moved back along its view) must lie 0.12 to 0.80 m from
/// the shoulder (the upper arm and forearm are 0.33 and 0.39 m), the camera must not look back
/// at the shoulder, and it must lie within joint 1's swing (+-166 degrees) of the base's heading.
pub fn reaches(base: Pose2, ee: &EePose) -> bool {
    BaseReach::new(base).reaches(&EeReach::new(ee))
}

/// What [`reaches`] and the base-clearance test need of a chassis pose, computed once for all
/// the camera candidates tested against it (the sine and cosine of its heading, the shoulder).
/// The tests give the same answers, to the bit, as computing these afresh for every pair.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BaseReach {
    pose: Pose2,
    sin: f64,
    cos: f64,
    /// The arm's mount on the floor plan.
    mount: Point2,
    shoulder: [f64; 3],
}

impl BaseReach {
    pub(crate) fn new(pose: Pose2) -> Self {
        let (sin, cos) = pose.yaw_rad.sin_cos();
        let mount = pose.transform(Point2::new(ARM_MOUNT[0], ARM_MOUNT[1]));
        let shoulder = [mount.x, mount.y, ARM_MOUNT[2] + SHOULDER_M];
        Self { pose, sin, cos, mount, shoulder }
    }

    /// [`reaches`] for this base.
    pub(crate) fn reaches(&self, ee: &EeReach) -> bool {
        let r = dist3(ee.wrist, self.shoulder);
        if !(0.12..=0.80).contains(&r) {
            return false;
        }
        let (p, d, shoulder) = (ee.position, ee.direction, self.shoulder);
        let out = [p[0] - shoulder[0], p[1] - shoulder[1], p[2] - shoulder[2]];
        let on = (out[0] * out[0] + out[1] * out[1] + out[2] * out[2]).sqrt().max(1e-9);
        if (d[0] * out[0] + d[1] * out[1] + d[2] * out[2]) / on < -0.3 {
            return false;
        }
        let heading = (p[1] - self.mount.y).atan2(p[0] - self.mount.x);
        godhs_scene::normalize_angle(heading - self.pose.yaw_rad).abs() <= 166f64.to_radians()
    }

    /// A world point in the base's frame ([`Pose2::inverse_transform`] with the stored sine
    /// and cosine).
    fn local(&self, world: [f64; 3]) -> Point2 {
        let (s, c) = (self.sin, self.cos);
        let (dx, dy) = (world[0] - self.pose.x, world[1] - self.pose.y);
        Point2::new(c * dx + s * dy, -s * dx + c * dy)
    }
}

/// What [`reaches`] needs of a camera pose: its position, view direction and wrist.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EeReach {
    position: [f64; 3],
    direction: [f64; 3],
    wrist: [f64; 3],
}

impl EeReach {
    pub(crate) fn new(ee: &EePose) -> Self {
        let d = ee.direction();
        let wrist =
            [ee.x - d[0] * WRIST_BACK_M, ee.y - d[1] * WRIST_BACK_M, ee.z - d[2] * WRIST_BACK_M];
        Self { position: [ee.x, ee.y, ee.z], direction: d, wrist }
    }
}

/// Positions along the ring at offset `d` around the box (carrier frame), every `step`.
fn ring(c: &CarrierModel, d: f64, z: f64, step: f64) -> Vec<[f64; 3]> {
    let (hx, hy) = (c.size_m[0] / 2.0 + d, c.size_m[1] / 2.0 + d);
    let corners = [[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]];
    let mut out = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = ((len / step).ceil() as usize).max(1);
        for s in 0..n {
            let t = (s as f64 + 0.5) / n as f64;
            out.push(c.to_world([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, z]));
        }
    }
    out
}

/// How far from the box a tier's camera positions stand beside it, metres.
struct Distances {
    sides: &'static [f64],
    bottom: &'static [f64],
    inside: &'static [f64],
}

/// The ring's camera distances.
const RING_DISTANCES: Distances =
    Distances { sides: &[0.45, 0.8], bottom: &[0.35, 0.6], inside: &[0.3, 0.55, 0.8] };

/// The fallback tier's camera distances (farther from the box than the ring's).
const FAR_DISTANCES: Distances =
    Distances { sides: &[1.1, 1.4], bottom: &[0.85, 1.1], inside: &[1.05, 1.3] };

/// The highest camera position a candidate may have, metres (the arm's highest poses over the
/// base: the Panda's shoulder at about 0.93 m plus its reach, less a margin for pitch).
pub(crate) const CAMERA_TOP_M: f64 = 1.9;

/// Candidate camera positions for a feature.
fn camera_positions(c: &CarrierModel, feature: Feature, step: f64) -> Vec<[f64; 3]> {
    positions(c, feature, step, &RING_DISTANCES, ring_top_views)
}

/// Camera positions of the fallback tier (farther from the box than the ring's, and for tops
/// also from the arm's highest poses looking down).
fn far_camera_positions(c: &CarrierModel, feature: Feature, step: f64) -> Vec<[f64; 3]> {
    positions(c, feature, step, &FAR_DISTANCES, far_top_views)
}

/// The ring's views of a top: close above its edges, and over a grid on a large top.
fn ring_top_views(c: &CarrierModel, step: f64, out: &mut Vec<[f64; 3]>) {
    let z1 = c.top_z_m();
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    for d in [0.05, 0.35] {
        for h in [0.35, 0.6] {
            out.extend(ring(c, d, z1 + h, step));
        }
    }
    if c.size_m[0] > 0.7 || c.size_m[1] > 0.7 {
        let nx = ((2.0 * hx / 0.5).floor() as usize).max(1);
        let ny = ((2.0 * hy / 0.5).floor() as usize).max(1);
        for a in 0..nx {
            for b in 0..ny {
                let x = -hx + 2.0 * hx * (a as f64 + 0.5) / nx as f64;
                let y = -hy + 2.0 * hy * (b as f64 + 0.5) / ny as f64;
                out.push(c.to_world([x, y, z1 + 0.5]));
            }
        }
    }
}

/// The fallback tier's views of a top: farther out, higher, up to the arm's highest poses.
fn far_top_views(c: &CarrierModel, step: f64, out: &mut Vec<[f64; 3]>) {
    let z1 = c.top_z_m();
    for d in [0.3, 0.6, 0.9] {
        for z in [z1 + 0.5, z1 + 0.9, CAMERA_TOP_M - 0.1] {
            if z <= CAMERA_TOP_M && z > z1 + 0.2 {
                out.extend(ring(c, d, z, step));
            }
        }
    }
}

/// Camera positions for a feature at a tier's distances, with its views of a top.
fn positions(
    c: &CarrierModel,
    feature: Feature,
    step: f64,
    dist: &Distances,
    top_views: fn(&CarrierModel, f64, &mut Vec<[f64; 3]>),
) -> Vec<[f64; 3]> {
    let (z0, z1) = (c.elevation_m, c.top_z_m());
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let mut out = Vec::new();
    match feature {
        Feature::Top => top_views(c, step, &mut out),
        Feature::Sides => {
            let mut heights: Vec<f64> = [0.3, 0.7, 1.1, 1.5]
                .into_iter()
                .filter(|h| *h <= z1 + 0.35 && *h >= z0 - 0.2)
                .collect();
            if heights.is_empty() {
                heights.push(((z0 + z1) / 2.0).clamp(0.3, 1.6));
            }
            for &d in dist.sides {
                for h in &heights {
                    out.extend(ring(c, d, *h, step));
                }
            }
        }
        Feature::Bottom => {
            for &d in dist.bottom {
                for h in [0.15, 0.3] {
                    if h < z1 - 0.06 {
                        out.extend(ring(c, d, h, step));
                    }
                }
            }
        }
        Feature::Inside => {
            let ny = (((2.0 * hy - 0.2) / step).ceil() as usize).max(1);
            for &d in dist.inside {
                for b in 0..=ny {
                    let y = -hy + 0.1 + (2.0 * hy - 0.2) * b as f64 / ny as f64;
                    // Five heights, so that the shelves of a tall fridge or cupboard are
                    // seen level from heights the arm reaches, not only from its middle.
                    let q = |f: f64| z0 + (z1 - z0) * f;
                    for z in [z0 + 0.15, q(0.25), q(0.5), q(0.75), z1 + 0.15] {
                        out.push(c.to_world([hx + d, y, z.clamp(0.15, 1.8)]));
                    }
                }
            }
            if c.open_interior {
                top_views(c, step, &mut out);
            }
        }
    }
    out
}

/// Where candidate views look: the centroids of 0.5 m tiles of the feature, and its centroid.
fn aim_points(region: &FeatureRegion) -> Vec<[f64; 3]> {
    let mut tiles: std::collections::BTreeMap<(i64, i64, i64), ([f64; 3], usize)> =
        std::collections::BTreeMap::new();
    let mut all = [0.0; 3];
    for sp in &region.points {
        let key = (
            (sp.p[0] / 0.5).floor() as i64,
            (sp.p[1] / 0.5).floor() as i64,
            (sp.p[2] / 0.5).floor() as i64,
        );
        let e = tiles.entry(key).or_insert(([0.0; 3], 0));
        for ((acc, sum), v) in e.0.iter_mut().zip(all.iter_mut()).zip(sp.p) {
            *acc += v;
            *sum += v;
        }
        e.1 += 1;
    }
    let n = region.points.len().max(1) as f64;
    let mut out = vec![[all[0] / n, all[1] / n, all[2] / n]];
    for (s, m) in tiles.values() {
        let m = *m as f64;
        out.push([s[0] / m, s[1] / m, s[2] / m]);
    }
    out
}

impl PoseMap {
    /// Number of views over all stops.
    pub fn view_count(&self) -> usize {
        self.stops.iter().map(|s| s.views.len()).sum()
    }

    /// The stops and views in the given orders.
    pub fn ordered(&self, ee: EeOrder, ch: ChOrder) -> Vec<Stop> {
        let positions: Vec<[f64; 2]> = self.stops.iter().map(|s| [s.base.x, s.base.y]).collect();
        let stop_order: Vec<usize> = match ch {
            ChOrder::Generation => (0..self.stops.len()).collect(),
            ChOrder::Polar => order::polar(&positions, self.centroid),
            ChOrder::StartAwarePolar => {
                order::start_aware_polar(&positions, self.centroid, &self.ch_distances)
            }
            ChOrder::Shortest => {
                order::best(&self.ch_distances).into_iter().map(|k| k - 1).collect()
            }
        };
        stop_order
            .into_iter()
            .map(|si| {
                let s = &self.stops[si];
                let views = match ee {
                    EeOrder::Generation => s.views.clone(),
                    EeOrder::Lexicographic | EeOrder::LexicographicDown => {
                        let keys: Vec<[f64; 6]> = s
                            .views
                            .iter()
                            .map(|v| [v.ee.z, v.ee.y, v.ee.x, v.ee.yaw, v.ee.pitch, v.ee.roll])
                            .collect();
                        let mut up: Vec<View> =
                            order::lexicographic(&keys).into_iter().map(|k| s.views[k]).collect();
                        if ee == EeOrder::LexicographicDown {
                            up.reverse();
                        }
                        up
                    }
                    EeOrder::Shortest => {
                        let d = ee_matrix(self.home_cameras[si], &s.views);
                        order::best(&d).into_iter().map(|k| s.views[k - 1]).collect()
                    }
                };
                Stop { base: s.base, views }
            })
            .collect()
    }

    /// The shortest camera travel through each stop's views (exact up to 12 views a stop, as
    /// [`order::best`]), metres: the denominator of the normalized EE path length.
    pub fn shortest_ee_path_m(&self) -> f64 {
        self.stops
            .iter()
            .zip(&self.home_cameras)
            .map(|(s, h)| {
                let d = ee_matrix(*h, &s.views);
                order::path_length(&d, &order::best(&d))
            })
            .sum()
    }

    /// The shortest base travel through the stops, metres: the denominator of the normalized CH
    /// path length.
    pub fn shortest_ch_path_m(&self) -> f64 {
        order::path_length(&self.ch_distances, &order::best(&self.ch_distances))
    }
}

fn ee_matrix(home: [f64; 3], views: &[View]) -> Vec<Vec<f64>> {
    let mut pts = vec![home];
    pts.extend(views.iter().map(|v| v.ee.position()));
    pts.iter().map(|a| pts.iter().map(|b| dist3(*a, *b)).collect()).collect()
}

impl Planner {
    /// Path lengths and execution time of `stops` (an ordering of `map`'s stops) from the map's
    /// start: drive to each stop (path length over the cruise speed plus the turn), arm from
    /// home through the views and back home, one look per view; the same formulas the simulator
    /// charges ([`godhs_robot::RobotSpec::drive_time_s`], [`godhs_robot::RobotSpec::arm_time_s`]).
    pub fn metrics(&self, map: &PoseMap, stops: &[Stop]) -> PathMetrics {
        let index_of = |s: &Stop| map.stops.iter().position(|m| m.base == s.base).unwrap_or(0);
        let mut ee = 0.0;
        let mut ch = 0.0;
        let mut time = 0.0;
        let mut prev_node = 0;
        let mut yaw = map.start.yaw_rad;
        for s in stops {
            let si = index_of(s);
            let len = map.ch_distances[prev_node][si + 1];
            ch += len;
            let turn = godhs_scene::normalize_angle(s.base.yaw_rad - yaw);
            time += self.sim.drive_time_s(len, turn);
            yaw = s.base.yaw_rad;
            prev_node = si + 1;
            let mut cam = map.home_cameras[si];
            let mut q = HOME_JOINTS;
            for v in &s.views {
                ee += dist3(cam, v.ee.position());
                cam = v.ee.position();
                time += self.sim.arm_time_s(&self.speeds, &q, &v.joints) + self.sim.time.look_s;
                q = v.joints;
            }
            time += self.sim.arm_time_s(&self.speeds, &q, &HOME_JOINTS);
        }
        PathMetrics { ee_path_m: ee, ch_path_m: ch, time_s: time }
    }
}
