//! `pddl-forge test`: a suite manifest in the VS Code PDDL extension's format, with `expect`,
//! `plan` and `failsAt`, run on real gripper PDDL: every expectation kind passes and fails where it
//! should, a limit is unknown (never a pass), and a bad manifest is refused naming the field.

use crate::util;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn forge(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A directory with gripper's domain and p01, a plan the planner finds for it, and an unsolvable
/// problem (both grippers must hold ball1).
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(util::bench("gripper/domain.pddl"), d.join("domain.pddl")).unwrap();
    std::fs::copy(util::bench("gripper/p01.pddl"), d.join("p01.pddl")).unwrap();
    let p01 = std::fs::read_to_string(d.join("p01.pddl")).unwrap();
    let goal = p01.find("(:goal").unwrap();
    let unsolvable = format!(
        "{}(:goal (and (carry ball1 left) (carry ball1 right))))",
        &p01[..goal]
    );
    std::fs::write(d.join("both-grippers.pddl"), unsolvable).unwrap();
    let (code, plan, err) = forge(&[
        "plan",
        d.join("domain.pddl").to_str().unwrap(),
        d.join("p01.pddl").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(d.join("good.plan"), &plan).unwrap();
    // The first step drops a ball no gripper holds.
    std::fs::write(
        d.join("drop-first.plan"),
        format!("(drop ball1 rooma left)\n{plan}"),
    )
    .unwrap();
    // Every step but the last: each applies, one goal stays false.
    let steps: Vec<&str> = plan.lines().filter(|l| l.starts_with('(')).collect();
    std::fs::write(d.join("short.plan"), steps[..steps.len() - 1].join("\n")).unwrap();
    dir
}

fn suite(dir: &Path, cases: Value) -> String {
    let manifest = serde_json::json!({
        "defaultDomain": "domain.pddl",
        "defaultProblem": "p01.pddl",
        "defaultOptions": "",
        "cases": cases,
    });
    let path = dir.join("suite.ptest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest).unwrap()).unwrap();
    path.display().to_string()
}

fn run_json(args: &[&str]) -> (i32, Value) {
    let mut all = args.to_vec();
    all.extend(["--format", "json"]);
    let (code, out, err) = forge(&all);
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    (code, v)
}

#[test]
fn every_expectation_passes_where_it_holds() {
    let dir = workspace();
    let s = suite(
        dir.path(),
        serde_json::json!([
            {"label": "solvable", "expect": "solvable"},
            {"label": "default is solvable", "description": "no expect, no plans"},
            {"label": "unsolvable", "problem": "both-grippers.pddl", "expect": "unsolvable"},
            {"label": "valid", "expect": "valid", "plan": "good.plan"},
            {"label": "invalid at 1", "expect": "invalid", "plan": "drop-first.plan", "failsAt": 1},
            {"label": "invalid goal", "expect": "invalid", "plan": "short.plan"},
            {"label": "expected plans", "expectedPlans": ["good.plan"]},
        ]),
    );
    let (code, v) = run_json(&["test", &s]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(
        (
            v["passed"].as_u64(),
            v["failed"].as_u64(),
            v["unknown"].as_u64()
        ),
        (Some(7), Some(0), Some(0)),
        "{v:#}"
    );
    let cases = v["cases"].as_array().unwrap();
    let labels: Vec<&str> = cases.iter().map(|c| c["label"].as_str().unwrap()).collect();
    assert_eq!(labels[0], "solvable", "the manifest's order");
    assert_eq!(labels[6], "expected plans");
    // The plan found is evidence, and it is a real plan: it validates on its own.
    let plan: Vec<&str> = cases[0]["evidence"]["plan"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(plan.len() >= 7, "{plan:?}");
    let found = dir.path().join("found.plan");
    std::fs::write(&found, plan.join("\n")).unwrap();
    let (code, _, err) = forge(&[
        "validate",
        dir.path().join("domain.pddl").to_str().unwrap(),
        dir.path().join("p01.pddl").to_str().unwrap(),
        found.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(cases[4]["evidence"]["failing_step"], 1);
    assert_eq!(
        cases[4]["evidence"]["failing_action"],
        "(drop ball1 rooma left)"
    );
    assert!(cases[4]["evidence"]["failing_literal"]
        .as_str()
        .unwrap()
        .contains("carry"));
    let left = cases[5]["evidence"]["goals_left_false"].as_array().unwrap();
    assert_eq!(left.len(), 1, "{:#}", cases[5]);
    assert!(cases[2]["evidence"]["summary"]
        .as_str()
        .unwrap()
        .starts_with("Proved"));
}

#[test]
fn every_expectation_fails_where_it_does_not_hold() {
    let dir = workspace();
    let s = suite(
        dir.path(),
        serde_json::json!([
            {"label": "solvable?", "problem": "both-grippers.pddl", "expect": "solvable"},
            {"label": "unsolvable?", "expect": "unsolvable"},
            {"label": "valid?", "expect": "valid", "plan": "drop-first.plan"},
            {"label": "invalid?", "expect": "invalid", "plan": "good.plan"},
            {"label": "fails at 2?", "expect": "invalid", "plan": "drop-first.plan", "failsAt": 2},
            {"label": "short fails at 3?", "expect": "invalid", "plan": "short.plan", "failsAt": 3},
            {"label": "expected plans?", "expectedPlans": ["good.plan", "short.plan"]},
        ]),
    );
    let (code, v) = run_json(&["test", &s]);
    assert_eq!(code, 1, "{v:#}");
    let statuses: Vec<&str> = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["status"].as_str().unwrap())
        .collect();
    assert_eq!(statuses, vec!["fail"; 7], "{v:#}");
    let cases = v["cases"].as_array().unwrap();
    // An unsolvable expectation refuted by a plan shows the plan.
    assert!(cases[1]["evidence"]["plan"]
        .as_array()
        .is_some_and(|p| !p.is_empty()));
    assert_eq!(cases[2]["evidence"]["failing_step"], 1);
    assert!(cases[6]["evidence"]["summary"]
        .as_str()
        .unwrap()
        .contains("short.plan"));
}

#[test]
fn a_limit_is_unknown_never_a_pass() {
    let dir = workspace();
    // A task whose grounding cannot end in a short time.
    let (d, p) = util::blowup_task(dir.path());
    let (d, p) = (d.display().to_string(), p.display().to_string());
    let s = suite(
        dir.path(),
        serde_json::json!([
            {"label": "big", "domain": d, "problem": p, "expect": "unsolvable"},
            {"label": "big too", "domain": d, "problem": p, "expect": "solvable"},
        ]),
    );
    let (code, v) = run_json(&["test", &s, "--timeout", "0.5"]);
    assert_eq!(code, 1, "{v:#}");
    assert_eq!(v["unknown"], 2, "{v:#}");
    assert_eq!(v["passed"], 0);
    assert!(v["cases"][0]["evidence"]["stopped"].is_string());
}

#[test]
fn the_model_under_test_serves_cases_without_a_domain_or_problem() {
    let dir = workspace();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json");
    let manifest = dir.path().join("bare.ptest.json");
    std::fs::write(&manifest, r#"{"cases": [{"label": "the model plans"}]}"#).unwrap();
    let (code, v) = run_json(&["test", manifest.to_str().unwrap(), model.to_str().unwrap()]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(v["passed"], 1);
    // PDDL as the model under test, and no model at all.
    let (code, v) = run_json(&[
        "test",
        manifest.to_str().unwrap(),
        dir.path().join("domain.pddl").to_str().unwrap(),
        dir.path().join("both-grippers.pddl").to_str().unwrap(),
    ]);
    assert_eq!((code, v["failed"].as_u64()), (1, Some(1)), "{v:#}");
    let (code, out, err) = forge(&["test", manifest.to_str().unwrap()]);
    assert_eq!(code, 2, "{out}");
    assert!(
        err.contains("case 1 (the model plans)") && err.contains("no model under test"),
        "{err}"
    );
}

#[test]
fn a_bad_manifest_is_refused_naming_what_is_wrong() {
    let dir = workspace();
    for (cases, wanted) in [
        (
            serde_json::json!([{"label": "x", "expext": "solvable"}]),
            "unknown field `expext`",
        ),
        (
            serde_json::json!([{"label": "x", "expect": "valid"}]),
            "needs a `plan` file",
        ),
        (
            serde_json::json!([{"label": "x", "expect": "maybe"}]),
            "`expect` is `maybe`",
        ),
        (
            serde_json::json!([{"label": "x", "expect": "solvable", "failsAt": 2}]),
            "`failsAt` is read only",
        ),
        (
            serde_json::json!([{"label": "x", "problem": "missing.pddl"}]),
            "missing.pddl",
        ),
        (
            serde_json::json!([{"label": "x", "preProcess": {"kind": "jinja2"}}]),
            "`preProcess`",
        ),
        (serde_json::json!([]), "no cases"),
    ] {
        let s = suite(dir.path(), cases);
        let (code, v) = run_json(&["test", &s]);
        assert_eq!(code, 2, "{v:#}");
        let why = v["error"].as_str().unwrap();
        assert!(why.contains(wanted), "{wanted}: {why}");
        assert_eq!(v["cases"], serde_json::json!([]));
    }
    // A plan file that is not a plan: its line named.
    std::fs::write(dir.path().join("junk.plan"), "(pick ball1\n").unwrap();
    let s = suite(
        dir.path(),
        serde_json::json!([{"expect": "valid", "plan": "junk.plan"}]),
    );
    let (code, _, err) = forge(&["test", &s]);
    assert_eq!(code, 2);
    assert!(err.contains("junk.plan:1:"), "{err}");
}
