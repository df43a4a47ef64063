//! Reachability analysis on small broken domains: an action needing a predicate nobody produces, a
//! predicate present in init only with objects of the wrong type, unused actions with a plan, and the
//! "valid" verdict for a clean domain.
#![allow(clippy::unwrap_used)]

use pddl_forge::diagnostic::Code;
use pddl_forge::model::{read_model, syntax::parse_literal, Model};
use pddl_forge::plan::{analyze, parse_plan, solve, Limits, Verdict};

fn fixture(name: &str) -> Model {
    let path = format!(
        "{}/tests/fixtures/plan/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    read_model(&std::fs::read_to_string(path).unwrap())
        .model
        .unwrap()
}

fn codes(a: &pddl_forge::plan::Analysis, code: Code) -> Vec<String> {
    a.diagnostics
        .iter()
        .filter(|d| d.code == code)
        .map(|d| d.path.clone())
        .collect()
}

#[test]
fn a_clean_domain_with_a_full_plan_is_valid() {
    let m = fixture("gripper");
    let plan = solve(&m, &Limits::default())
        .outcome
        .plan()
        .unwrap()
        .clone();
    let a = analyze(&m, Some(&plan));
    assert_eq!(a.verdict, Verdict::Valid, "{:#?}", a.diagnostics);
    assert_eq!(a.involved_actions_rate, Some(1.0));
    assert!(a.unreachable_actions.is_empty() && a.unreachable_goals.is_empty());
    assert!(a.unused_actions.is_empty());
    assert!(a.diagnostics.is_empty(), "{:#?}", a.diagnostics);
    let json = serde_json::to_value(&a).unwrap();
    assert_eq!(json["verdict"], "valid");
    // Without a plan: reachable in the relaxation only.
    assert_eq!(analyze(&m, None).verdict, Verdict::RelaxedReachable);
}

#[test]
fn an_action_needing_a_never_produced_predicate() {
    let mut m = fixture("gripper");
    // pick now also needs the ball to be `light`, which nothing produces and init lacks.
    m.predicates
        .push(pddl_forge::model::syntax::parse_predicate_decl("light(ball: BALL)").unwrap());
    m.actions[1]
        .preconditions
        .push(parse_literal("light(ball)").unwrap());
    let a = analyze(&m, None);
    assert_eq!(
        a.unreachable_actions.len(),
        2,
        "{:#?}",
        a.unreachable_actions
    );
    let pick = &a.unreachable_actions[0];
    assert_eq!(pick.action, "pick");
    assert_eq!(pick.path, "/actions/1");
    assert_eq!(pick.reasons[0].kind, "never-produced");
    assert_eq!(pick.reasons[0].predicate.as_deref(), Some("light"));
    assert_eq!(pick.reasons[0].path, "/actions/1/preconditions/3");
    // drop needs carry, which only the unreachable pick produces.
    let drop = &a.unreachable_actions[1];
    assert_eq!(drop.action, "drop");
    assert_eq!(drop.reasons[0].kind, "produced-only-by-unreachable");
    assert!(
        drop.reasons[0].message.contains("pick"),
        "{}",
        drop.reasons[0].message
    );
    // The goals are unreachable, blocked by `at` (only drop produces it).
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    assert_eq!(a.unreachable_goals.len(), 4);
    assert_eq!(a.unreachable_goals[0].predicate, "at");
    assert_eq!(a.unreachable_goals[0].path, "/problem/goal/0");
    assert_eq!(a.never_produced, vec!["light"]);
    assert_eq!(
        codes(&a, Code::NeverProducedPredicate),
        vec!["/predicates/4"]
    );
    assert_eq!(
        codes(&a, Code::UnreachableAction),
        vec!["/actions/1", "/actions/2"]
    );
    let d = a
        .diagnostics
        .iter()
        .find(|d| d.code == Code::UnreachableAction)
        .unwrap();
    assert!(
        d.message.contains("'light'") && d.suggestion.contains("light"),
        "{d}"
    );
    assert_eq!(codes(&a, Code::UnreachableGoal).len(), 4);
}

#[test]
fn a_predicate_in_init_only_with_objects_of_the_wrong_type() {
    let text = r#"{
      "domain": "kitchen", "types": ["ROOM", "TOOL", "PERSON"], "constants": [],
      "predicates": ["at(who: PERSON, room: ROOM)", "in(tool: TOOL, room: ROOM)", "has(who: PERSON, tool: TOOL)", "cooked()"],
      "actions": [
        {"signature": "take(who: PERSON, tool: TOOL, room: ROOM)",
         "preconditions": ["at(who, room)", "in(tool, room)"],
         "effects": ["has(who, tool)", "not in(tool, room)"]},
        {"signature": "cook(who: PERSON, tool: TOOL)", "preconditions": ["has(who, tool)"], "effects": ["cooked()"]}
      ],
      "problem": {"name": "p", "objects": ["kitchen: ROOM", "pan: TOOL", "bob: PERSON"],
        "init": ["at(bob, kitchen)", "in(kitchen, kitchen)"], "goal": ["cooked()"]}
    }"#;
    let out = read_model(text);
    let m = out.model.unwrap();
    let a = analyze(&m, None);
    let take = a
        .unreachable_actions
        .iter()
        .find(|u| u.action == "take")
        .unwrap();
    let r = &take.reasons[0];
    assert_eq!(r.kind, "wrong-types-in-init", "{r:?}");
    assert!(
        r.message.contains("in(TOOL, ROOM)") && r.message.contains("in(ROOM, ROOM)"),
        "{}",
        r.message
    );
    assert_eq!(r.path, "/actions/0/preconditions/1");
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    assert_eq!(a.unreachable_goals[0].predicate, "cooked");
}

