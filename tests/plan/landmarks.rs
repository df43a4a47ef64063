//! The built-in planner's landmark heuristic on real problems where its disjunctive landmarks
//! decide the search: picking a second ball up in gripper, making a sandwich in child-snack (IPC
//! 2014, tests/data/childsnack) are progress only for a landmark "in the left or the right
//! gripper", "one of these sandwiches made".
#![allow(clippy::unwrap_used)]

use crate::util;
use std::path::Path;
use util::{import_pddl as model, planned};

#[test]
fn gripper_first_plans_carry_two_balls_a_trip() {
    // Fast Downward's lama-first: 53 steps; the build without disjunctive landmarks: 69.
    let m = model(
        &util::bench("gripper/domain.pddl"),
        &util::bench("gripper/p03.pddl"),
    );
    let (steps, _) = planned(&m);
    assert!(steps <= 57, "gripper p03: {steps} steps");
}

#[test]
fn child_snack_from_ipc_2014_is_solved_in_few_expansions() {
    let problem = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/childsnack/child-snack_pfile05-2.pddl");
    let m = model(&util::bench("childsnack/domain.pddl"), &problem);
    let (steps, expanded) = planned(&m);
    // 509 states today; without disjunctive landmarks it did not end within 20 s (release).
    assert!(expanded <= 5_000, "{expanded} states expanded");
    // Fast Downward's lama-first plan has 56 steps.
    assert!(steps <= 70, "{steps} steps");
}
