//! Step 4 on models beyond STRIPS: the built-in planner normalises and plans them (derived
//! predicates as stratified axioms included); Fast Downward gets the compiled task, and every plan
//! is validated with quantifiers, conditional effects and derived predicates; a plan that is not
//! valid is caught.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::{read_model, Model};
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{parse_plan, step4, validate, Limits, Outcome, Planner, Verdict};
use std::time::Duration;

fn adl(set: &str, problem: &str) -> Model {
    let dir = util::benchmarks_adl_dir();
    let src = |f: &str| Source::new(format!("{set}/{f}"), util::read(&dir.join(set).join(f)));
    import(&src("domain.pddl"), Some(&src(problem)))
        .unwrap()
        .model
}

fn fd() -> Planner {
    Planner::FastDownward(util::fast_downward())
}

#[test]
fn step_4_plans_beyond_strips_with_the_builtin_planner() {
    // Conditional effects: step 4 plans with the built-in planner, the plan validates, and the
    // reachability analysis runs on the normalised task.
    let m = adl("miconic-simpleadl", "p01.pddl");
    let dir = tempfile::tempdir().unwrap();
    let r = step4(
        &m,
        &Planner::Builtin,
        &Limits::standard(Duration::from_secs(20)),
        dir.path(),
    );
    let plan = match &r.outcome {
        Outcome::Solved(p) => p.clone(),
        o => panic!("expected solved, got {o:?}"),
    };
    assert!(validate(&m, &plan).valid);
    let a = r.analysis.as_ref().expect("the analysis");
    assert!(
        matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
        "{}",
        a.verdict_text
    );
    assert!(a.reachable_ground_actions > 0 && a.unreachable_actions.is_empty());
    // Derived predicates: planned with axioms, the plan validated and analysed.
    let m = adl("psr-middle", "p01.pddl");
    let r = step4(
        &m,
        &Planner::Builtin,
        &Limits::standard(Duration::from_secs(20)),
        dir.path(),
    );
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("psr-middle: expected solved, got {:?}", r.outcome);
    };
    assert!(validate(&m, plan).valid);
    let a = r.analysis.as_ref().expect("the analysis");
    assert!(
        matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
        "{:?}: {}",
        a.verdict,
        a.verdict_text
    );
    assert!(
        a.reachable_ground_actions > 0,
        "the analysis grounded the task"
    );
    // Action costs alone are not refused: the search ignores them (as lama-first's first iteration).
    let costs = read_model(
        r#"{"domain": "d", "types": [], "predicates": ["p()"],
            "actions": [{"signature": "a", "preconditions": [], "effects": ["p"], "cost": 3}],
            "problem": {"name": "q", "objects": [], "init": [], "goal": ["p"], "metric": "minimize(total-cost())"}}"#,
    )
    .model
    .unwrap();
    let r = step4(
        &costs,
        &Planner::Builtin,
        &Limits::standard(Duration::from_secs(20)),
        dir.path(),
    );
    assert!(matches!(r.outcome, Outcome::Solved(_)), "{:?}", r.outcome);
}

#[test]
fn fast_downward_solves_adl_benchmarks_and_the_plans_validate() {
    for set in [
        "briefcaseworld",
        "miconic-simpleadl",
        "fridge",
        "psr-middle",
        "caldera-sat18",
        "nurikabe-sat18",
    ] {
        let m = adl(set, "p01.pddl");
        let dir = tempfile::tempdir().unwrap();
        let r = step4(
            &m,
            &fd(),
            &Limits::standard(Duration::from_secs(60)),
            dir.path(),
        );
        // `Solved` only after the plan validated against the model itself.
        let Outcome::Solved(plan) = &r.outcome else {
            panic!("{set}: {:?}", r.outcome);
        };
        assert!(!plan.steps.is_empty(), "{set}");
        let v = validate(&m, plan);
        assert!(v.valid, "{set}: {}", v.summary());
        let a = r.analysis.as_ref().unwrap();
        assert!(
            matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
            "{set}: {}",
            a.verdict_text
        );
        // The reachability analysis ran on the model (derived predicates included).
        assert!(a.reachable_facts > 0, "{set}: {}", a.verdict_text);
        // Dropping the last step leaves a goal false.
        let mut short = plan.clone();
        short.steps.pop();
        let v = validate(&m, &short);
        assert!(!v.valid, "{set}: a plan without its last step validated");
    }
}

