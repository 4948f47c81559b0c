//! The [`Robot`] trait: everything a searcher may sense and do. The simulator implements it
//! (`godhs-sim`); a ROS 2 bridge is one more implementation. Nothing here gives away where items
//! lie: items appear only as detections (label, position), carriers only under the track ids
//! perception assigns.

use godhs_scene::{Point2, Point3, Pose2};
use serde::Serialize;

use crate::camera::{CameraPose, Detection};
use crate::collision::ArmCollisionModel;
use crate::map::OccupancyMap;
use crate::panda::PandaModel;
use crate::perception::{CarrierObservation, CarrierSighting, DoorSighting, LogEntry};
use crate::spec::RobotSpec;

/// How close the base must be to a carrier's front to open it, metres.
pub const OPEN_REACH_M: f64 = 1.5;

/// Why a navigation goal was not reached.
#[derive(Debug, Clone, thiserror::Error, PartialEq, Serialize)]
pub enum NavError {
    /// The goal is inside an obstacle or too close to one for the base.
    #[error("goal ({x:.2}, {y:.2}) is blocked for the base (inside or within the inflation radius of an obstacle)")]
    GoalBlocked {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
    },
    /// No collision-free path leads there.
    #[error("goal ({x:.2}, {y:.2}) cannot be reached from ({from_x:.2}, {from_y:.2})")]
    Unreachable {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
        /// Start x.
        from_x: f64,
        /// Start y.
        from_y: f64,
    },
    /// A coordinate is not finite.
    #[error("the goal is not a finite pose")]
    NotFinite,
    /// The robot gave up on the way (a real base's controller aborted, a wait timed out); the
    /// base stands where it stopped.
    #[error("navigation aborted: {0}")]
    Aborted(String),
}

/// Why an arm or carrier action failed.
#[derive(Debug, Clone, thiserror::Error, PartialEq, Serialize)]
pub enum ActionError {
    /// Joint `joint` (0-based) at `value` rad lies outside its limits.
    #[error("joint {joint} at {value:.4} rad is outside its limits [{lower:.4}, {upper:.4}]")]
    JointLimit {
        /// Joint index.
        joint: usize,
        /// Requested value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// No carrier has this id.
    #[error("no carrier {0}")]
    UnknownCarrier(String),
    /// The carrier has no doors or drawers.
    #[error("carrier {0} cannot be opened")]
    NotOpenable(String),
    /// The base stands too far from the carrier's front.
    #[error("carrier {id} is {distance_m:.2} m from the base; opening needs at most {reach_m} m")]
    OutOfReach {
        /// The carrier.
        id: String,
        /// Distance from the base to the carrier's front.
        distance_m: f64,
        /// The reach.
        reach_m: f64,
    },
    /// The arm would collide on the way to the configuration or there, so it did not move.
    #[error("the arm did not move: {0}")]
    Collision(String),
    /// The robot tried and reported a failure, or did not answer in time (a real controller's
    /// error, a service that timed out); the arm stands where the robot left it.
    #[error("the robot failed: {0}")]
    Failed(String),
    /// This robot cannot do that at all (a real robot cannot render a view from a pose its
    /// camera is not at).
    #[error("{0} is not supported by this robot")]
    Unsupported(String),
}

/// What a navigation that arrived cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Travel {
    /// Path length driven, metres.
    pub length_m: f64,
    /// Time it took, seconds.
    pub time_s: f64,
}

/// How exploration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExploreOutcome {
    /// No reachable frontier is left: the scene map is complete.
    Complete,
    /// The goal guard was hit.
    GoalLimit,
}

/// What one step of exploration did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExploreStep {
    /// The robot drove towards a frontier goal (and scanned on the way).
    Drove {
        /// The goal.
        goal: Point2,
        /// Whether it got there (else something it sensed on the way stopped it).
        arrived: bool,
        /// What the drive cost.
        travel: Travel,
    },
    /// Exploration is over; the next step starts a new one.
    Finished(ExploreOutcome),
}

/// What exploration achieved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExplorationReport {
    /// How it ended.
    pub outcome: ExploreOutcome,
    /// Frontier goals driven to.
    pub goals: usize,
    /// Distance driven, metres.
    pub path_m: f64,
    /// Simulated time spent, seconds.
    pub time_s: f64,
    /// Free floor the map knows, square metres.
    pub explored_free_m2: f64,
    /// Free floor the robot's footprint can reach from the start, square metres: ground truth
    /// that only a simulator knows (a real robot reports zero), for scoring exploration.
    pub reachable_free_m2: f64,
    /// Share of the reachable free floor that the map knows as free (a simulator's score; a
    /// real robot reports zero). The search records it and never decides by it.
    pub coverage: f64,
}

