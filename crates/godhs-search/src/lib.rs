//! # godhs-search: GODHS (Algorithm 1) end to end, its baselines, metrics and traces
//!
//! A search drives a [`godhs_robot::Robot`] and learns the house only through it: exploration
//! (the map it builds, the carriers recognised on the way), room segmentation, focused scans, and
//! the detections of each camera view. The ground truth stays with the episode's
//! [`godhs_robot::Referee`], which only the metrics and the Oracle read. The strategies and the
//! dynamic updates are described in `engine`; the metrics in `metrics`; the trace in
//! `trace`; the readable account in `account`.
//!
//! ```
//! use godhs_search::{explore_robot, search_explored, SearchConfig};
//! use godhs_sim::{SimConfig, Simulator};
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json")).unwrap();
//! let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
//! let sim = Simulator::new(scene, SimConfig::default(), 0).unwrap();
//! let referee = sim.referee();
//! let explored = explore_robot(sim, referee, 0);
//! let report = search_explored(&explored, &godhs_reason::EmbeddedReasoner, "orange", &SearchConfig::default()).unwrap();
//! assert!(report.metrics.success);
//! ```

mod account;
mod config;
mod engine;
mod labels;
mod metrics;
mod plus;
mod trace;

pub use config::{Confirm, ConfirmView, Objective, SearchConfig, Strategy};
pub use engine::{
    confirm_radius_m, SearchReport, APPROACH_APART_M, APPROACH_TRIES, CONFIRM_FLOOR_M,
    CONFIRM_RADIUS_M, LOOK_AGAIN_MISS, MAX_LOOKS,
};
pub use metrics::{Metrics, Outcome};

use std::sync::Arc;

use godhs_plan::PlanCache;
use godhs_reason::Reasoner;
use godhs_robot::Referee;
use godhs_robot::Robot;

/// Why a search could not start.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The target is empty.
    #[error("the target is empty; name the object to find (for example --target orange)")]
    EmptyTarget,
}

/// A robot after exploration (Algorithm 1, lines 2-8), to run several searches from the same
/// map, with the referee of its episode.
#[derive(Debug, Clone)]
pub struct Explored<R> {
    /// The robot, explored.
    pub robot: R,
    /// The evaluator's handle on the episode (metrics and the Oracle only).
    pub referee: Referee,
    /// Exploration time, seconds.
    pub time_s: f64,
    /// Exploration path, metres.
    pub path_m: f64,
    /// Share of the reachable free floor mapped (the referee's score of the exploration).
    pub coverage: f64,
    /// The seed the robot was made with (for the trace).
    pub seed: u64,
    /// The planner's memo, shared by every search from this map (clones share it): the same
    /// results, the planning of a carrier feature paid once ([`godhs_plan::PlanCache`]).
    pub plan_cache: Arc<PlanCache>,
}

/// Explores with `robot` (`seed`: the one it was made with, for the trace).
pub fn explore_robot<R: Robot>(mut robot: R, referee: Referee, seed: u64) -> Explored<R> {
    let report = robot.explore();
    Explored {
        time_s: robot.time_s(),
        path_m: robot.base_path_m(),
        coverage: report.coverage,
        seed,
        referee,
        robot,
        plan_cache: Arc::new(PlanCache::new()),
    }
}

/// Searches an explored scene (the robot is cloned, so `explored` serves again).
pub fn search_explored<R: Robot + Clone>(
    explored: &Explored<R>,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
) -> Result<SearchReport, SearchError> {
    let mut robot = explored.robot.clone();
    search_robot(&mut robot, explored, reasoner, target, config)
}

/// Searches with `robot` as it stands after the exploration `explored` describes (its
/// exploration figures and referee), leaving the robot where the search ended.
pub fn search_robot<R: Robot, E>(
    robot: &mut R,
    explored: &Explored<E>,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
) -> Result<SearchReport, SearchError> {
    search_robot_observed(robot, explored, reasoner, target, config, None)
}

/// Told of every trace event as the search makes it, with the robot as it stands at that
/// moment (its clock, its pose): a recording writes them down, a ROS 2 action sends them as
/// feedback. Observing changes nothing in the search.
pub trait SearchObserver {
    /// One event, just made; `robot` is the robot the search drives.
    fn event(&mut self, event: &Event, robot: &dyn Robot);
}

