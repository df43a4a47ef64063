//! The command line: every subcommand, its exit codes, hardening and JSON schemas.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../util/mod.rs"]
mod util;

mod compare;
mod compare_derived;
mod compare_order;
mod core;
mod fix;
mod hardening;
mod json_schema;
mod plan;
mod test_reference;
mod test_suite;