/// A hand model where only the conditional effect makes the plan valid, and a derived predicate
/// with negation (stratified) in the goal.
const CARRY: &str = r#"{"domain": "carry", "types": ["ROOM", "BALL"], "constants": ["roomb: ROOM"],
  "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "in_box(b: BALL)", "done()", "stray(b: BALL)"],
  "derived": [{"signature": "stray(b: BALL)", "formula": "not in_box(b)"},
              {"signature": "done()", "formula": "forall(b: BALL): and(not stray(b), at(b, roomb))"}],
  "actions": [
    {"signature": "pack(b: BALL, r: ROOM)", "preconditions": ["at_robby(r)", "at(b, r)"], "effects": ["in_box(b)"]},
    {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)", "from != to"],
     "effects": ["not at_robby(from)", "at_robby(to)",
                 "forall(b: BALL): when(and(in_box(b), at(b, from))): and(not at(b, from), at(b, to))"]}],
  "problem": {"name": "p", "objects": ["rooma: ROOM", "b1: BALL", "b2: BALL"],
    "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"], "goal": ["done"]}}"#;

#[test]
fn validation_applies_conditional_effects_and_derived_predicates() {
    let m = read_model(CARRY).model.unwrap();
    let plan = |t: &str| parse_plan(t).unwrap();
    let good = plan("(pack b1 rooma)\n(pack b2 rooma)\n(move rooma roomb)\n");
    let v = validate(&m, &good);
    assert!(v.valid, "{}", v.summary());
    assert!(
        v.trace
            .state(3)
            .unwrap()
            .contains(&"at(b2, roomb)".to_string()),
        "{:?}",
        v.trace.state(3).unwrap()
    );
    // The derived atoms of every state are in the trace (not among the basic atoms): both balls
    // stray at first, b1 no longer after it is packed, and the goal `done` holds at the end only.
    let derived = |v: &pddl_forge::plan::Validation, i: usize| v.trace.derived(i).unwrap().to_vec();
    assert_eq!(derived(&v, 0), ["stray(b1)", "stray(b2)"]);
    assert_eq!(derived(&v, 1), ["stray(b2)"]);
    assert!(derived(&v, 2).is_empty());
    assert_eq!(derived(&v, 3), ["done()"]);
    assert!(v.trace.derived(4).is_none());
    assert!(!v.trace.state(3).unwrap().contains(&"done()".to_string()));
    assert_eq!(v.trace.change(1).unwrap().added, ["in_box(b1)"]);
    assert!(v.trace.change(0).is_none());
    // b2 not packed: the conditional effect leaves it behind, and the derived goal is false.
    let v = validate(&m, &plan("(pack b1 rooma)\n(move rooma roomb)\n"));
    assert_eq!(derived(&v, 2), ["stray(b2)"]);
    assert!(!v.valid);
    assert_eq!(v.unsatisfied_goals[0].literal, "done()");
    // A false precondition formula is reported with its place.
    let v = validate(&m, &plan("(move rooma rooma)\n"));
    let f = v.failure.unwrap();
    assert_eq!(f.kind, "precondition-false");
    assert_eq!(f.path.as_deref(), Some("/actions/1/preconditions/1"));
    // The same model through Fast Downward: solved and validated.
    let dir = tempfile::tempdir().unwrap();
    let r = step4(
        &m,
        &fd(),
        &Limits::standard(Duration::from_secs(60)),
        dir.path(),
    );
    assert!(matches!(r.outcome, Outcome::Solved(_)), "{:?}", r.outcome);
}

#[test]
fn a_derived_predicate_through_its_own_negation_is_reported() {
    let text = CARRY.replace(
        r#""formula": "not in_box(b)""#,
        r#""formula": "not stray(b)""#,
    );
    let m = read_model(&text).model.unwrap();
    let v = validate(&m, &parse_plan("(pack b1 rooma)\n").unwrap());
    assert!(
        v.model_error
            .as_deref()
            .unwrap_or("")
            .contains("not stratified"),
        "{v:?}"
    );
}

