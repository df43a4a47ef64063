//! IPC 2014 maintenance (tests/data/maintenance): days are facts consumed once, and the greedy
//! search must not strand two planes on one day at two airports. The built-in planner reads such
//! facts (`one_shot.rs`): a state where a landmark still needed has no achiever left once the
//! facts other landmarks are owed are spoken for is a dead end, and an operator that is the only
//! achiever left to a needed landmark is tried first.
#![allow(clippy::unwrap_used)]

use crate::util::{import_pddl, planned};
use pddl_forge::model::Model;
use std::path::Path;

fn maintenance(problem: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/maintenance");
    import_pddl(&dir.join("domain.pddl"), &dir.join(problem))
}

#[test]
fn maintenance_spends_each_day_where_a_plane_still_needs_it() {
    // 55 states today; before, 893,818 in 20 s without a plan. Lama-first: 54 states, 53 steps.
    let (steps, expanded) = planned(&maintenance("maintenance-1-3-060-180-5-001.pddl"));
    assert!(expanded <= 1_000, "{expanded} states expanded");
    assert!(steps <= 60, "one day a step, 60 days: {steps} steps");
}

#[test]
fn maintenance_takes_a_plane_s_last_day_first() {
    // 63 states today; the dead-end test alone still expanded 1.8 million in 20 s (the days
    // that strand planes are found only when spent), trying first the operator every plan from
    // the state needs ends it. Lama-first: 54 states, 54 steps.
    let (steps, expanded) = planned(&maintenance("maintenance-1-3-060-180-5-002.pddl"));
    assert!(expanded <= 1_000, "{expanded} states expanded");
    assert!(steps <= 60, "{steps} steps");
}
