//! The built-in planner on JSON fixtures: plans are found and validate; unsolvable and relaxed
//! unreachable problems are proven so; negative preconditions, equality, cancel and timeout work.
#![allow(clippy::unwrap_used)]

use pddl_forge::model::{read_model, Literal, Model};
use pddl_forge::plan::{solve, validate, Limits, Outcome};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn fixture(name: &str) -> Model {
    let path = format!(
        "{}/tests/fixtures/plan/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let out = read_model(&text);
    assert!(out.is_clean(), "{path}: {:?}", out.diagnostics);
    out.model.unwrap()
}

fn lit(s: &str) -> Literal {
    pddl_forge::model::syntax::parse_literal(s).unwrap()
}

fn solved(model: &Model) -> pddl_forge::plan::Plan {
    let r = solve(model, &Limits::with_timeout(Duration::from_secs(20)));
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{}: expected a plan, got {:?}", model.domain, r.outcome)
    };
    let v = validate(model, plan);
    assert!(
        v.valid,
        "{}: invalid plan {plan}: {}",
        model.domain,
        v.summary()
    );
    assert_eq!(v.trace.len(), plan.steps.len() + 1);
    plan.clone()
}

#[test]
fn solves_the_fixtures_and_every_plan_validates() {
    for name in ["gripper", "logistics", "blocksworld"] {
        let m = fixture(name);
        let plan = solved(&m);
        assert!(!plan.steps.is_empty(), "{name}");
    }
}

#[test]
fn gripper_plan_is_reasonable_and_the_report_serializes() {
    let m = fixture("gripper");
    let r = solve(&m, &Limits::default());
    let plan = r.outcome.plan().expect("a plan").clone();
    // 4 balls, 2 grippers: the optimum is 11 steps; greedy search must stay in a sane range.
    assert!(plan.steps.len() >= 11 && plan.steps.len() <= 25, "{plan}");
    assert!(r.expanded > 0 && r.ground_actions > 0 && r.facts > 0);
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["status"], "solved");
    assert_eq!(json["planner"], "built-in");
    assert_eq!(
        json["plan"]["steps"][0]["action"],
        plan.steps[0].action.as_str()
    );
}

#[test]
fn trivial_goal_gives_the_empty_plan() {
    let mut m = fixture("gripper");
    m.problem.goal = vec![lit("at(ball1, rooma)")];
    assert!(solved(&m).steps.is_empty());
}

#[test]
fn relaxed_unreachable_goal_is_proven_unsolvable() {
    let mut m = fixture("gripper");
    // Nothing can ever put a ball into a room without the drop action.
    m.actions.retain(|a| a.name != "drop");
    let r = solve(&m, &Limits::default());
    match &r.outcome {
        Outcome::Unsolvable(why) => {
            assert!(
                why.contains("relaxed") && why.contains("at(ball1, roomb)"),
                "{why}"
            )
        }
        o => panic!("expected unsolvable, got {o:?}"),
    }
    assert_eq!(r.expanded, 0, "proven before any search");
    assert_eq!(serde_json::to_value(&r).unwrap()["status"], "unsolvable");
}

#[test]
fn exhausted_search_space_is_proven_unsolvable() {
    let mut m = fixture("gripper");
    // A ball that is picked can never be dropped where it was: the goal is relaxed-reachable (drop
    // adds at(ball, room)) but the robot has one gripper and must end holding two balls.
    m.problem.objects.retain(|o| o.name != "right");
    m.problem.init.retain(|l| l.to_string() != "free(right)");
    m.problem.goal = vec![lit("carry(ball1, left)"), lit("carry(ball2, left)")];
    let r = solve(&m, &Limits::default());
    match &r.outcome {
        Outcome::Unsolvable(why) => assert!(why.contains("exhausted"), "{why}"),
        o => panic!("expected unsolvable, got {o:?}"),
    }
    assert!(r.expanded > 1);
}