/// The built-in planner on the benchmarks-adl problems it solves in well under a second (release):
/// each plan validates against the model (quantifiers, conditional effects), with the search effort
/// bounded.
#[test]
fn builtin_planner_plans_adl_benchmarks_and_the_plans_validate() {
    use pddl_forge::plan::solve;
    let cases: &[(&str, &[u32], usize)] = &[
        ("briefcaseworld", &[1, 2, 3, 4, 5], 1_000),
        ("miconic-simpleadl", &[1, 2, 3, 4, 5, 6], 1_000),
        ("fridge", &[1, 2], 20_000),
        ("caldera-sat18", &[1, 2], 1_000),
        ("nurikabe-sat18", &[1, 2], 1_000),
        ("spider-sat18", &[1], 10_000),
        ("data-network-sat18", &[2, 5, 6], 20_000),
    ];
    for &(set, problems, max_expanded) in cases {
        for p in problems {
            let m = adl(set, &format!("p0{p}.pddl"));
            let r = solve(&m, &Limits::standard(Duration::from_secs(600)));
            let Outcome::Solved(plan) = &r.outcome else {
                panic!("{set}/p0{p}: {:?}", r.outcome);
            };
            let v = validate(&m, plan);
            assert!(v.valid, "{set}/p0{p}: {}", v.summary());
            assert!(
                r.expanded <= max_expanded,
                "{set}/p0{p}: {} expanded",
                r.expanded
            );
            let mut short = plan.clone();
            short.steps.pop();
            assert!(!validate(&m, &short).valid, "{set}/p0{p}: shortened plan");
        }
    }
}

/// CARRY without its derived predicates: only the conditional effect of `move` carries the balls.
fn carry(goal: &str) -> Model {
    let json = format!(
        r#"{{"domain": "carry", "types": ["ROOM", "BALL"], "constants": ["roomb: ROOM"],
  "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "in_box(b: BALL)"],
  "actions": [
    {{"signature": "pack(b: BALL, r: ROOM)", "preconditions": ["at_robby(r)", "at(b, r)"], "effects": ["in_box(b)"]}},
    {{"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)", "from != to"],
     "effects": ["not at_robby(from)", "at_robby(to)",
                 "forall(b: BALL): when(and(in_box(b), at(b, from))): and(not at(b, from), at(b, to))"]}}],
  "problem": {{"name": "p", "objects": ["rooma: ROOM", "b1: BALL", "b2: BALL"],
    "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"], "goal": [{goal}]}}}}"#
    );
    read_model(&json).model.unwrap()
}