#[test]
fn unused_actions_with_a_plan() {
    let mut m = fixture("gripper");
    // A second way to move that the plan does not need, and a predicate nothing requires.
    let mut jump = m.actions[0].clone();
    jump.name = "jump".into();
    jump.effects.push(parse_literal("tired()").unwrap());
    m.actions.push(jump);
    m.predicates
        .push(pddl_forge::model::syntax::parse_predicate_decl("tired()").unwrap());
    let plan = parse_plan(
        "(pick ball1 rooma left)\n(pick ball2 rooma right)\n(move rooma roomb)\n(drop ball1 roomb left)\n(drop ball2 roomb right)\n(move roomb rooma)\n(pick ball3 rooma left)\n(pick ball4 rooma right)\n(move rooma roomb)\n(drop ball3 roomb left)\n(drop ball4 roomb right)",
    )
    .unwrap();
    let a = analyze(&m, Some(&plan));
    assert_eq!(a.verdict, Verdict::UnusedActions);
    assert_eq!(a.unused_actions, vec!["jump"]);
    assert_eq!(a.involved_actions_rate, Some(0.75));
    assert_eq!(codes(&a, Code::UnusedAction), vec!["/actions/3"]);
    assert_eq!(a.never_required, vec!["tired"]);
    // A broken plan gives the invalid-plan verdict.
    let bad = parse_plan("(move rooma roomb)").unwrap();
    let a = analyze(&m, Some(&bad));
    assert_eq!(a.verdict, Verdict::InvalidPlan);
    assert_eq!(codes(&a, Code::InvalidPlan), vec!["/problem/goal/0"]);
}

#[test]
fn contradictions_and_missing_objects_are_reasons() {
    let mut m = fixture("gripper");
    m.actions[0]
        .preconditions
        .push(parse_literal("not at_robby(from)").unwrap());
    m.actions[2].params[2].types = vec!["HAND".into()];
    let a = analyze(&m, None);
    let kinds: Vec<(&str, &str)> = a
        .unreachable_actions
        .iter()
        .flat_map(|u| {
            u.reasons
                .iter()
                .map(move |r| (u.action.as_str(), r.kind.as_str()))
        })
        .collect();
    assert!(kinds.contains(&("move", "contradiction")), "{kinds:?}");
    assert!(kinds.contains(&("drop", "no-objects")), "{kinds:?}");
}

