//! IPC assembly (tests/data/assembly, from the public Fast Downward benchmark collection): an
//! action whose precondition and conditional effect quantify over parts through static atoms
//! over its parameters (`forall p: imply(part-of(p, w), incorporated(p, w))`), whose lifted normal
//! form has thousands of disjuncts; per binding of the parameters the static atoms evaluate and
//! the built-in planner plans it.
#![allow(clippy::unwrap_used)]

use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{solve, validate, Limits, Outcome};
use std::path::Path;
use std::time::Duration;

fn assembly(problem: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/assembly");
    let src = |f: &str| {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        Source::new(format!("assembly/{f}"), text)
    };
    import(&src("domain.pddl"), Some(&src(problem)))
        .unwrap()
        .model
}

#[test]
fn assembly_plans_through_a_conditional_effect_normalised_per_binding() {
    let m = assembly("prob01.pddl");
    let r = solve(&m, &Limits::standard(Duration::from_secs(60)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("assembly prob01: {:?}", r.outcome);
    };
    // The goal, `complete(...)`, is only ever added by `assemble`'s conditional effect: a valid
    // plan has had it fire.
    let v = validate(&m, plan);
    assert!(v.valid, "{}", v.summary());
    assert!(
        plan.steps.iter().any(|s| s.action == "assemble"),
        "{plan:?}"
    );
    // Fast Downward's lama-first plan has 28 steps.
    assert!(plan.steps.len() <= 40, "{} steps", plan.steps.len());
    let mut short = plan.clone();
    short.steps.pop();
    assert!(!validate(&m, &short).valid, "the shortened plan");
}