/// A mobile manipulator as the search sees it.
///
/// Every action advances the robot's clock ([`Robot::time_s`]) and is written to its log
/// ([`Robot::log`]); failures are typed and leave the robot in a safe state (base stopped, arm
/// where it was), so that a search can go on with its next unit.
pub trait Robot {
    /// The robot's description: base footprint and speeds, camera, action durations.
    fn spec(&self) -> RobotSpec;
    /// The arm's kinematic model.
    fn panda(&self) -> &PandaModel;
    /// The arm's collision model: its links' volumes, the base's box and the clearance the
    /// robot keeps.
    fn arm_collision(&self) -> &ArmCollisionModel;
    /// The base's pose on its map.
    fn pose(&self) -> Pose2;
    /// The arm's joint angles, radians.
    fn joints(&self) -> [f64; 7];
    /// The occupancy map built so far (M_S).
    fn map(&self) -> &OccupancyMap;
    /// One step of exploration (Algorithm 1, lines 2-8): choose the next frontier goal on the
    /// robot's own map ([`crate::frontier::Frontier`]) and drive towards it, sensing on the way.
    fn explore_step(&mut self) -> ExploreStep;
    /// Explores until no reachable frontier is left: [`explore_to_completion`], scored with
    /// [`Robot::exploration_areas`] where the robot knows them.
    fn explore(&mut self) -> ExplorationReport {
        let mut report = explore_to_completion(self);
        if let Some((explored, reachable)) = self.exploration_areas() {
            report.explored_free_m2 = explored;
            report.reachable_free_m2 = reachable;
            report.coverage = if reachable > 0.0 { explored / reachable } else { 1.0 };
        }
        report
    }
    /// What only a simulator knows about its map: the free floor the map knows, square metres,
    /// within the floor the robot's footprint can reach from its start, and that reachable floor
    /// (ground truth, for scoring exploration). A real robot answers `None`, the default.
    fn exploration_areas(&self) -> Option<(f64, f64)> {
        None
    }
    /// Carriers recognised so far, by track id.
    fn carriers(&self) -> Vec<CarrierSighting>;
    /// Doorways and open passages recognised so far.
    fn doors(&self) -> Vec<DoorSighting>;
    /// Drives the base to `goal`.
    fn navigate_to(&mut self, goal: Pose2) -> Result<Travel, NavError>;
    /// Moves the arm to joint configuration `q` along the straight joint-space path; the time
    /// it took, seconds. A robot refuses (typed, nothing moved) a motion it cannot make safely,
    /// [`ActionError::Collision`] for one that breaks its collision margin; callers check
    /// motions first ([`crate::ArmCollisionModel::motion_collision`]).
    fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError>;
    /// Opens (or closes) the doors or drawers of tracked carrier `track`.
    fn set_open(&mut self, track: &str, open: bool) -> Result<(), ActionError>;
    /// One inspection view from the hand camera's current pose.
    fn look(&mut self) -> Vec<Detection>;
    /// The detections of a view from camera pose `camera`, where the robot can take one without
    /// moving its camera there (a simulator renders it; no time passes). A real robot cannot:
    /// the default answers [`ActionError::Unsupported`].
    fn look_from(&mut self, camera: &CameraPose) -> Result<Vec<Detection>, ActionError> {
        let _ = camera;
        Err(ActionError::Unsupported("a view from a pose the camera is not at".into()))
    }
    /// The hand camera's pose in the world.
    fn camera_pose(&self) -> CameraPose;
    /// A focused scan of tracked carrier `track` from the given camera positions.
    fn focused_scan(
        &mut self,
        track: &str,
        viewpoints: &[Point3],
    ) -> Result<CarrierObservation, ActionError>;
    /// The robot's clock, seconds.
    fn time_s(&self) -> f64;
    /// Distance the base has driven, metres.
    fn base_path_m(&self) -> f64;
    /// Where the base has been, in order (odometry).
    fn trail(&self) -> &[Point2];
    /// The robot's log of its actions.
    fn log(&self) -> &[LogEntry];
    /// A fault that ends the search: the robot is gone or has stopped itself (a real robot's
    /// link lost). The search checks it before every step and ends with the fault as its
    /// outcome, its trace kept. A simulator never faults; the default is `None`.
    fn fault(&self) -> Option<String> {
        None
    }
}

/// Runs [`Robot::explore_step`] until exploration is finished, and reports what it took. The
/// floor explored is what the map knows as free; the reachable floor and coverage, which only a
/// simulator knows, are reported as zero.
pub fn explore_to_completion<R: Robot + ?Sized>(robot: &mut R) -> ExplorationReport {
    let (t0, d0) = (robot.time_s(), robot.base_path_m());
    let mut goals = 0;
    let outcome = loop {
        match robot.explore_step() {
            ExploreStep::Drove { .. } => goals += 1,
            ExploreStep::Finished(outcome) => break outcome,
        }
    };
    let map = robot.map();
    let free = crate::map::count(&map.free_mask()) as f64 * map.geometry.cell_area_m2();
    ExplorationReport {
        outcome,
        goals,
        path_m: robot.base_path_m() - d0,
        time_s: robot.time_s() - t0,
        explored_free_m2: free,
        reachable_free_m2: 0.0,
        coverage: 0.0,
    }
}
