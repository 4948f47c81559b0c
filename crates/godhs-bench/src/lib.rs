//! # godhs-bench: benchmarks on real houses
//!
//! - `planner`: the paper's Table II (pose ordering) over every carrier feature of a set of
//!   scenes, with coverage, IK success and planning time (`godhs bench planner`); its shortest
//!   paths come from `reference`, written apart from the planner's orderer.
//! - The search benchmark (`godhs bench search`), the paper's Table I on many houses:
//!   `episodes` (the seeded protocol: houses, targets, starts), `search` (every strategy
//!   on every episode, houses in parallel, results streamed), `stats` (bootstrap intervals),
//!   `summary` (the tables, with the paper's rows beside ours), `report` (one HTML page
//!   with tables, charts and pictures of chosen episodes) and `picture` (SVG to PNG).
//! - `reasoner_eval`: a reasoner scored level by level (room, carrier, feature, InferRoom,
//!   vocabulary) against houses' ground truth, beside uniform and frequency baselines
//!   (`godhs reasoner eval`).
//! - `shard`: a run split into N parts by house (`--shard K/N`) and the parts joined again
//!   (`godhs bench merge`), checked to belong to one run.
//! - `compare`: two runs paired episode by episode, with house-clustered intervals, counts of
//!   better / worse / equal episodes and a sign test (`godhs bench compare`).

mod compare;
mod episodes;
mod error;
mod picture;
mod planner;
mod reasoner_eval;
mod reference;
mod render;
mod report;
mod search;
mod shard;
mod simulated;
mod stats;
mod summary;
mod visibility;

pub use compare::{
    compare, comparison_markdown, pair_strategies, read_run, sign_test, CompareError, Comparison,
    EpisodeResult, MetricDiff, Run, StrategyDiff, EQUAL_WITHIN, METRICS,
};
pub use episodes::{
    eligible_targets, house_seed, is_fixture, mix, pick_targets, pick_targets_of, read_episodes,
    Episode, HouseRef, TargetsKind, CATEGORY_SIZE, FIXTURES, PAIR_SEPARATOR,
};
pub use error::BenchError;
pub use picture::svg_to_png;
pub use planner::{
    bench_scene, planner_checks, planner_markdown, summarize_planner, FeatureResult, PlannerRow,
    PlannerSummary, ViewsRow, VARIANTS,
};
pub use reasoner_eval::{evaluate, load_houses, ReasonerEval};
pub use reference::{
    brute_force, euclidean, path_reference, reference_sum, spanning_tree, subset_program,
    PathReference, REFERENCE_BRUTE_FORCE_MAX, REFERENCE_EXACT_MAX,
};
pub use render::{
    explore_and_render, render_svg, render_svg_with, trace_seed, RenderOptions, RENDER_HEADER_PX,
};
pub use report::{
    choose_episodes, noise_chart, osr_chart, report_html, report_pictures, rooms_histogram, Picture,
};
pub use search::{
    git_describe, perfect_detector, run_benchmark, run_house, HouseJob, Message, Provenance,
    Record, RecordEpisodes, RunOptions, BUILD_REVISION, TIMED_OUT, VERSION,
};
pub use shard::{merge_shards, read_run_records, MergeError, Merged, Shard};
pub use simulated::{
    explore_in_simulator, explore_in_simulator_with, search_explored_recorded, search_in_simulator,
    search_in_simulator_recorded, simulator_with, SimulatedError,
};
pub use stats::{bootstrap, clustered, clustered_by_house, Estimate, RESAMPLES};
pub use summary::{
    checks, noise_levels, summarize, summary_csv, summary_markdown, text_table, Failure, Group,
    NoiseRow, Row, Summary, VisibilityCounts, WallTime, MANY_ROOMS, NOT_FOUND, PAPER_TABLE_I,
    WALL_PHASES,
};
pub use visibility::{visibility, visibility_by, Unseen, Visibility, VisibilityConfig};
