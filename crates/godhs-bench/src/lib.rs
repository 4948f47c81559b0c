//! # godhs-bench: benchmarks on real houses
//!
//! - [`planner`]: the paper's Table II (pose ordering) over every carrier feature of a set of
//!   scenes, with coverage, IK success and planning time (`godhs bench planner`).
//!
//! Still to come (the benchmark issue): seeded search episodes over ProcTHOR houses, every
//! strategy on the same episodes, Table I with confidence intervals, reports with pictures.

pub mod planner;
