//! Searches in the simulator, in one call: make the simulated robot for a scene, explore, search.
//! The simulator is the robot ([`godhs_robot::Robot`]) and hands its referee to the search for
//! the metrics.

use godhs_reason::Reasoner;
use godhs_scene::Scene;
use godhs_search::{explore_robot, search_explored, Explored, SearchConfig, SearchReport};
use godhs_sim::{SimConfig, SimError, Simulator};

/// Why a simulated search could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimulatedError {
    /// The simulator could not place the robot.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The search could not start.
    #[error(transparent)]
    Search(#[from] godhs_search::SearchError),
}

/// Enters `scene` with the default simulated robot (seeded) and explores it.
pub fn explore_in_simulator(scene: Scene, seed: u64) -> Result<Explored<Simulator>, SimError> {
    let sim = Simulator::new(scene, SimConfig::default(), seed)?;
    let referee = sim.referee();
    Ok(explore_robot(sim, referee, seed))
}

/// Explores `scene` (seeded with the search's seed) and searches it for `target`.
pub fn search_in_simulator(
    scene: Scene,
    reasoner: &dyn Reasoner,
    target: &str,
    config: &SearchConfig,
) -> Result<SearchReport, SimulatedError> {
    let explored = explore_in_simulator(scene, config.seed)?;
    Ok(search_explored(&explored, reasoner, target, config)?)
}
