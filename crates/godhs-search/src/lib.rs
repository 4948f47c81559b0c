//! # godhs-search: GODHS (Algorithm 1) end to end, its baselines, metrics and traces
//!
//! A search runs against the simulator, which alone holds the ground truth: the searcher learns
//! the house through exploration (LiDAR mapping, the carriers recognised on the way), room
//! segmentation, focused scans, and the detections of each camera view. The strategies and the
//! dynamic updates are described in [`engine`]; the metrics in [`metrics`]; the trace in
//! [`trace`]; the readable account in [`account`].
//!
//! ```
//! use godhs_search::{search, SearchConfig};
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json")).unwrap();
//! let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
//! let report = search(scene, &godhs_reason::embedded::EmbeddedReasoner, "orange", &SearchConfig::default()).unwrap();
//! assert!(report.metrics.success);
//! ```

pub mod account;
pub mod config;
pub mod engine;
pub mod labels;
pub mod metrics;
pub mod plus;
pub mod render;
pub mod trace;

pub use config::{SearchConfig, Strategy};
pub use engine::SearchReport;
pub use metrics::{Metrics, Outcome};

use godhs_reason::Reasoner;
use godhs_scene::Scene;
use godhs_sim::{SimConfig, SimError, Simulator};

/// Why a search could not start.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The simulator could not place the robot.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The target is empty.
    #[error("the target is empty; name the object to find (for example --target orange)")]
    EmptyTarget,
    /// The planner could not be built.
    #[error("{0}")]
    Planner(String),
}

/// A simulator after exploration (Algorithm 1, lines 2-8), to run several searches from the
/// same map.
#[derive(Debug, Clone)]
pub struct Explored {
    /// The simulator, explored.
    pub sim: Simulator,
    /// Exploration time, seconds.
    pub time_s: f64,
    /// Exploration path, metres.
    pub path_m: f64,
    /// Share of the reachable free floor mapped.
    pub coverage: f64,
    /// The simulator's seed.
    pub seed: u64,
}

/// Enters the scene and explores it.
pub fn explore(scene: Scene, seed: u64) -> Result<Explored, SearchError> {
    Ok(explore_sim(Simulator::new(scene, SimConfig::default(), seed)?, seed))
}

/// Explores with a simulator already made (`seed`: the one it was made with, for the trace).
pub fn explore_sim(mut sim: Simulator, seed: u64) -> Explored {
    let report = sim.explore();
    Explored {
        time_s: sim.time_s(),
        path_m: sim.base_path_m(),
        coverage: report.coverage,
        seed,
        sim,
    }
}

/// Searches an explored scene (the simulator is cloned, so `explored` serves again).
pub fn search_explored(
    explored: &Explored,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
) -> Result<SearchReport, SearchError> {
    if target.trim().is_empty() {
        return Err(SearchError::EmptyTarget);
    }
    engine::run(
        explored.sim.clone(),
        (explored.time_s, explored.path_m, explored.coverage, explored.seed),
        reasoner,
        target,
        config,
    )
    .map_err(SearchError::Planner)
}

/// Explores `scene` and searches it for `target`.
pub fn search(
    scene: Scene,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
) -> Result<SearchReport, SearchError> {
    if target.trim().is_empty() {
        return Err(SearchError::EmptyTarget);
    }
    let explored = explore(scene, config.seed)?;
    search_explored(&explored, reasoner, target, config)
}
