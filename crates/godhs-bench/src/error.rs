//! Why a benchmark step failed: each error names the file or scene and, where there is one, the
//! fix.

use std::path::PathBuf;

/// A benchmark failure.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A ProcTHOR JSONL needs the asset database.
    #[error("{} is a ProcTHOR JSONL: pass the asset database with --assets", path.display())]
    NeedsAssets {
        /// The JSONL.
        path: PathBuf,
    },
    /// A scene did not load or validate.
    #[error(transparent)]
    Scene(#[from] godhs_scene::SceneError),
    /// A file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        message: String,
    },
    /// A line of an episode list is not an episode.
    #[error("{}:{line}: not an episode ({message}); fix: pass a targets.jsonl written by godhs bench search", path.display())]
    NotAnEpisode {
        /// The file.
        path: PathBuf,
        /// The line, 1-based.
        line: usize,
        /// What the JSON reader said.
        message: String,
    },
    /// An episode list holds none.
    #[error("{} holds no episodes", path.display())]
    NoEpisodes {
        /// The file.
        path: PathBuf,
    },
    /// The simulated robot could not start in a scene.
    #[error("{scene}: {source}")]
    Start {
        /// The scene's name.
        scene: String,
        /// Why.
        source: godhs_sim::SimError,
    },
    /// The planner could not be built.
    #[error(transparent)]
    Planner(#[from] godhs_plan::PlannerError),
    /// A robot action failed where the protocol needs it.
    #[error(transparent)]
    Action(#[from] godhs_robot::ActionError),
    /// An SVG picture does not parse.
    #[error("the SVG does not parse: {0}")]
    Svg(String),
    /// A picture is too large to rasterise.
    #[error("a {width}x{height} picture is too large to rasterise")]
    TooLarge {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// A reasoner could not answer a query of the evaluation.
    #[error("the reasoner failed: {0}")]
    Reason(#[from] godhs_reason::ReasonError),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
}
