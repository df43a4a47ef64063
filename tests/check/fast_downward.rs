//! The check's verdicts are the real Fast Downward's: each faulty model below checks with an error,
//! and its compiled PDDL is refused by Fast Downward (or, for the infinite cost, called
//! unsolvable), while the same model with the fault removed checks clean and plans; and a model
//! that writes names in another case than declared checks clean, plans with the built-in planner
//! and with Fast Downward, and both plans validate on the model.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::check::check;
use pddl_forge::diagnostic::{has_errors, Code};
use pddl_forge::model::{read_model, Model};
use pddl_forge::pddl::{compile_domain, compile_problem};
use pddl_forge::plan::{parse_plan, solve, validate, Limits};
use serde_json::Value;

fn fixture(name: &str) -> Value {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/check")
        .join(format!("{name}.json"));
    serde_json::from_str(&util::read(&p)).unwrap()
}

fn model(v: &Value) -> Model {
    let out = read_model(&v.to_string());
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    out.model.unwrap()
}

/// Fast Downward's exit code on the compiled model, with its output for messages.
fn fast_downward(m: &Model) -> (Option<i32>, String) {
    let (exit, text, _) = fast_downward_plan(m);
    (exit, text)
}

/// [`fast_downward`], with the plan it wrote.
fn fast_downward_plan(m: &Model) -> (Option<i32>, String, Option<String>) {
    let run = util::run_fast_downward_on(&compile_domain(m), &compile_problem(m));
    let text = format!("{}\n--- domain\n{}", run.output, compile_domain(m));
    (run.exit, text, run.plan)
}

/// `bad` checks with `code` and Fast Downward does not plan it (exit `fd_exit`, or any failure when
/// `None`); `good` checks clean and Fast Downward plans it.
fn refused_by_both(bad: &Value, code: Code, fd_exit: Option<i32>, good: &Value) {
    let m = model(bad);
    let diags = check(&m);
    assert!(
        diags.iter().any(|d| d.code == code && d.is_error()),
        "{code}: {diags:#?}"
    );
    let (exit, out) = fast_downward(&m);
    match fd_exit {
        Some(e) => assert_eq!(exit, Some(e), "{code}: {out}"),
        None => assert!(
            !matches!(exit, Some(0)),
            "{code}: Fast Downward planned: {out}"
        ),
    }
    let m = model(good);
    let diags = check(&m);
    assert!(!has_errors(&diags), "{code}, repaired: {diags:#?}");
    let (exit, out) = fast_downward(&m);
    assert_eq!(exit, Some(0), "{code}, repaired: {out}");
}

#[test]
fn a_type_named_number() {
    let base = fixture("base");
    let bad: Value = serde_json::from_str(&base.to_string().replace("GRIPPER", "NUMBER")).unwrap();
    refused_by_both(&bad, Code::ReservedName, None, &base);
}

#[test]
fn total_cost_as_a_cost() {
    let bad = fixture("total-cost-in-cost");
    let mut good = bad.clone();
    good["actions"][0]["cost"] = Value::from(1);
    refused_by_both(&bad, Code::TotalCostInCost, None, &good);
}

#[test]
fn two_values_of_one_function() {
    let bad = fixture("conflicting-function-value");
    let mut good = bad.clone();
    good["problem"]["init"].as_array_mut().unwrap().pop();
    refused_by_both(&bad, Code::ConflictingFunctionValue, None, &good);
}

#[test]
fn costs_fast_downward_cannot_read() {
    // Exit 11: 2^31 - 1 is Fast Downward's infinity, the only action to roomb is unusable.
    let with_cost = |n: u64| {
        let mut v = fixture("base");
        v["actions"][0]["cost"] = Value::from(n);
        v["problem"]["metric"] = Value::from("minimize(total-cost())");
        v
    };
    let good = with_cost(2_147_483_646);
    refused_by_both(
        &with_cost(2_147_483_647),
        Code::CostOutOfRange,
        Some(11),
        &good,
    );
    refused_by_both(
        &with_cost(2_147_483_648),
        Code::CostOutOfRange,
        Some(33),
        &good,
    );
    // The same bound on a cost function's value.
    let bad = fixture("cost-out-of-range");
    let mut good = bad.clone();
    *good.pointer_mut("/problem/init/4").unwrap() = Value::from("distance(rooma, roomb) = 1");
    refused_by_both(&bad, Code::CostOutOfRange, Some(33), &good);
}

#[test]
fn derived_predicates_that_cannot_be_stratified() {
    let bad = fixture("unstratified-derived");
    let mut good = bad.clone();
    good["derived"][1]["formula"] = Value::from("at_robby(room)");
    refused_by_both(&bad, Code::UnstratifiedDerived, None, &good);
    // Recursion through a forall: stratified for PDDL 2.2, not for Fast Downward's translator.
    let mut bad = good.clone();
    bad["derived"][0]["formula"] = Value::from("or(not blocked(room), forall(r: ROOM): open(r))");
    refused_by_both(&bad, Code::UnstratifiedDerived, None, &good);
}

