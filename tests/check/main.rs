//! The consistency checks (Table I codes, formulas, repairs) on fixtures, benchmarks and against Fast Downward.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../util/mod.rs"]
mod util;

#[path = "../util/faults/mod.rs"]
mod faults;

mod benchmarks;
mod codes;
mod fast_downward;
mod fixes;
mod formulas;
mod repair;
