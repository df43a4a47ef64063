//! Plan validation: a correct plan passes with a full trace; a wrong step and unmet goals are caught
//! with the failing ground literal and its JSON pointer.
#![allow(clippy::unwrap_used)]

use pddl_forge::model::{read_model, Model};
use pddl_forge::plan::{parse_plan, validate};

fn gripper() -> Model {
    let path = format!(
        "{}/tests/fixtures/plan/gripper.json",
        env!("CARGO_MANIFEST_DIR")
    );
    read_model(&std::fs::read_to_string(path).unwrap())
        .model
        .unwrap()
}

const GOOD: &str = "\
; a hand-written plan
(pick ball1 rooma left)
(PICK ball2 rooma right)
(move rooma roomb)
(drop ball1 roomb left)
(drop ball2 roomb right)
(move roomb rooma)
(pick ball3 rooma left)
(pick ball4 rooma right)
(move rooma roomb)
(drop ball3 roomb left)
(drop ball4 roomb right)
; cost = 11 (unit cost)
";

#[test]
fn a_correct_plan_is_valid_with_a_trace() {
    let m = gripper();
    let plan = parse_plan(GOOD).unwrap();
    let v = validate(&m, &plan);
    assert!(v.valid, "{}", v.summary());
    assert_eq!(v.steps_applied, 11);
    assert_eq!(v.trace.len(), 12);
    let holds = |i: usize, atom: &str| v.trace.state(i).unwrap().iter().any(|a| a == atom);
    assert!(holds(0, "at(ball1, rooma)"));
    assert!(holds(1, "carry(ball1, left)"));
    assert!(!holds(1, "at(ball1, rooma)"));
    assert!(holds(11, "at(ball4, roomb)"));
    let json = serde_json::to_value(&v).unwrap();
    assert_eq!(json["valid"], true);
}

#[test]
fn the_first_failing_precondition_is_reported() {
    let m = gripper();
    // Step 3 drops in roomb, but the robot is still in rooma.
    let plan =
        parse_plan("(pick ball1 rooma left)\n(pick ball2 rooma right)\n(drop ball1 roomb left)\n")
            .unwrap();
    let v = validate(&m, &plan);
    assert!(!v.valid);
    let f = v.failure.as_ref().unwrap();
    assert_eq!(f.step, 3);
    assert_eq!(f.kind, "precondition-false");
    assert_eq!(f.literal.as_deref(), Some("at_robby(roomb)"));
    assert_eq!(f.path.as_deref(), Some("/actions/2/preconditions/1"));
    assert_eq!(v.steps_applied, 2);
    assert!(v.summary().contains("Step 3"), "{}", v.summary());

    // Equality precondition: move rooma rooma.
    let v = validate(&m, &parse_plan("(move rooma rooma)").unwrap());
    let f = v.failure.unwrap();
    assert_eq!(f.literal.as_deref(), Some("rooma != rooma"));
    assert_eq!(f.path.as_deref(), Some("/actions/0/preconditions/1"));
}

#[test]
fn unknown_names_arity_and_types_are_reported() {
    let m = gripper();
    let kind = |text: &str| {
        validate(&m, &parse_plan(text).unwrap())
            .failure
            .unwrap()
            .kind
    };
    assert_eq!(kind("(fly rooma roomb)"), "unknown-action");
    assert_eq!(kind("(move rooma)"), "wrong-arity");
    assert_eq!(kind("(move rooma kitchen)"), "unknown-object");
    assert_eq!(kind("(move ball1 roomb)"), "wrong-type");
}

#[test]
fn unmet_goals_are_listed() {
    let m = gripper();
    let plan =
        parse_plan("(pick ball1 rooma left)\n(move rooma roomb)\n(drop ball1 roomb left)").unwrap();
    let v = validate(&m, &plan);
    assert!(!v.valid);
    assert!(v.failure.is_none());
    let goals: Vec<&str> = v
        .unsatisfied_goals
        .iter()
        .map(|g| g.literal.as_str())
        .collect();
    assert_eq!(
        goals,
        vec!["at(ball2, roomb)", "at(ball3, roomb)", "at(ball4, roomb)"]
    );
    assert_eq!(v.unsatisfied_goals[0].path, "/problem/goal/1");
}

#[test]
fn the_stated_cost_is_checked_against_the_unit_cost() {
    let m = gripper();
    let file = pddl_forge::plan::parse_plan_file(GOOD).unwrap();
    let mut v = validate(&m, &file.plan);
    v.check_stated_cost(file.stated_cost);
    assert!(v.valid, "{}", v.summary());
    assert_eq!(v.cost, Some(pddl_forge::plan::PlanCost::unit(11)));
    assert!(
        v.summary().contains("cost 11 (unit cost)"),
        "{}",
        v.summary()
    );
    let wrong = GOOD.replace("cost = 11", "cost = 10");
    let file = pddl_forge::plan::parse_plan_file(&wrong).unwrap();
    let mut v = validate(&m, &file.plan);
    v.check_stated_cost(file.stated_cost);
    assert!(!v.valid && v.cost_mismatch);
    assert!(v.summary().contains("states cost 10"), "{}", v.summary());
    // A plan without a cost line is checked as before.
    let mut v = validate(&m, &file.plan);
    v.check_stated_cost(None);
    assert!(v.valid);
}

/// The checks under limits (the `plan` command's guard, step 4) keep no trace: on a long plan the
/// trace is most of the work. The verdict is the same.
#[test]
fn validation_under_limits_gives_the_same_verdict_without_the_trace() {
    use pddl_forge::plan::{validate_within, Limits};
    let m = gripper();
    let plan = parse_plan(GOOD).unwrap();
    let limits = Limits::standard(std::time::Duration::from_secs(60));
    let full = validate(&m, &plan);
    let quick = validate_within(&m, &plan, &limits).unwrap();
    assert_eq!(full.trace.len(), 12);
    assert!(quick.trace.is_empty());
    assert_eq!(
        (quick.valid, quick.steps_applied, quick.cost),
        (full.valid, full.steps_applied, full.cost)
    );
    let mut short = plan.clone();
    short.steps.pop();
    let quick = validate_within(&m, &short, &limits).unwrap();
    assert!(!quick.valid && quick.trace.is_empty());
    assert_eq!(quick.summary(), validate(&m, &short).summary());
}
