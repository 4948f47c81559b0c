//! # godhs-bench: benchmarks on real houses
//!
//! - [`planner`]: the paper's Table II (pose ordering) over every carrier feature of a set of
//!   scenes, with coverage, IK success and planning time (`godhs bench planner`).
//! - The search benchmark (`godhs bench search`), the paper's Table I on many houses:
//!   [`episodes`] (the seeded protocol: houses, targets, starts), [`search`] (every strategy
//!   on every episode, houses in parallel, results streamed), [`stats`] (bootstrap intervals),
//!   [`summary`] (the tables, with the paper's rows beside ours), [`report`] (one HTML page
//!   with tables, charts and pictures of chosen episodes) and [`picture`] (SVG to PNG).
//! - [`reasoner_eval`]: a reasoner scored level by level (room, carrier, feature, InferRoom,
//!   vocabulary) against houses' ground truth, beside uniform and frequency baselines
//!   (`godhs reasoner eval`).
//! - [`compare`]: two runs paired episode by episode, with house-clustered intervals, counts of
//!   better / worse / equal episodes and a sign test (`godhs bench compare`).

pub mod compare;
pub mod episodes;
pub mod error;
pub mod picture;
pub mod planner;
pub mod reasoner_eval;
pub mod render;
pub mod report;
pub mod search;
pub mod simulated;
pub mod stats;
pub mod summary;