#[test]
fn analysis_is_repeatable() {
    // Speed is measured by `cargo bench --bench core` (reachability group), not here.
    let m = fixture("logistics");
    for _ in 0..3 {
        let a = analyze(&m, None);
        assert_eq!(a.verdict, Verdict::RelaxedReachable);
    }
}

// ---- beyond STRIPS: the analysis on the normalised task, reported in the model's terms ----

use crate::util;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{step4, Analysis, Planner, Step4Report};
use std::time::Duration;

fn adl_benchmark(set: &str, problem: &str) -> Model {
    let dir = util::benchmarks_adl_dir();
    let src = |f: &str| Source::new(format!("{set}/{f}"), util::read(&dir.join(set).join(f)));
    import(&src("domain.pddl"), Some(&src(problem)))
        .unwrap()
        .model
}

fn run_step4(m: &Model, planner: &Planner) -> Step4Report {
    let dir = tempfile::tempdir().unwrap();
    step4(
        m,
        planner,
        &Limits::standard(Duration::from_secs(60)),
        dir.path(),
    )
}

/// No hidden name of the normalised task (the goal action, a derived rule's action) anywhere in
/// what the analysis says.
fn assert_no_hidden_names(a: &Analysis) {
    let text = serde_json::to_string(a).unwrap();
    assert!(
        !text.contains("__goal") && !text.contains("__rule"),
        "{text}"
    );
}

fn model(text: &str) -> Model {
    let out = read_model(text);
    assert!(out.model.is_some(), "{:?}", out.diagnostics);
    out.model.unwrap()
}

/// Rooms and balls; `{pick}` and `{extra}` are filled in by each test.
fn rooms(pick_pre: &str, extra_actions: &str, goal: &str, init_extra: &str) -> Model {
    model(&format!(
        r#"{{"domain": "rooms", "types": ["ROOM", "BALL"], "constants": [],
      "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "carry(b: BALL)", "heavy(b: BALL)",
                     "glued(b: BALL)", "polished(b: BALL)", "shipped()"],
      "actions": [
        {{"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
          "effects": ["not at_robby(from)", "at_robby(to)"]}},
        {{"signature": "pick(b: BALL, r: ROOM)", "preconditions": [{pick_pre}],
          "effects": ["carry(b)", "not at(b, r)"]}},
        {{"signature": "drop(b: BALL, r: ROOM)", "preconditions": ["carry(b)", "at_robby(r)"],
          "effects": ["at(b, r)", "not carry(b)"]}}{extra_actions}
      ],
      "problem": {{"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL", "b2: BALL"],
        "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"{init_extra}], "goal": [{goal}]}}}}"#
    ))
}

const PICK: &str = r#""at(b, r)", "at_robby(r)""#;

#[test]
fn adl_benchmarks_get_the_reachability_analysis_from_both_planners() {
    // briefcaseworld p01: one step moves the briefcase with its contents (a forall/when effect).
    let m = adl_benchmark("briefcaseworld", "p01.pddl");
    let r = run_step4(&m, &Planner::Builtin);
    let a = r.analysis.as_ref().unwrap();
    assert_eq!(a.verdict, Verdict::UnusedActions, "{}", a.verdict_text);
    assert_eq!(a.unused_actions, vec!["take-out", "put-in"]);
    assert!(a.unreachable_actions.is_empty() && a.unreachable_goals.is_empty());
    assert!(
        a.dead_conditional_effects.is_empty(),
        "{:#?}",
        a.dead_conditional_effects
    );
    assert!(a.reachable_facts > 0 && a.reachable_ground_actions > 0);
    assert!(
        !a.verdict_text.contains("does not cover"),
        "{}",
        a.verdict_text
    );
    assert_no_hidden_names(a);
    // Without a plan: the goal formula is reachable in the relaxation.
    let a = analyze(&m, None);
    assert_eq!(a.verdict, Verdict::RelaxedReachable, "{:#?}", a.diagnostics);
    for (set, verdict) in [
        ("miconic-simpleadl", Verdict::Valid),
        ("fridge", Verdict::Valid),
    ] {
        let m = adl_benchmark(set, "p01.pddl");
        let a = run_step4(&m, &Planner::Builtin).analysis.unwrap();
        assert_eq!(a.verdict, verdict, "{set}: {}", a.verdict_text);
        assert!(
            a.unreachable_actions.is_empty() && a.unreachable_goals.is_empty(),
            "{set}"
        );
        assert!(
            a.dead_conditional_effects.is_empty(),
            "{set}: {:#?}",
            a.dead_conditional_effects
        );
        assert_no_hidden_names(&a);
        // Fast Downward's plan gets the same analysis.
        let fd = run_step4(&m, &Planner::FastDownward(util::fast_downward()));
        let b = fd.analysis.unwrap();
        assert!(
            matches!(b.verdict, Verdict::Valid | Verdict::UnusedActions),
            "{set}: {}",
            b.verdict_text
        );
        assert_eq!(b.reachable_facts, a.reachable_facts, "{set}");
        assert_eq!(
            b.reachable_ground_actions, a.reachable_ground_actions,
            "{set}"
        );
    }
}

