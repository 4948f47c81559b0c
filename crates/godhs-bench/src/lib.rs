//! # godhs-bench: benchmarks on real houses (to be built; see the benchmark issue)
//!
//! Seeded episodes over ProcTHOR houses, every strategy on the same episodes, Table I and
//! Table II with confidence intervals, reports with pictures.
//!
//! It may depend on every library crate. Nothing is implemented yet.
