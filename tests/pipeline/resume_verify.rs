//! A resume trusts no journal line it cannot bear out: an edited step-4 plan (actions that do not
//! exist, or none), diagnostics removed from a proposal, a duplicated or misplaced line — each
//! refuses the resume with its line, and report.json, plan.txt and the journal stay as they were.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::pipeline::{Backend, Demo, Engine, EngineOptions, RunConfig, Script};
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");

fn demo() -> Backend {
    Backend::Demo(Demo {
        script: Script {
            plan: "Initial state: ...\nGoal: ...\nActions: move, pick, drop".into(),
            model: BROKEN.into(),
            corrections: vec![CLEAN.into()],
            feedback: vec![],
        },
        chunk_delay: Duration::ZERO,
    })
}

fn opts() -> EngineOptions {
    EngineOptions {
        config: RunConfig {
            max_iterations: 5,
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    }
}

/// A finished run (one correction, a plan) in a fresh directory.
async fn finished_run() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(dir.path(), demo(), opts(), "carry balls", None).unwrap();
    let r = e.run().await.unwrap();
    assert!(r.completed && r.goal_reachable == Some(true), "{r:?}");
    dir
}

fn lines(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn write_lines(dir: &Path, lines: &[Value]) {
    let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("journal.jsonl"), text).unwrap();
}

/// The 0-based index of the first line of this event kind (the last with `last`).
fn find(lines: &[Value], event: &str, last: bool) -> usize {
    let mut at = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l["event"] == event);
    let hit = if last { at.next_back() } else { at.next() };
    hit.unwrap_or_else(|| panic!("no {event}")).0
}

fn outputs(dir: &Path) -> Vec<(String, Option<Vec<u8>>)> {
    [
        "report.json",
        "report.md",
        "plan.txt",
        "model.json",
        "journal.jsonl",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read(dir.join(f)).ok()))
    .collect()
}

/// Edits the finished run's journal, resumes, and expects a refusal naming `line` (1-based) that
/// contains `why`, with every file left as it was.
async fn refused(edit: impl FnOnce(&mut Vec<Value>) -> usize, why: &str) {
    let dir = finished_run().await;
    let mut l = lines(dir.path());
    let line = edit(&mut l);
    write_lines(dir.path(), &l);
    let before = outputs(dir.path());
    let err = match Engine::resume(dir.path(), demo(), opts()) {
        Ok(_) => panic!("the edited journal was resumed ({why})"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains(&format!("journal.jsonl line {line}: ")) && err.contains(why),
        "line {line}, {why}: {err}"
    );
    assert_eq!(outputs(dir.path()), before, "nothing is rewritten: {err}");
}

#[tokio::test]
async fn an_untouched_finished_run_resumes_and_writes_the_same_report() {
    let dir = finished_run().await;
    let report = std::fs::read(dir.path().join("report.json")).unwrap();
    let plan = std::fs::read(dir.path().join("plan.txt")).unwrap();
    let mut e = Engine::resume(dir.path(), demo(), opts()).unwrap();
    e.run().await.unwrap();
    drop(e);
    assert_eq!(
        std::fs::read(dir.path().join("report.json")).unwrap(),
        report
    );
    assert_eq!(std::fs::read(dir.path().join("plan.txt")).unwrap(), plan);
}

#[tokio::test]
async fn a_planned_event_with_actions_that_do_not_exist_is_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            l[i]["summary"]["plan"] = serde_json::json!(["(teleport ball1 roomb)"]);
            i + 1
        },
        "the journaled plan does not solve its model",
    )
    .await;
}

#[tokio::test]
async fn a_planned_event_with_an_empty_plan_is_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            l[i]["summary"]["plan"] = serde_json::json!([]);
            l[i]["summary"].as_object_mut().unwrap().remove("cost");
            i + 1
        },
        "the journaled plan does not solve its model",
    )
    .await;
}

#[tokio::test]
async fn a_planned_event_that_claims_a_plan_after_a_limit_is_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            l[i]["summary"]["status"] = "timeout".into();
            i + 1
        },
        "a plan journaled with status timeout",
    )
    .await;
}

#[tokio::test]
async fn a_planned_event_whose_verdict_the_plan_does_not_show_is_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            // The plan uses every action; the line says one is unused.
            l[i]["summary"]["verdict"] = "unused-actions".into();
            l[i]["summary"]["unused_actions"] = serde_json::json!(["drop"]);
            i + 1
        },
        "is not what the plan shows (valid, unused: none)",
    )
    .await;
}

/// A "no plan exists" claim in place of the plan: what the line would say after a limit edited
/// into a proof.
fn claim_unreachable(l: &mut [Value], status: &str, verdict: &str) -> usize {
    let i = find(l, "planned", true);
    let s = &mut l[i]["summary"];
    s["status"] = status.into();
    s["verdict"] = verdict.into();
    s["plan"] = serde_json::json!([]);
    s["involved_actions_rate"] = Value::Null;
    s["unused_actions"] = serde_json::json!([]);
    s.as_object_mut().unwrap().remove("cost");
    i + 1
}