#[test]
fn derived_predicates_count_as_produced_when_a_rule_body_is_reachable() {
    // psr-middle: without a plan the analysis finds every goal reachable (rules as relaxed
    // actions); the built-in planner's plan and Fast Downward's each get the plan's verdict.
    let m = adl_benchmark("psr-middle", "p01.pddl");
    let a = pddl_forge::plan::analyze(&m, None);
    assert_eq!(a.verdict, Verdict::RelaxedReachable, "{}", a.verdict_text);
    assert!(a.unreachable_goals.is_empty() && a.never_produced.is_empty());
    assert_no_hidden_names(&a);
    let r = run_step4(&m, &Planner::Builtin);
    assert!(
        matches!(r.outcome, pddl_forge::plan::Outcome::Solved(_)),
        "{:?}",
        r.outcome
    );
    let a = r.analysis.as_ref().unwrap();
    assert!(
        matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
        "{}",
        a.verdict_text
    );
    assert!(a.unreachable_goals.is_empty() && a.never_produced.is_empty());
    assert_no_hidden_names(a);
    let r = run_step4(&m, &Planner::FastDownward(util::fast_downward()));
    let a = r.analysis.as_ref().unwrap();
    assert!(
        matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
        "{}",
        a.verdict_text
    );
    assert!(a.reachable_facts > 0);
    // A rule whose body needs a never-produced predicate: the derived predicate is never true and
    // the action needing it is unreachable, blamed on the rule.
    let mut m = rooms(
        PICK,
        r#", {"signature": "ship(b: BALL)", "preconditions": ["ready(b)"], "effects": ["shipped()"]}"#,
        r#""shipped()""#,
        "",
    );
    let text = pddl_forge::model::to_json_string(&m)
        .replace(
            "\"predicates\": [",
            "\"predicates\": [\"ready(b: BALL)\", ",
        )
        .replace(
            "\"actions\": [",
            "\"derived\": [{\"signature\": \"ready(b: BALL)\", \"formula\": \"and(carry(b), polished(b))\"}], \"actions\": [",
        );
    m = model(&text);
    let a = analyze(&m, None);
    let ship = a
        .unreachable_actions
        .iter()
        .find(|u| u.action == "ship")
        .unwrap();
    assert_eq!(
        ship.reasons[0].kind, "produced-only-by-unreachable",
        "{ship:#?}"
    );
    assert!(
        ship.reasons[0]
            .message
            .contains("the rule of derived predicate 'ready'"),
        "{}",
        ship.reasons[0].message
    );
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    assert_no_hidden_names(&a);
}

