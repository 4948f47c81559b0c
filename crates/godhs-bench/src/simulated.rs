//! Searches in the simulator, in one call: make the simulated robot for a scene, explore, search.
//! The simulator is the robot ([`godhs_robot::Robot`]) and hands its referee to the search for
//! the metrics.

use godhs_reason::{Reasoner, Target};
use godhs_scene::Scene;
use std::path::PathBuf;

use godhs_record::{RecordError, Recorder, RecordingRobot};
use godhs_search::{
    explore_robot, search_explored, search_goals_observed, Explored, SearchConfig, SearchError,
    SearchReport,
};
use godhs_sim::{NoiseConfig, SimConfig, SimError, Simulator};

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
    explore_in_simulator_with(scene, seed, NoiseConfig::default(), 0)
}

/// The default simulated robot in `scene` with the detector model `noise` (confusing items among
/// WordNet's siblings of their labels, [`godhs_reason::similar_labels`]).
pub fn simulator_with(scene: Scene, seed: u64, noise: NoiseConfig) -> Result<Simulator, SimError> {
    let sim = Simulator::new(scene, SimConfig { noise, ..SimConfig::default() }, seed)?;
    let similar = sim.similar_table(godhs_reason::similar_labels);
    Ok(sim.with_similar_labels(similar))
}

/// [`explore_in_simulator`] with the detector model `noise` and its draw `detector_seed`
/// ([`Simulator::set_detector_seed`]; 0 the seed's own). Exploration itself does not use the
/// detector: the same map and carriers under every model and draw.
pub fn explore_in_simulator_with(
    scene: Scene,
    seed: u64,
    noise: NoiseConfig,
    detector_seed: u64,
) -> Result<Explored<Simulator>, SimError> {
    let mut sim = simulator_with(scene, seed, noise)?;
    sim.set_detector_seed(detector_seed);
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

/// A search in the simulator that was recorded.
#[derive(Debug)]
pub struct RecordedSearch {
    /// The search's report.
    pub report: SearchReport,
    /// The simulator as exploration left it.
    pub explored: Explored<Simulator>,
    /// Where the recording was written, or why it could not be (the search is not lost).
    pub written: Result<PathBuf, RecordError>,
}

/// [`search_in_simulator`] for `goals` (one [`Target::exact`] label, or a request's targets),
/// recorded: exploration and search written to `recorder` (the true
/// rooms drawn under `evaluation/`), which is then finished. The same search as without the
/// recording. The simulated detector follows `noise`, drawn by `detector_seed`
/// ([`Simulator::set_detector_seed`]); the simulator and its exploration are seeded `sim_seed`
/// (a benchmark episode's `explore_seed`), the search `config.seed` (its `seed`).
#[allow(clippy::too_many_arguments)]
pub fn search_in_simulator_recorded(
    scene: Scene,
    reasoner: &dyn Reasoner,
    goals: &[Target],
    config: &SearchConfig,
    sim_seed: u64,
    noise: NoiseConfig,
    detector_seed: u64,
    recorder: &Recorder,
) -> Result<RecordedSearch, SimulatedError> {
    let mut sim = simulator_with(scene, sim_seed, noise)?;
    sim.set_detector_seed(detector_seed);
    let referee = sim.referee();
    recorder.draw_truth(&referee, sim.time_s());
    let explored = explore_robot(RecordingRobot::new(sim, recorder), referee, sim_seed);
    let mut robot = explored.robot.clone();
    let (report, written) =
        search_and_finish(&mut robot, &explored, reasoner, goals, config, recorder)?;
    let Explored { robot, referee, time_s, path_m, coverage, seed, plan_cache } = explored;
    let explored =
        Explored { robot: robot.into_inner(), referee, time_s, path_m, coverage, seed, plan_cache };
    Ok(RecordedSearch { report, explored, written })
}

/// The search of an explored scene, recorded to `recorder` from where exploration left the
/// robot (the map as explored, then the search; the true rooms under `evaluation/`), which is
/// then finished. The same search as [`search_explored`]; beside it, whether the recording
/// was written (a recording that failed does not fail the search).
pub fn search_explored_recorded(
    explored: &Explored<Simulator>,
    reasoner: &dyn Reasoner,
    goals: &[Target],
    config: &SearchConfig,
    recorder: &Recorder,
) -> Result<(SearchReport, Result<PathBuf, RecordError>), SearchError> {
    recorder.draw_truth(&explored.referee, explored.robot.time_s());
    let mut robot = RecordingRobot::new(explored.robot.clone(), recorder);
    search_and_finish(&mut robot, explored, reasoner, goals, config, recorder)
}

/// Searches with a recording robot, the recorder observing, then finishes the recording.
fn search_and_finish<E>(
    robot: &mut RecordingRobot<'_, Simulator>,
    explored: &Explored<E>,
    reasoner: &dyn Reasoner,
    goals: &[Target],
    config: &SearchConfig,
    recorder: &Recorder,
) -> Result<(SearchReport, Result<PathBuf, RecordError>), SearchError> {
    let report =
        search_goals_observed(robot, explored, reasoner, goals, config, Some(&mut &*recorder))?;
    Ok((report, recorder.finish(&*robot)))
}