#[test]
fn negative_preconditions_and_equality_are_respected() {
    // A one-way door: `pass` needs the door open and NOT locked; `lock` needs it not already locked.
    let text = r#"{
      "domain": "doors", "types": ["ROOM", "DOOR"], "constants": [],
      "predicates": ["at(room: ROOM)", "connects(door: DOOR, a: ROOM, b: ROOM)", "locked(door: DOOR)", "visited(room: ROOM)"],
      "actions": [
        {"signature": "pass(door: DOOR, from: ROOM, to: ROOM)",
         "preconditions": ["at(from)", "connects(door, from, to)", "not locked(door)", "from != to"],
         "effects": ["not at(from)", "at(to)", "visited(to)"]},
        {"signature": "unlock(door: DOOR)", "preconditions": ["locked(door)", "visited(r2)"],
         "effects": ["not locked(door)"]},
        {"signature": "stay(room: ROOM, other: ROOM)", "preconditions": ["at(room)", "room == other"],
         "effects": ["visited(other)"]}
      ],
      "problem": {"name": "p", "objects": ["r1: ROOM", "r2: ROOM", "r3: ROOM", "d12: DOOR", "d23: DOOR"],
        "init": ["at(r1)", "connects(d12, r1, r2)", "connects(d23, r2, r3)", "connects(d12, r2, r1)", "locked(d23)"],
        "goal": ["at(r3)", "visited(r1)"]}
    }"#;
    let m = read_model(text).model.unwrap();
    let plan = solved(&m);
    let s = plan.to_string();
    assert!(s.contains("(unlock d23)"), "{s}");
    assert!(
        s.contains("(stay r1 r1)") || s.contains("(pass d12 r2 r1)"),
        "{s}"
    );
    let unlock = plan
        .steps
        .iter()
        .position(|p| p.action == "unlock")
        .unwrap();
    let through = plan
        .steps
        .iter()
        .position(|p| p.action == "pass" && p.args[0] == "d23")
        .unwrap();
    assert!(unlock < through, "{s}");
    // Without unlock, locked(d23) is static and true: the negative precondition folds the passage
    // through d23 away at grounding, so at(r3) is unreachable already in the relaxation.
    let mut locked = m.clone();
    locked.actions.retain(|a| a.name != "unlock");
    match solve(&locked, &Limits::default()).outcome {
        Outcome::Unsolvable(why) => assert!(why.contains("at(r3)"), "{why}"),
        o => panic!("expected unsolvable, got {o:?}"),
    }
    // With a fluent lock that only `lock` sets, the goal is relaxed-reachable (negative preconditions
    // are ignored in the relaxation) but the search must prove it unsolvable.
    let mut fluent = m.clone();
    fluent.actions.retain(|a| a.name != "unlock");
    fluent.actions.push(pddl_forge::model::Action {
        name: "lock".into(),
        params: vec![pddl_forge::model::Param::new("door", "DOOR")],
        description: None,
        preconditions: vec![lit("not locked(door)"), lit("at(r3)")],
        effects: vec![lit("locked(door)")],
        ..Default::default()
    });
    match solve(&fluent, &Limits::default()).outcome {
        Outcome::Unsolvable(why) => assert!(why.contains("exhausted"), "{why}"),
        o => panic!("expected unsolvable, got {o:?}"),
    }
}

#[test]
fn invalid_model_is_reported_as_unsupported() {
    let mut m = fixture("gripper");
    m.problem.init.push(lit("at(ball9, rooma)"));
    match solve(&m, &Limits::default()).outcome {
        Outcome::Unsupported(why) => assert!(
            why.contains("ball9") && why.contains("invalid model"),
            "{why}"
        ),
        o => panic!("expected unsupported, got {o:?}"),
    }
    let mut m = fixture("gripper");
    m.actions[0].effects.push(lit("from == to"));
    match solve(&m, &Limits::default()).outcome {
        Outcome::Unsupported(why) => assert!(why.contains("equality in an effect"), "{why}"),
        o => panic!("expected unsupported, got {o:?}"),
    }
}

/// A gripper problem too large to solve within a second: 3,000 balls (a plan of about 7,500 steps,
/// each evaluation of the heuristic over 3,000 goals). 400 balls were enough before the planner
/// learned gripper's disjunctive landmarks; it now solves those within the time limit below.
fn big_gripper() -> Model {
    let mut m = fixture("gripper");
    let n = 3000;
    for i in 5..=n {
        m.problem.objects.push(pddl_forge::model::ObjectDecl::new(
            format!("ball{i}"),
            "BALL",
        ));
        m.problem.init.push(lit(&format!("at(ball{i}, rooma)")));
        m.problem.goal.push(lit(&format!("at(ball{i}, roomb)")));
    }
    m
}

#[test]
fn timeout_stops_the_run() {
    let m = big_gripper();
    let t = Instant::now();
    let r = solve(&m, &Limits::with_timeout(Duration::from_millis(300)));
    assert!(
        matches!(&r.outcome, Outcome::TimeLimit(m) if m.contains("time")),
        "{:?}",
        r.outcome
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    assert_eq!(serde_json::to_value(&r).unwrap()["status"], "timeout");
}

#[test]
fn cancel_flag_stops_the_run() {
    let m = big_gripper();
    let cancel = Arc::new(AtomicBool::new(false));
    let c2 = cancel.clone();
    let stopper = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        c2.store(true, std::sync::atomic::Ordering::Relaxed);
    });
    let t = Instant::now();
    let limits = Limits {
        cancel: Some(cancel),
        ..Limits::default()
    };
    let r = solve(&m, &limits);
    stopper.join().unwrap();
    assert_eq!(r.outcome, Outcome::Cancelled);
    assert_eq!(serde_json::to_value(&r).unwrap()["status"], "cancelled");
    assert!(t.elapsed() < Duration::from_secs(5));
}

#[test]
fn memory_bound_stops_the_run() {
    let m = big_gripper();
    let limits = Limits {
        max_memory_bytes: Some(200_000),
        timeout: Some(Duration::from_secs(20)),
        ..Limits::default()
    };
    let r = solve(&m, &limits);
    assert!(
        matches!(&r.outcome, Outcome::MemoryLimit(m) if m.contains("memory")),
        "{:?}",
        r.outcome
    );
    assert_eq!(serde_json::to_value(&r).unwrap()["status"], "memory-limit");
}