#[test]
fn a_quantified_precondition_on_a_never_produced_predicate() {
    for (pre, path) in [
        ("forall(x: BALL): polished(x)", "/actions/3/preconditions/1"),
        (
            "exists(x: BALL): and(carry(x), polished(x))",
            "/actions/3/preconditions/1",
        ),
    ] {
        let m = rooms(
            PICK,
            &format!(
                r#", {{"signature": "ship(r: ROOM)", "preconditions": ["at_robby(r)", "{pre}"], "effects": ["shipped()"]}}"#
            ),
            r#""shipped()""#,
            "",
        );
        let a = analyze(&m, None);
        assert_eq!(
            a.unreachable_actions.len(),
            1,
            "{pre}: {:#?}",
            a.unreachable_actions
        );
        let ship = &a.unreachable_actions[0];
        assert_eq!(
            (ship.action.as_str(), ship.path.as_str()),
            ("ship", "/actions/3")
        );
        let r = &ship.reasons[0];
        assert_eq!(r.kind, "never-produced", "{pre}: {r:#?}");
        assert_eq!(r.path, path, "{pre}");
        assert_eq!(r.predicate.as_deref(), Some("polished"));
        assert!(
            r.message.contains(&format!("'{pre}' can never hold"))
                && r.message.contains("'polished(x)'"),
            "{}",
            r.message
        );
        // The goal needs what only the unreachable action produces.
        assert_eq!(a.verdict, Verdict::GoalUnreachable);
        assert_eq!(a.unreachable_goals[0].path, "/problem/goal/0");
        assert!(
            a.unreachable_goals[0]
                .reason
                .contains("unreachable action 'ship'"),
            "{}",
            a.unreachable_goals[0].reason
        );
        // heavy and glued are declared and unused here: never produced either.
        assert_eq!(a.never_produced, vec!["heavy", "glued", "polished"]);
        assert!(codes(&a, Code::NeverProducedPredicate).contains(&"/predicates/5".to_string()));
        assert_eq!(codes(&a, Code::UnreachableAction), vec!["/actions/3"]);
        assert_no_hidden_names(&a);
    }
}

#[test]
fn a_conditional_effect_whose_condition_never_holds() {
    // move carries glued balls along, but nothing glues a ball: the `when` never fires, so its add
    // does not count as produced, and the goal (which only it produces) is unreachable.
    let m = model(
        r#"{"domain": "glue", "types": ["ROOM", "BALL"], "constants": [],
      "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "glued(b: BALL)"],
      "actions": [
        {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
         "effects": ["not at_robby(from)", "at_robby(to)",
                     "forall(b: BALL): when(and(glued(b), at(b, from))): and(at(b, to), not at(b, from))"]}
      ],
      "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL"],
        "init": ["at_robby(rooma)", "at(b1, rooma)"], "goal": ["at(b1, roomb)"]}}"#,
    );
    let a = analyze(&m, None);
    assert!(
        a.unreachable_actions.is_empty(),
        "{:#?}",
        a.unreachable_actions
    );
    assert_eq!(
        a.dead_conditional_effects.len(),
        1,
        "{:#?}",
        a.dead_conditional_effects
    );
    let d = &a.dead_conditional_effects[0];
    assert_eq!(
        (d.action.as_str(), d.path.as_str()),
        ("move", "/actions/0/effects/2")
    );
    assert_eq!(d.condition, "and(glued(b), at(b, from))");
    assert!(
        d.reason.contains("'glued(b)'") && d.reason.contains("no action produces"),
        "{}",
        d.reason
    );
    assert_eq!(
        codes(&a, Code::DeadConditionalEffect),
        vec!["/actions/0/effects/2"]
    );
    let diag = a
        .diagnostics
        .iter()
        .find(|x| x.code == Code::DeadConditionalEffect)
        .unwrap();
    assert_eq!(diag.severity, pddl_forge::diagnostic::Severity::Warning);
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    let g = &a.unreachable_goals[0];
    assert_eq!(
        (g.goal.as_str(), g.path.as_str()),
        ("at(b1, roomb)", "/problem/goal/0")
    );
    assert!(g.reason.contains("never fire"), "{}", g.reason);
    // With the ball glued in the initial state the effect fires and the goal is reachable.
    let mut glued = m.clone();
    glued.problem.init.push(parse_literal("glued(b1)").unwrap());
    let a = analyze(&glued, None);
    assert!(
        a.dead_conditional_effects.is_empty(),
        "{:#?}",
        a.dead_conditional_effects
    );
    assert_eq!(a.verdict, Verdict::RelaxedReachable, "{:#?}", a.diagnostics);
}