/// [`search_robot`], telling `observer` of each trace event as it is made.
pub fn search_robot_observed<R: Robot, E>(
    robot: &mut R,
    explored: &Explored<E>,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
    observer: Option<&mut dyn SearchObserver>,
) -> Result<SearchReport, SearchError> {
    if target.trim().is_empty() {
        return Err(SearchError::EmptyTarget);
    }
    search_goals_observed(robot, explored, reasoner, &[Target::exact(target)], config, observer)
}

/// Searches for every one of `goals` (a request in words read by [`godhs_reason::read_request`]
/// and ParseRequest, or [`Target::exact`] labels) in one run on one map, in the order given
/// ([`order_goals`] chooses one), telling `observer` of each trace event. Every view is checked
/// for every goal not yet found; the run ends when all are found or a budget ends.
pub fn search_goals_observed<R: Robot, E>(
    robot: &mut R,
    explored: &Explored<E>,
    reasoner: &dyn Reasoner,
    goals: &[Target],
    config: &SearchConfig,
    observer: Option<&mut dyn SearchObserver>,
) -> Result<SearchReport, SearchError> {
    if goals.is_empty() || goals.iter().any(|g| g.concept.trim().is_empty() || g.labels.is_empty())
    {
        return Err(SearchError::EmptyTarget);
    }
    Ok(engine::run(
        robot,
        &explored.referee,
        (explored.time_s, explored.path_m, explored.coverage, explored.seed),
        reasoner,
        goals,
        config,
        Some(explored.plan_cache.clone()),
        observer.map(|o| o as &mut dyn SearchObserver),
    ))
}

/// The order in which to search for several goals: the one the reasoner places most surely
/// first. Each goal's SortRooms over the room types of `config` gives P(room type | goal); goals
/// are searched by descending largest probability (ties, and reasoners without probabilities, in
/// the request's order). A goal sure of its room is found in few units, and every view of its
/// search looks for the others too; a vague one (something to eat) is left to a search that has
/// already covered ground. One call per goal, not charged to the search.
pub fn order_goals(
    goals: &[Target],
    reasoner: &dyn Reasoner,
    config: &SearchConfig,
) -> Vec<Target> {
    if goals.len() < 2 {
        return goals.to_vec();
    }
    let rooms: Vec<(String, String)> =
        config.room_types.iter().map(|t| (t.clone(), t.clone())).collect();
    let sure: Vec<f64> = goals
        .iter()
        .map(|g| {
            reasoner
                .sort_rooms(&g.concept, &rooms)
                .ok()
                .and_then(|d| d.probabilities().and_then(|p| p.first().copied()))
                .unwrap_or(0.0)
        })
        .collect();
    let mut idx: Vec<usize> = (0..goals.len()).collect();
    idx.sort_by(|&a, &b| sure[b].total_cmp(&sure[a]).then(a.cmp(&b)));
    idx.into_iter().map(|i| goals[i].clone()).collect()
}

pub use account::account;
pub use config::{UnknownStrategy, CHARGED_REASONING_S, DEFAULT_ROOM_TYPES};
pub use engine::TargetFind;
pub use godhs_reason::Target;
pub use labels::{canonical, matches};
pub use metrics::{
    field_from, shortest_in_field, shortest_in_field_by, shortest_to_target, TimeSplit,
};
pub use plus::{
    best_order, expected_cost, false_report_chance, hidden_share, index, left_out_share,
    prior_view_miss, rank_weights, update_after_look, update_after_miss, update_after_report,
    ARM_PER_VIEW_S, DETOUR, EXACT_CANDIDATES, FEATURE_PRIOR, HIDDEN_SHARE, LEFT_OUT_SHARE,
    LEFT_OUT_SHARE_UNITS, MIN_COST_S, MIN_FALSE_REPORT, ROOM_SHARE, TYPICAL_VIEW_M, UNITS_TIME_TIE,
    VIEWS,
};
pub use trace::{from_jsonl, r6, to_jsonl, DecisionRecord, Event, TraceError};