#[test]
fn builtin_planner_applies_conditional_effects_read_before_the_step() {
    use pddl_forge::plan::solve;
    let m = carry(r#""at(b1, roomb)", "at(b2, roomb)""#);
    let r = solve(&m, &Limits::standard(Duration::from_secs(20)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{:?}", r.outcome);
    };
    assert!(validate(&m, plan).valid);
    // Both balls packed, then one move carries both: the effect fires per ball.
    let names: Vec<&str> = plan.steps.iter().map(|s| s.action.as_str()).collect();
    assert_eq!(names, ["pack", "pack", "move"], "{plan:?}");
    assert!(r.expanded <= 10, "{}", r.expanded);
}

#[test]
fn a_disjunctive_goal_is_reached_through_a_goal_action_the_plan_does_not_show() {
    use pddl_forge::plan::solve;
    let m = carry(r#""or(at(b1, roomb), and(in_box(b2), not at(b2, rooma)))""#);
    assert!(!m.problem.goal_formulas.is_empty());
    let r = solve(&m, &Limits::standard(Duration::from_secs(20)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{:?}", r.outcome);
    };
    assert!(validate(&m, plan).valid, "{plan:?}");
    assert!(plan.steps.iter().all(|s| !s.action.starts_with("__")));
    assert_eq!(plan.steps.len(), 2, "{plan:?}");
}

#[test]
fn a_quantified_precondition_whose_normal_form_explodes_becomes_a_hidden_rule() {
    use pddl_forge::plan::solve;
    let objects = objects_of_t(10);
    let json = |pre: &str| {
        format!(
            r#"{{"domain": "d", "types": ["T"], "predicates": ["p(x: T)", "q(x: T)", "done()"],
  "actions": [
    {{"signature": "flip(x: T)", "preconditions": [], "effects": ["p(x)", "not q(x)"]}},
    {{"signature": "finish", "preconditions": ["{pre}"], "effects": ["done"]}}],
  "problem": {{"name": "q", "objects": [{objects}], "init": [], "goal": ["done"]}}}}"#
        )
    };
    // 2^10 disjuncts: compiled into a rule (as Fast Downward compiles a universal condition into
    // an axiom), planned, and the plan valid on the model as written.
    let (_, plan) = solved(&json("forall(x: T): or(p(x), q(x))"));
    assert_eq!(plan.steps.len(), 11, "{plan:?}");
    // Without a quantifier there is nothing to compile: the refusal names the action.
    let ors: Vec<String> = (0..10).map(|i| format!("or(p(o{i}), q(o{i}))")).collect();
    let m = read_model(&json(&format!("and({})", ors.join(", "))))
        .model
        .unwrap();
    match solve(&m, &Limits::standard(Duration::from_secs(20))).outcome {
        Outcome::Unsupported(why) => {
            assert!(why.contains("action 'finish'"), "{why}");
            assert!(why.contains("--planner fast-downward"), "{why}");
        }
        o => panic!("expected unsupported, got {o:?}"),
    }
}

/// Derived predicates (psr-middle): the built-in planner's plan and Fast Downward's plan for the same
/// problem both validate with our validator (which evaluates the derived predicates on the lifted
/// model); dropping the built-in plan's last step leaves the goal false.
#[test]
fn builtin_planner_plans_derived_predicates_and_agrees_with_fast_downward() {
    use pddl_forge::plan::solve;
    for p in ["p01.pddl", "p02.pddl", "p03.pddl"] {
        let m = adl("psr-middle", p);
        let r = solve(&m, &Limits::standard(Duration::from_secs(120)));
        let Outcome::Solved(plan) = &r.outcome else {
            panic!("psr-middle/{p}: {:?}", r.outcome);
        };
        let v = validate(&m, plan);
        assert!(v.valid, "psr-middle/{p}: {}", v.summary());
        assert!(
            r.expanded <= 2_000,
            "psr-middle/{p}: {} expanded",
            r.expanded
        );
        let mut short = plan.clone();
        short.steps.pop();
        assert!(
            !validate(&m, &short).valid,
            "psr-middle/{p}: shortened plan"
        );
        let dir = tempfile::tempdir().unwrap();
        let fd = step4(
            &m,
            &fd(),
            &Limits::standard(Duration::from_secs(60)),
            dir.path(),
        );
        let Outcome::Solved(fd_plan) = &fd.outcome else {
            panic!("psr-middle/{p} with Fast Downward: {:?}", fd.outcome);
        };
        let v = validate(&m, fd_plan);
        assert!(v.valid, "psr-middle/{p} Fast Downward: {}", v.summary());
    }
}

/// `"o0: T", "o1: T", ...`: `n` objects of type `T`, for a JSON model's object list.
fn objects_of_t(n: usize) -> String {
    let objects: Vec<String> = (0..n).map(|i| format!("\"o{i}: T\"")).collect();
    objects.join(", ")
}

fn solved(json: &str) -> (Model, pddl_forge::plan::Plan) {
    let m = read_model(json).model.unwrap();
    let r = pddl_forge::plan::solve(&m, &Limits::standard(Duration::from_secs(60)));
    let Outcome::Solved(plan) = r.outcome else {
        panic!("{:?}", r.outcome);
    };
    let v = validate(&m, &plan);
    assert!(v.valid, "{plan:?}: {}", v.summary());
    (m, plan)
}

/// Negation over a lower stratum: `free(r)` is `not blocked(r)`, and `blocked` (from a box in the
/// room) must be complete before `free` is evaluated. The short way runs through the blocked room;
/// evaluated too early, `free(r2)` would hold and the plan take it (and fail validation).
#[test]
fn a_negated_derived_atom_is_read_after_its_lower_stratum_is_complete() {
    let (_, plan) = solved(
        r#"{"domain": "rooms", "types": ["ROOM", "BOX"],
  "predicates": ["at(r: ROOM)", "box_in(b: BOX, r: ROOM)", "door(a: ROOM, b: ROOM)", "blocked(r: ROOM)", "free(r: ROOM)"],
  "derived": [{"signature": "free(r: ROOM)", "formula": "not blocked(r)"},
              {"signature": "blocked(r: ROOM)", "formula": "exists(b: BOX): box_in(b, r)"}],
  "actions": [{"signature": "go(from: ROOM, to: ROOM)",
     "preconditions": ["at(from)", "door(from, to)", "free(to)"], "effects": ["not at(from)", "at(to)"]}],
  "problem": {"name": "p", "objects": ["r1: ROOM", "r2: ROOM", "r3: ROOM", "r4: ROOM", "r5: ROOM", "bx: BOX"],
    "init": ["at(r1)", "box_in(bx, r2)", "door(r1, r2)", "door(r2, r3)", "door(r1, r4)", "door(r4, r5)", "door(r5, r3)"],
    "goal": ["at(r3)"]}}"#,
    );
    let rooms: Vec<&str> = plan.steps.iter().map(|s| s.args[1].as_str()).collect();
    assert_eq!(rooms, ["r4", "r5", "r3"], "{plan:?}");
}

/// A recursive derived predicate (`above`, the transitive closure of `on`) in the goal, and a
/// derived one (`covered`, through `above`) negated in preconditions: the goal needs the recursion
/// two levels deep.
#[test]
fn a_recursive_derived_predicate_in_the_goal_and_a_negated_one_in_preconditions() {
    let (m, plan) = solved(
        r#"{"domain": "tower", "types": ["BLOCK"],
  "predicates": ["on(x: BLOCK, y: BLOCK)", "ontable(x: BLOCK)", "holding(x: BLOCK)", "handempty()",
                 "above(x: BLOCK, y: BLOCK)", "covered(x: BLOCK)"],
  "derived": [{"signature": "above(x: BLOCK, y: BLOCK)", "formula": "or(on(x, y), exists(z: BLOCK): and(on(x, z), above(z, y)))"},
              {"signature": "covered(x: BLOCK)", "formula": "exists(y: BLOCK): above(y, x)"}],
  "actions": [
    {"signature": "pickup(x: BLOCK)", "preconditions": ["handempty", "ontable(x)", "not covered(x)"],
     "effects": ["holding(x)", "not ontable(x)", "not handempty"]},
    {"signature": "stack(x: BLOCK, y: BLOCK)", "preconditions": ["holding(x)", "not covered(y)", "not holding(y)", "x != y"],
     "effects": ["on(x, y)", "not holding(x)", "handempty"]},
    {"signature": "unstack(x: BLOCK, y: BLOCK)", "preconditions": ["handempty", "on(x, y)", "not covered(x)"],
     "effects": ["holding(x)", "not on(x, y)", "not handempty"]},
    {"signature": "putdown(x: BLOCK)", "preconditions": ["holding(x)"], "effects": ["ontable(x)", "not holding(x)", "handempty"]}],
  "problem": {"name": "p", "objects": ["a: BLOCK", "b: BLOCK", "c: BLOCK", "d: BLOCK"],
    "init": ["handempty", "ontable(a)", "ontable(b)", "ontable(d)", "on(c, a)"],
    "goal": ["above(a, d)", "on(a, b)", "on(b, c)"]}}"#,
    );
    // The plan validates (above); its last state is the tower c on d, b on c, a on b.
    let v = validate(&m, &plan);
    let last = v.trace.last().unwrap();
    for f in ["on(c, d)", "on(b, c)", "on(a, b)"] {
        assert!(last.contains(&f.to_string()), "{f}: {last:?}");
    }
    // `not covered(a)` is read through the recursive `above`: picking a up first (c is on it)
    // is refused at step 1 by the validator the planner is checked against.
    let mut wrong = plan.clone();
    wrong.steps.insert(
        0,
        pddl_forge::plan::PlanStep {
            action: "pickup".into(),
            args: vec!["a".into()],
        },
    );
    let v = validate(&m, &wrong);
    assert!(
        !v.valid && v.summary().contains("Step 1 (pickup a)"),
        "{}",
        v.summary()
    );
}