#[tokio::test]
async fn a_claim_that_no_plan_exists_is_refuted_by_planning_again() {
    refused(
        |l| claim_unreachable(l, "unsolvable", "relaxed-reachable"),
        "says no plan exists (unsolvable), but the built-in planner finds one",
    )
    .await;
}

#[tokio::test]
async fn a_claim_that_the_goal_is_unreachable_is_refuted_by_the_analysis() {
    refused(
        |l| claim_unreachable(l, "timeout", "goal-unreachable"),
        "the built-in planner finds one",
    )
    .await;
}

#[tokio::test]
async fn a_run_whose_goal_is_proved_unreachable_resumes() {
    // `paint` needs `wet`, which nothing produces: the goal painted(ball1) is unreachable.
    let model = CLEAN
        .replace(
            "\"carry(ball: BALL, gripper: GRIPPER)\"",
            "\"carry(ball: BALL, gripper: GRIPPER)\", \"painted(ball: BALL)\", \"wet(ball: BALL)\"",
        )
        .replace(
            "\"actions\": [",
            "\"actions\": [{\"signature\": \"paint(ball: BALL)\", \"preconditions\": [\"wet(ball)\"], \"effects\": [\"painted(ball)\"]}, ",
        )
        .replace("\"goal\": [\"at(ball1, roomb)\",", "\"goal\": [\"painted(ball1)\", \"at(ball1, roomb)\",");
    let backend = || {
        Backend::Demo(Demo {
            script: Script {
                plan: "Initial state: ...".into(),
                model: model.clone(),
                corrections: vec![],
                feedback: vec![],
            },
            chunk_delay: Duration::ZERO,
        })
    };
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(dir.path(), backend(), opts(), "paint", None).unwrap();
    let r = e.run().await.unwrap();
    drop(e);
    assert_eq!(r.goal_reachable, Some(false), "{r:?}");
    let report = std::fs::read(dir.path().join("report.json")).unwrap();
    let mut e = Engine::resume(dir.path(), backend(), opts()).unwrap();
    e.run().await.unwrap();
    drop(e);
    assert_eq!(
        std::fs::read(dir.path().join("report.json")).unwrap(),
        report
    );
}

#[tokio::test]
async fn a_proposal_whose_diagnostics_were_removed_is_refused() {
    refused(
        |l| {
            let i = find(l, "model_proposed", false);
            assert!(!l[i]["diagnostics"].as_array().unwrap().is_empty());
            l[i]["diagnostics"] = serde_json::json!([]);
            i + 1
        },
        "the journaled diagnostics (0 error(s), 0 in all) are not what the checker finds",
    )
    .await;
}

#[tokio::test]
async fn a_proposal_whose_model_was_swapped_is_refused() {
    refused(
        |l| {
            let i = find(l, "model_proposed", false);
            let (json, diags) = pddl_forge::check::read_and_check(CLEAN);
            l[i]["model"] = json.unwrap().into();
            l[i]["diagnostics"] = serde_json::to_value(diags).unwrap();
            i + 1
        },
        "the model is not what the reply journaled above reads as",
    )
    .await;
}

#[tokio::test]
async fn a_duplicated_reply_is_refused() {
    refused(
        |l| {
            let i = find(l, "response_received", true);
            let dup = l[i].clone();
            l.insert(i + 1, dup);
            i + 2
        },
        "a `response_received` event without the prompt it answers",
    )
    .await;
}

#[tokio::test]
async fn a_duplicated_step_4_is_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            let dup = l[i].clone();
            l.insert(i + 1, dup);
            i + 2
        },
        "a `planned` event for a step 4 that is not running",
    )
    .await;
}

#[tokio::test]
async fn an_event_out_of_order_is_refused() {
    refused(
        |l| {
            // The acceptance of the last proposal moved before the proposal.
            let m = find(l, "model_proposed", true);
            let d = find(l, "decided", true);
            assert!(d > m);
            let e = l.remove(d);
            l.insert(m, e);
            m + 1
        },
        "a `decided` event with nothing waiting for a decision",
    )
    .await;
}

#[test]
fn run_resume_on_the_command_line_refuses_an_edited_plan_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let forge = util::forge_demo;
    util::demo_gripper_run(&out);
    let mut l = lines(&out);
    let i = find(&l, "planned", true);
    l[i]["summary"]["plan"] = serde_json::json!(["(fly-away everything)"]);
    write_lines(&out, &l);
    let report = std::fs::read(out.join("report.json")).unwrap();
    let o = forge(&["run", "--resume", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("journal.jsonl line {}: ", i + 1)),
        "{stderr}"
    );
    assert_eq!(std::fs::read(out.join("report.json")).unwrap(), report);
}

#[tokio::test]
async fn behaviour_counts_that_are_not_their_cases_are_refused() {
    refused(
        |l| {
            let i = find(l, "planned", true);
            // An edit that turns a failing case into a pass in the counts only.
            l[i]["summary"]["behaviour"] = serde_json::json!({
                "suite": "/tmp/s.ptest.json",
                "cases": [{"label": "x", "status": "fail", "expect": "solvable",
                           "evidence": {"summary": "no plan"}}],
                "passed": 1, "failed": 0, "unknown": 0
            });
            i + 1
        },
        "the journaled behaviour counts (1 passed, 0 failed, 0 unknown) are not those of its cases",
    )
    .await;
}