#[test]
fn names_in_another_case_than_declared_mean_the_declared_names() {
    let mut v = fixture("base");
    for (at, to) in [
        ("/actions/0/preconditions/0", "AT_ROBBY(From)"),
        ("/actions/0/effects/0", "At_Robby(TO)"),
        ("/actions/0/effects/1", "not at_robby(FROM)"),
        ("/actions/1/preconditions/2", "Free(gripper)"),
        ("/actions/2/effects/0", "AT(ball, room)"),
        ("/problem/init/1", "AT(Ball1, RoomA)"),
        ("/problem/goal/0", "at(BALL1, ROOMB)"),
    ] {
        *v.pointer_mut(at).unwrap() = Value::from(to);
    }
    let m = model(&v);
    let diags = check(&m);
    assert!(diags.is_empty(), "{diags:#?}");
    let r = solve(&m, &Limits::default());
    let plan = r.outcome.plan().expect("the built-in planner solves it");
    let val = validate(&m, plan);
    assert!(val.valid, "{plan}: {}", val.summary());
    let (exit, out, fd_plan) = fast_downward_plan(&m);
    assert_eq!(exit, Some(0), "{out}");
    let fd_plan = parse_plan(&fd_plan.expect("a sas_plan")).unwrap();
    let val = validate(&m, &fd_plan);
    assert!(val.valid, "{fd_plan}: {}", val.summary());
}

/// Fast Downward's exit code on PDDL files as they are.
fn fast_downward_files(domain: &std::path::Path, problem: &std::path::Path) -> Option<i32> {
    util::run_fast_downward(domain, problem).exit
}

/// Published LLM-written pairs Fast Downward refuses: the import refuses the undeclared variable,
/// and the model of the mismatched pair checks with an error.
#[test]
fn llm_written_pairs_fast_downward_refuses_do_not_check_clean() {
    use pddl_forge::pddl::{import, Source};
    let src = |p: &std::path::Path| Source::new(p.display().to_string(), util::read(p));
    let d = util::llm_output("tyrel2024/gpt-3.5/freecell/with_context/domain.pddl");
    let p = util::llm_output("tyrel2024/gpt-3.5/freecell/with_context/problem.pddl");
    assert_eq!(fast_downward_files(&d, &p), Some(31));
    assert!(import(&src(&d), Some(&src(&p))).is_err());
    let d = util::llm_output("tyrel2024/golden/blocks.pddl");
    let p = util::llm_output("tyrel2024/gpt-3.5/blocks/with_context/problem.pddl");
    assert_eq!(fast_downward_files(&d, &p), Some(31));
    let m = import(&src(&d), Some(&src(&p))).unwrap().model;
    let diags = check(&m);
    assert!(
        diags
            .iter()
            .any(|x| x.code == Code::DomainMismatch && x.is_error()),
        "{diags:#?}"
    );
}

/// Recursion through quantifiers: the check refuses exactly the rules Fast Downward's translator
/// calls "not stratifiable" (a `forall`, or an `exists` read negated, counts as a negation).
#[test]
fn the_check_stratifies_derived_predicates_as_fast_downward_does() {
    use pddl_forge::pddl::{import, Source};
    let problem = "(define (problem p) (:domain d) (:objects a b - room) (:init (at-robby a)) (:goal (done)))";
    for (body, stratified) in [
        ("(not (exists (?s - room) (not (good ?s))))", false),
        ("(exists (?s - room) (good ?s))", true),
        (
            "(forall (?s - room) (imply (at-robby ?s) (good ?s)))",
            false,
        ),
        ("(not (forall (?s - room) (not (good ?s))))", true),
        ("(not (good ?r))", false),
    ] {
        let domain = format!(
            "(define (domain d) (:requirements :adl :derived-predicates) (:types room)
              (:predicates (at-robby ?r - room) (good ?r - room) (done))
              (:derived (good ?r - room) (or (at-robby ?r) {body}))
              (:action fin :parameters (?r - room) :precondition (good ?r) :effect (done)))"
        );
        let dir = tempfile::tempdir().unwrap();
        let (d, p) = (dir.path().join("d.pddl"), dir.path().join("p.pddl"));
        std::fs::write(&d, &domain).unwrap();
        std::fs::write(&p, problem).unwrap();
        let m = import(
            &Source::new("d.pddl", domain),
            Some(&Source::new("p.pddl", problem)),
        )
        .unwrap()
        .model;
        let refused = check(&m)
            .iter()
            .any(|x| x.code == Code::UnstratifiedDerived);
        assert_eq!(refused, !stratified, "check: {body}");
        let fd = fast_downward_files(&d, &p);
        assert_eq!(
            fd == Some(0),
            stratified,
            "Fast Downward: {body} (exit {fd:?})"
        );
    }
}