/// A derived predicate defined through its own negation is refused by the planner, naming it.
#[test]
fn the_planner_refuses_a_derived_predicate_through_its_own_negation() {
    let text = CARRY.replace(
        r#""formula": "not in_box(b)""#,
        r#""formula": "not stray(b)""#,
    );
    let m = read_model(&text).model.unwrap();
    match pddl_forge::plan::solve(&m, &Limits::standard(Duration::from_secs(20))).outcome {
        Outcome::Unsupported(why) => {
            assert!(why.contains("'stray'"), "{why}");
            assert!(why.contains("not stratified"), "{why}");
        }
        o => panic!("expected unsupported, got {o:?}"),
    }
}

/// The CARRY model (a derived goal `done` over a negated derived `stray`) through the built-in
/// planner: both balls packed before the move.
#[test]
fn builtin_planner_reaches_a_derived_goal() {
    let (_, plan) = solved(CARRY);
    let names: Vec<&str> = plan.steps.iter().map(|s| s.action.as_str()).collect();
    assert_eq!(names, ["pack", "pack", "move"], "{plan:?}");
}

#[test]
fn the_planner_never_names_its_hidden_goal_and_refuses_an_exploding_quantifier_first() {
    use pddl_forge::plan::solve;
    // A goal formula over a predicate no action adds: unreachable, said of the goal formula (the
    // search's hidden goal action and its fact are never named).
    let m = read_model(
        r#"{"domain": "d", "types": [], "predicates": ["p()", "q()"],
  "actions": [{"signature": "a", "preconditions": [], "effects": ["p()"]}],
  "problem": {"name": "x", "objects": [], "init": [], "goal": ["or(q(), and(p(), q()))"]}}"#,
    )
    .model
    .unwrap();
    assert!(!m.problem.goal_formulas.is_empty());
    let r = solve(&m, &Limits::standard(Duration::from_secs(20)));
    let msg = r.outcome.message();
    assert!(
        matches!(r.outcome, Outcome::Unsolvable(_)) && msg.contains("the goal is not reachable"),
        "{:?}",
        r.outcome
    );
    assert!(!msg.contains("__"), "{msg}");
    // Step 4 says it in the same words as `plan`: one rendering of the hidden goal.
    let dir = tempfile::tempdir().unwrap();
    let s = step4(
        &m,
        &Planner::Builtin,
        &Limits::standard(Duration::from_secs(20)),
        dir.path(),
    );
    assert_eq!(s.outcome.message(), msg);

    // A precondition quantifying over 5 variables of 40 objects: refused before it is expanded.
    let objects = objects_of_t(40);
    let json = format!(
        r#"{{"domain": "d", "types": ["T"], "predicates": ["p(x: T)", "done()"],
  "actions": [{{"signature": "finish", "preconditions":
    ["exists(a: T, b: T, c: T, d: T, e: T): and(p(a), p(b), p(c), p(d), p(e))"], "effects": ["done()"]}}],
  "problem": {{"name": "q", "objects": [{}], "init": ["p(o1)"], "goal": ["done()"]}}}}"#,
        objects
    );
    let m = read_model(&json).model.unwrap();
    let r = solve(&m, &Limits::standard(Duration::from_secs(60)));
    assert!(
        matches!(r.outcome, Outcome::Unsupported(_)),
        "refused, not expanded and searched: {:?}",
        r.outcome
    );
    assert!(r.outcome.message().contains("'finish'"), "{:?}", r.outcome);
}

