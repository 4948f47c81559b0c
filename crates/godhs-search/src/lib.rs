//! # godhs-search: GODHS search end to end (to be built; see the search issue)
//!
//! Algorithm 1 of the paper against the simulator with any reasoner, plus the Coverage, Random,
//! Oracle and Flat baselines, the paper's metrics (R_r, R_c, R_i, OSR), and traces.
//!
//! It may depend on `godhs-scene`, `godhs-sim`, `godhs-reason` and `godhs-plan`. Nothing is
//! implemented yet.
