//! Step 4: the built-in planner, Fast Downward, validation, analysis, costs and limits.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../util/mod.rs"]
mod util;

mod adl;
mod analysis;
mod assembly;
mod benchmarks;
mod builtin;
mod costs;
mod cross_validate;
mod deadline;
mod fast_downward;
mod improve;
mod landmarks;
mod limits;
mod one_shot;
mod step4;
mod validate;
