//! The JSON model and its PDDL forms: reading, writing, import and export, round trips, robustness.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../util/mod.rs"]
mod util;

mod formula_props;
mod pddl_benchmarks;
mod pddl_benchmarks_adl;
mod pddl_errors;
mod pddl_fast_downward;
mod pddl_robust;
mod props;