/// An existential goal is bound by grounding, as Fast Downward's translator binds it (its variables
/// become the hidden goal action's parameters), not expanded into a disjunction over every
/// combination of objects: 3 variables over 200 objects (8e6 combinations, past the expansion
/// bound) are planned; the same quantifier read universally (`not exists`) is still expanded, and
/// refused for its size before anything is built.
#[test]
fn an_existential_goal_over_many_objects_is_bound_by_grounding() {
    use pddl_forge::plan::solve;
    let objects = objects_of_t(200);
    let json = |goal: &str| {
        format!(
            r#"{{"domain": "d", "types": ["T"], "predicates": ["link(x: T, y: T)", "lit(x: T)"],
  "actions": [{{"signature": "light(x: T)", "preconditions": [], "effects": ["lit(x)"]}}],
  "problem": {{"name": "q", "objects": [{objects}], "init": ["link(o1, o2)", "link(o2, o3)"],
    "goal": ["{goal}"]}}}}"#
        )
    };
    let (_, plan) = solved(&json(
        "exists(a: T, b: T, c: T): and(link(a, b), link(b, c), lit(c))",
    ));
    assert_eq!(plan.to_string().lines().next(), Some("(light o3)"));
    let m = read_model(&json(
        "not exists(a: T, b: T, c: T): and(link(a, b), link(b, c), not lit(a))",
    ))
    .model
    .unwrap();
    let r = solve(&m, &Limits::standard(Duration::from_secs(60)));
    assert!(
        matches!(&r.outcome, Outcome::Unsupported(why) if why.contains("the goal quantifies")),
        "{:?}",
        r.outcome
    );
}

