//! The step-4 subcommands as a user runs them: `plan` (both planners), `analyze`, `validate`.
#![allow(clippy::unwrap_used)]

mod util;

use std::path::Path;
use std::process::{Command, Output};

fn forge(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .env("FAST_DOWNWARD", util::fast_downward())
        .output()
        .unwrap()
}
fn s(p: &Path) -> String {
    p.display().to_string()
}
fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn plan_with_both_planners_and_validate_their_plans() {
    let (d, p) = (
        s(&util::bench("logistics/domain.pddl")),
        s(&util::bench("logistics/p01.pddl")),
    );
    let dir = tempfile::tempdir().unwrap();
    for planner in ["builtin", "fast-downward"] {
        let o = forge(&[
            "plan",
            &d,
            &p,
            "--planner",
            planner,
            "--format",
            "json",
            "--timeout",
            "60",
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{planner}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v = json(&o);
        assert_eq!(v["status"], "solved");
        assert_eq!(v["validated"], true, "{planner}");
        assert!(v["seconds"].as_f64().unwrap() >= 0.0);
        let steps: Vec<String> = v["plan"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect();
        assert!(
            !steps.is_empty() && steps.iter().all(|l| l.starts_with('(')),
            "{steps:?}"
        );
        let plan_file = dir.path().join(format!("{planner}.plan"));
        std::fs::write(&plan_file, steps.join("\n")).unwrap();
        let o = forge(&["validate", &d, &p, &s(&plan_file)]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{planner}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
        // Each planner's plan is validated before it is printed, and the summary says so.
        let o = forge(&["plan", &d, &p, "--planner", planner, "--timeout", "60"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{planner}: {stderr}");
        assert!(
            stderr.contains("solved in") && stderr.contains("; the plan validates on the model"),
            "{planner}: {stderr}"
        );
    }
}

#[test]
fn plan_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    // Unsolvable: a ball cannot be carried and lie in room B at once (pick deletes `at`).
    let model = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json"),
    )
    .unwrap()
    .replace(
        "\"goal\": [\"at(ball1, roomb)\"",
        "\"goal\": [\"carry(ball1, left)\", \"at(ball1, roomb)\"",
    );
    let m = dir.path().join("both.json");
    std::fs::write(&m, model).unwrap();
    let o = forge(&["plan", &s(&m), "--format", "json"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(json(&o)["status"], "unsolvable");
    assert_eq!(json(&o)["validated"], false);
    let bad = dir.path().join("bad.pddl");
    std::fs::write(&bad, "(define (problem").unwrap();
    let o = forge(&["plan", &s(&util::bench("gripper/domain.pddl")), &s(&bad)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bad.pddl:1:"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The 50x50 visit-all problem cannot even be grounded in a millisecond.
    let o = forge(&[
        "plan",
        &s(&util::bench("visitall/domain.pddl")),
        &s(&util::bench("visitall/p06.pddl")),
        "--timeout",
        "0.001",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn analyze_reports_unreachable_and_unused_actions() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json"),
    )
    .unwrap();
    // An extra action needing a predicate that nothing produces and init lacks.
    let text = text.replace(
        "\"predicates\": [",
        "\"predicates\": [\"polished(ball: BALL)\", \"shiny(ball: BALL)\", ",
    );
    let text = text.replace(
        "\"actions\": [",
        "\"actions\": [{\"signature\": \"shine(ball: BALL)\", \"preconditions\": [\"polished(ball)\"], \"effects\": [\"shiny(ball)\"]}, ",
    );
    let m = dir.path().join("extra.json");
    std::fs::write(&m, text).unwrap();
    let o = forge(&["analyze", &s(&m), "--format", "json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = json(&o);
    for key in [
        "verdict",
        "plan",
        "unreachable_actions",
        "unreachable_goals",
        "unused_actions",
        "involved_actions_rate",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["unreachable_actions"][0]["action"], "shine");
    assert!(v["unreachable_actions"][0]["reasons"][0]["message"]
        .as_str()
        .unwrap()
        .contains("polished"));
    assert_eq!(v["unused_actions"], serde_json::json!(["shine"]));
    assert!((v["involved_actions_rate"].as_f64().unwrap() - 0.75).abs() < 1e-9);
    let o = forge(&["analyze", &s(&m)]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("unreachable actions:") && out.contains("shine"),
        "{out}"
    );
}

#[test]
fn analyze_and_plan_print_the_typed_limit_word() {
    // One action with five parameters over 20 objects (3.2e6 instances: under the memory bound, so
    // not refused before grounding): the grounding cannot finish in half a second.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("domain.pddl");
    let p = dir.path().join("problem.pddl");
    std::fs::write(
        &d,
        "(define (domain blowup) (:requirements :strips :typing) (:types thing)
  (:predicates (ready) (done ?a - thing))
  (:action six :parameters (?a ?b ?c ?d ?e - thing) :precondition (ready) :effect (done ?a)))",
    )
    .unwrap();
    let objects: Vec<String> = (1..=20).map(|i| format!("o{i}")).collect();
    std::fs::write(
        &p,
        format!(
            "(define (problem p) (:domain blowup) (:objects {} - thing) (:init (ready)) (:goal (done o1)))",
            objects.join(" ")
        ),
    )
    .unwrap();
    let o = forge(&[
        "analyze",
        &s(&d),
        &s(&p),
        "--timeout",
        "0.5",
        "--format",
        "json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = json(&o);
    assert_eq!(v["planner"]["status"], "timeout");
    assert_eq!(v["analysis_stopped"], "timeout");
    assert_eq!(v["plan"], serde_json::json!([]));
    let o = forge(&["analyze", &s(&d), &s(&p), "--timeout", "0.5"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("the analysis stopped (timeout"), "{out}");
    let o = forge(&[
        "plan",
        &s(&d),
        &s(&p),
        "--timeout",
        "0.5",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(json(&o)["status"], "timeout");
}

#[test]
fn analyze_explains_models_beyond_strips_with_both_planners() {
    let adl = |set: &str, f: &str| s(&util::benchmarks_adl_dir().join(set).join(f));
    // briefcaseworld p01 (forall/when effects): the analysis runs, with the plan's findings.
    let (d, p) = (
        adl("briefcaseworld", "domain.pddl"),
        adl("briefcaseworld", "p01.pddl"),
    );
    for planner in ["builtin", "fast-downward"] {
        let o = forge(&[
            "analyze",
            &d,
            &p,
            "--planner",
            planner,
            "--format",
            "json",
            "--timeout",
            "60",
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{planner}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v = json(&o);
        assert_eq!(v["verdict"], "unused-actions", "{planner}: {v}");
        assert!(v["reachable_facts"].as_u64().unwrap() > 0, "{planner}");
        assert_eq!(v["unreachable_goals"], serde_json::json!([]));
        assert_eq!(v["dead_conditional_effects"], serde_json::json!([]));
        let text = v.to_string();
        assert!(
            !text.contains("does not cover") && !text.contains("__goal"),
            "{text}"
        );
    }
    // A broken model: a conditional effect that never fires, so its goal is unreachable.
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("glue.json");
    std::fs::write(
        &m,
        r#"{"domain": "glue", "types": ["ROOM", "BALL"], "constants": [],
      "predicates": ["at_robby(r: ROOM)", "at(b: BALL, r: ROOM)", "glued(b: BALL)"],
      "actions": [
        {"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
         "effects": ["not at_robby(from)", "at_robby(to)",
                     "forall(b: BALL): when(glued(b)): and(at(b, to), not at(b, from))"]}
      ],
      "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL"],
        "init": ["at_robby(rooma)", "at(b1, rooma)"], "goal": ["forall(b: BALL): at(b, roomb)"]}}"#,
    )
    .unwrap();
    let o = forge(&["analyze", &s(&m)]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("verdict: the goal is unreachable"), "{out}");
    assert!(
        out.contains("conditional effects that never fire:")
            && out.contains("/actions/0/effects/2"),
        "{out}"
    );
    assert!(
        out.contains("unreachable goals:")
            && out.contains("forall(b: BALL): at(b, roomb) (/problem/goal/0)"),
        "{out}"
    );
    assert!(!out.contains("__goal"), "{out}");
}
