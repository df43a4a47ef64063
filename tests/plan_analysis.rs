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