/// pizza-overcooked (Fast Downward's translator fails on its domain) plans with the built-in
/// planner: p03's goal quantifies 8 variables over about 9e7 combinations of objects; p05's
/// `combine` has a `forall`/`imply` over 13 foods (more than 512 disjuncts), compiled into a hidden
/// rule. Step 4 validates the plan and says it has no reachability analysis for p05 (never a
/// finding from a task missing that rule).
#[test]
fn pizza_overcooked_p03_and_p05_plan_and_validate() {
    let dir = util::benchmarks_dir().join("pizza-overcooked");
    let src = |f: &str| Source::new(f.to_string(), util::read(&dir.join(f)));
    for p in ["p03.pddl", "p05.pddl"] {
        let m = import(&src("domain.pddl"), Some(&src(p))).unwrap().model;
        let out = tempfile::tempdir().unwrap();
        let r = step4(
            &m,
            &Planner::Builtin,
            &Limits::standard(Duration::from_secs(60)),
            out.path(),
        );
        let Outcome::Solved(plan) = &r.outcome else {
            panic!("{p}: expected solved, got {:?}", r.outcome);
        };
        let v = validate(&m, plan);
        assert!(v.valid, "{p}: {}", v.summary());
        let a = r.analysis.as_ref().expect("the analysis");
        if p == "p05.pddl" {
            assert!(
                a.verdict_text.contains("no reachability analysis")
                    && a.verdict_text.contains("'combine'")
                    && !a.verdict_text.contains("precondition-"),
                "{}",
                a.verdict_text
            );
        }
        assert!(
            a.unreachable_actions.is_empty(),
            "{p}: {:?}",
            a.unreachable_actions
        );
    }
}

/// A rule body's existential is bound by grounding too (its variables are the rule's free
/// variables), so the expansion bound does not count it: 3 variables over 200 objects plan.
#[test]
fn a_rule_bodys_existential_over_many_objects_is_not_refused() {
    let objects = objects_of_t(200);
    let (_, plan) = solved(&format!(
        r#"{{"domain": "d", "types": ["T"],
  "predicates": ["link(x: T, y: T)", "lit(x: T)", "far(x: T)"],
  "derived": [{{"signature": "far(x: T)",
    "formula": "exists(a: T, b: T, c: T): and(link(x, a), link(a, b), link(b, c), lit(c))"}}],
  "actions": [{{"signature": "light(x: T)", "preconditions": [], "effects": ["lit(x)"]}}],
  "problem": {{"name": "q", "objects": [{objects}], "init": ["link(o0, o1)", "link(o1, o2)", "link(o2, o3)"],
    "goal": ["far(o0)"]}}}}"#
    ));
    assert_eq!(plan.to_string().lines().next(), Some("(light o3)"));
}