#[test]
fn a_disjunctive_goal_with_one_reachable_disjunct_is_reachable() {
    let m = rooms(PICK, "", r#""or(at(b1, roomb), glued(b1))""#, "");
    let a = analyze(&m, None);
    assert_eq!(a.verdict, Verdict::RelaxedReachable, "{:#?}", a.diagnostics);
    assert!(a.unreachable_goals.is_empty());
    // Neither disjunct reachable: the goal entry is reported with both parts.
    let m = rooms(PICK, "", r#""or(polished(b1), glued(b1))""#, "");
    let a = analyze(&m, None);
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    let g = &a.unreachable_goals[0];
    assert_eq!(g.path, "/problem/goal/0");
    assert_eq!(g.goal, "or(polished(b1), glued(b1))");
    assert!(
        g.reason.contains("'polished(b1)'") && g.reason.contains("'glued(b1)'"),
        "{}",
        g.reason
    );
    assert_no_hidden_names(&a);
    // The built-in planner's step 4 solves the reachable one and names no hidden action.
    let m = rooms(PICK, "", r#""or(at(b1, roomb), glued(b1))""#, "");
    let r = run_step4(&m, &Planner::Builtin);
    assert!(r.outcome.plan().is_some(), "{:?}", r.outcome);
    let a = r.analysis.unwrap();
    assert!(
        matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
        "{}",
        a.verdict_text
    );
    assert_no_hidden_names(&a);
}

#[test]
fn an_unreachable_goal_inside_forall_names_the_instance() {
    // A heavy ball cannot be picked (a static negated precondition), so `forall` fails for it.
    let m = rooms(
        r#""at(b, r)", "at_robby(r)", "not heavy(b)""#,
        "",
        r#""at(b1, rooma)", "forall(b: BALL): at(b, roomb)""#,
        r#", "heavy(b2)""#,
    );
    let a = analyze(&m, None);
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    assert_eq!(a.unreachable_goals.len(), 1, "{:#?}", a.unreachable_goals);
    let g = &a.unreachable_goals[0];
    // The formula follows the one goal literal.
    assert_eq!(g.path, "/problem/goal/1");
    assert_eq!(g.goal, "forall(b: BALL): at(b, roomb)");
    assert_eq!(g.predicate, "at");
    assert!(g.reason.contains("at(b2, roomb)"), "{}", g.reason);
    assert!(!g.reason.contains("at(b1, roomb)"), "{}", g.reason);
    assert_eq!(codes(&a, Code::UnreachableGoal), vec!["/problem/goal/1"]);
    assert_no_hidden_names(&a);
    // Step 4 with the built-in planner: proven unsolvable, said without the hidden goal action.
    let r = run_step4(&m, &Planner::Builtin);
    assert!(
        !r.outcome.message().contains("__goal"),
        "{}",
        r.outcome.message()
    );
    let a = r.analysis.unwrap();
    assert_eq!(a.verdict, Verdict::GoalUnreachable);
    assert_eq!(a.unreachable_goals[0].path, "/problem/goal/1");
}

#[test]
fn a_disjunctive_precondition_is_unreachable_only_when_every_variant_is() {
    // pick splits into two variants: one needs a glued ball (never), the other a carried one
    // (reachable only through pick itself, so never either) — unreachable, both parts named;
    // with at(b, r) as a disjunct, one variant is reachable.
    let m = rooms(
        r#""at_robby(r)", "or(glued(b), polished(b))""#,
        "",
        r#""at(b1, roomb)""#,
        "",
    );
    let a = analyze(&m, None);
    let pick = a
        .unreachable_actions
        .iter()
        .find(|u| u.action == "pick")
        .unwrap();
    assert_eq!(pick.reasons.len(), 1, "{pick:#?}");
    assert_eq!(pick.reasons[0].path, "/actions/1/preconditions/1");
    assert!(
        pick.reasons[0].message.contains("'glued(b)'")
            && pick.reasons[0].message.contains("'polished(b)'"),
        "{}",
        pick.reasons[0].message
    );
    let m = rooms(
        r#""at_robby(r)", "or(glued(b), at(b, r))""#,
        "",
        r#""at(b1, roomb)""#,
        "",
    );
    let a = analyze(&m, None);
    assert!(
        a.unreachable_actions.is_empty(),
        "{:#?}",
        a.unreachable_actions
    );
    assert_eq!(a.verdict, Verdict::RelaxedReachable);
}

#[test]
fn unreachable_schemas_beyond_strips_agree_with_the_translator() {
    // Fast Downward's translator drops the action schemas it finds unreachable (with quantifiers,
    // conditional effects and axioms); the analysis of the normalised task must name the same ones.
    let fd = util::fast_downward();
    // Each benchmark (none has an unreachable schema) and a model where `ship` needs an
    // existential over a predicate nothing produces, so the comparison is not only of empty lists.
    let broken = read_model(BROKEN_SHIP).model.unwrap();
    let mut cases: Vec<(String, Model)> = [
        "briefcaseworld",
        "miconic-simpleadl",
        "fridge",
        "nurikabe-sat18",
        "caldera-sat18",
        "spider-sat18",
        "data-network-sat18",
        "psr-middle",
    ]
    .iter()
    .map(|set| (set.to_string(), adl_benchmark(set, "p01.pddl")))
    .collect();
    cases.push(("broken-ship".into(), broken));
    for (set, m) in cases {
        let a = analyze(&m, None);
        let ours: Vec<String> = a
            .unreachable_actions
            .iter()
            .map(|u| u.action.to_lowercase())
            .collect();
        // The compiled model, which the translator reads for every set (it rejects the original
        // fridge domain's typed list).
        let tmp = tempfile::tempdir().unwrap();
        let (d, p) = (
            tmp.path().join("domain.pddl"),
            tmp.path().join("problem.pddl"),
        );
        std::fs::write(&d, pddl_forge::pddl::compile_domain(&m)).unwrap();
        std::fs::write(&p, pddl_forge::pddl::compile_problem(&m)).unwrap();
        let t = pddl_forge::plan::fast_downward::unreachable_actions(
            &fd,
            &d,
            &p,
            &Limits::with_timeout(Duration::from_secs(120)),
        )
        .unwrap_or_else(|e| panic!("{set}: {e}"));
        assert_eq!(ours, t.unreachable, "{set}");
        if set == "broken-ship" {
            assert_eq!(ours, vec!["ship"], "the translator and we both drop it");
        }
        assert_ne!(
            a.verdict,
            Verdict::InvalidModel,
            "{set}: {}",
            a.verdict_text
        );
    }
}

/// Two rooms and balls: `ship` needs `exists(r): and(at(b, r), sealed(b))`, and nothing produces
/// `sealed`.
const BROKEN_SHIP: &str = r#"{"domain": "carry", "types": ["ROOM", "BALL"],
  "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "in_box(b: BALL)", "sealed(b: BALL)", "shipped(b: BALL)"],
  "actions": [
    {"signature": "pack(b: BALL, r: ROOM)", "preconditions": ["at_robby(r)", "at(b, r)"], "effects": ["in_box(b)"]},
    {"signature": "ship(b: BALL)", "preconditions": ["exists(r: ROOM): and(at(b, r), sealed(b))"], "effects": ["shipped(b)"]},
    {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)", "from != to"],
     "effects": ["not at_robby(from)", "at_robby(to)",
                 "forall(b: BALL): when(and(in_box(b), at(b, from))): and(not at(b, from), at(b, to))"]}],
  "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL", "b2: BALL"],
    "init": ["at_robby(rooma)", "at(b1, rooma)", "at(b2, rooma)"], "goal": ["at(b1, roomb)"]}}"#;
