//! The step-4 subcommands as a user runs them: `plan` (both planners), `analyze`, `validate`.
#![allow(clippy::unwrap_used)]

use crate::util;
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
/// Runs `pddl-forge ARGS`, asserts its exit code (showing both streams when it differs) and returns
/// its stdout and stderr.
fn run_text(args: &[&str], code: i32) -> (String, String) {
    let o = forge(args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert_eq!(
        o.status.code(),
        Some(code),
        "pddl-forge {}\nstdout: {stdout}\nstderr: {stderr}",
        args.join(" ")
    );
    (stdout, stderr)
}

/// Runs `pddl-forge ARGS --format json`, asserts its exit code and returns the JSON it printed.
fn run_json(args: &[&str], code: i32) -> serde_json::Value {
    let args = [args, &["--format", "json"]].concat();
    let (stdout, _) = run_text(&args, code);
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn plan_with_both_planners_and_validate_their_plans() {
    let (d, p) = (
        s(&util::bench("logistics/domain.pddl")),
        s(&util::bench("logistics/p01.pddl")),
    );
    let dir = tempfile::tempdir().unwrap();
    for planner in ["builtin", "fast-downward"] {
        let v = run_json(
            &["plan", &d, &p, "--planner", planner, "--timeout", "60"],
            0,
        );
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
        run_text(&["validate", &d, &p, &s(&plan_file)], 0);
        // Each planner's plan is validated before it is printed, and the summary says so.
        let (_, stderr) = run_text(
            &["plan", &d, &p, "--planner", planner, "--timeout", "60"],
            0,
        );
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
    let v = run_json(&["plan", &s(&m)], 1);
    assert_eq!(v["status"], "unsolvable");
    assert_eq!(v["validated"], false);
    let bad = dir.path().join("bad.pddl");
    std::fs::write(&bad, "(define (problem").unwrap();
    let (_, stderr) = run_text(
        &["plan", &s(&util::bench("gripper/domain.pddl")), &s(&bad)],
        2,
    );
    assert!(stderr.contains("bad.pddl:1:"), "{stderr}");
    // The 50x50 visit-all problem cannot even be grounded in a millisecond.
    run_text(
        &[
            "plan",
            &s(&util::bench("visitall/domain.pddl")),
            &s(&util::bench("visitall/p06.pddl")),
            "--timeout",
            "0.001",
        ],
        1,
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
    let v = run_json(&["analyze", &s(&m)], 0);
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
    let (out, _) = run_text(&["analyze", &s(&m)], 0);
    assert!(
        out.contains("unreachable actions:") && out.contains("shine"),
        "{out}"
    );
}

#[test]
fn analyze_and_plan_print_the_typed_limit_word() {
    // The grounding cannot finish in half a second.
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = util::blowup_task(dir.path());
    let (d, p) = (s(&d), s(&p));
    let v = run_json(&["analyze", &d, &p, "--timeout", "0.5"], 1);
    assert_eq!(v["planner"]["status"], "timeout");
    assert_eq!(v["analysis_stopped"], "timeout");
    assert_eq!(v["plan"], serde_json::json!([]));
    let (out, _) = run_text(&["analyze", &d, &p, "--timeout", "0.5"], 1);
    assert!(out.contains("the analysis stopped (timeout"), "{out}");
    let v = run_json(&["plan", &d, &p, "--timeout", "0.5"], 1);
    assert_eq!(v["status"], "timeout");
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
        let v = run_json(
            &["analyze", &d, &p, "--planner", planner, "--timeout", "60"],
            0,
        );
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
    let (out, _) = run_text(&["analyze", &s(&m)], 1);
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
