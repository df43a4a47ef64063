//! The built-in planner's landmark heuristic on real problems where its disjunctive landmarks
//! decide the search: picking a second ball up in gripper, making a sandwich in child-snack (IPC
//! 2014, tests/data/childsnack) are progress only for a landmark "in the left or the right
//! gripper", "one of these sandwiches made".
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{solve, validate, Limits, Outcome};
use std::path::Path;
use std::time::Duration;

fn model(domain: &Path, problem: &Path) -> Model {
    let src = |p: &Path| Source::new(p.display().to_string(), util::read(p));
    import(&src(domain), Some(&src(problem))).unwrap().model
}

/// Solves and validates; returns (steps, states expanded).
fn planned(m: &Model) -> (usize, usize) {
    let r = solve(m, &Limits::standard(Duration::from_secs(60)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{:?}", r.outcome);
    };
    let v = validate(m, plan);
    assert!(v.valid, "{}", v.summary());
    (plan.steps.len(), r.expanded)
}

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
