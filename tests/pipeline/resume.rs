//! Resuming a session: a run stopped by an LLM failure (the provider's errors outlasting its retries)
//! retries the failed step on resume — same prompt, a new attempt, the failure kept in the journal —
//! and completes; a run that finished for any other reason (success, the iteration limit) stays
//! finished; a run killed mid-write and mid-save keeps its history byte for byte. Against the local
//! mock server speaking the OpenAI streaming format, and through the CLI.
#![allow(clippy::unwrap_used)]

use crate::llm_mock;
use crate::util;
use llm_mock::{MockServer, Reply};
use pddl_forge::llm::{Provider, ProviderKind, ProviderSettings, Secret};
use pddl_forge::pipeline::{
    Backend, Demo, Engine, EngineOptions, Event, RunConfig, RunReport, Script, Step,
};
use std::path::Path;
use std::time::Duration;
use util::journal_events as events;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");
const PLAN: &str =
    "Initial state: three balls in room A.\nGoal: all balls in room B.\nActions: move, pick, drop.";
const KEY: &str = "sk-test-resume-77c1";

/// One retry per call: a failed call costs two scripted error replies.
fn live(server: &MockServer) -> Backend {
    let mut s = ProviderSettings::new(
        ProviderKind::OpenAi,
        format!("{}/v1", server.base),
        "gpt-mock",
    );
    s.api_key = Some(Secret::new(KEY));
    s.retry.max_attempts = 2;
    s.retry.base_delay = Duration::from_millis(10);
    s.retry.max_delay = Duration::from_millis(20);
    s.read_timeout = Duration::from_secs(10);
    s.connect_timeout = Duration::from_secs(2);
    Backend::Live(Provider::from_settings(&s).unwrap())
}

fn server_error() -> Reply {
    Reply::full(
        503,
        &[("Content-Type", "application/json")],
        "{\"error\":{\"message\":\"overloaded\"}}",
    )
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

fn prompts_of(events: &[Event], step: Step) -> Vec<(usize, String)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::PromptSent {
                step: s,
                iteration,
                prompt,
            } if *s == step => Some((*iteration, prompt.clone())),
            _ => None,
        })
        .collect()
}

fn journal_bytes(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("journal.jsonl")).unwrap()
}

/// Step 1 answers, step 2 gives a model with errors, step 3's correction fails (both attempts);
/// then, for the resumed run, the correction answers with a clean model.
async fn failing_then_answering() -> MockServer {
    MockServer::start(vec![
        Reply::openai_stream(PLAN),
        Reply::openai_stream(BROKEN),
        server_error(),
        server_error(),
        Reply::openai_stream(CLEAN),
    ])
    .await
}

async fn first_run(server: &MockServer, dir: &Path) -> RunReport {
    let mut e = Engine::start(dir, live(server), opts(), "carry balls", None).unwrap();
    e.run().await.unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_stopped_by_an_llm_failure_retries_the_same_step_on_resume() {
    let server = failing_then_answering().await;
    let dir = tempfile::tempdir().unwrap();
    let stopped = first_run(&server, dir.path()).await;
    assert!(!stopped.completed);
    assert!(
        stopped.reason.starts_with("the LLM call failed"),
        "{}",
        stopped.reason
    );
    assert_eq!(server.requests().len(), 4);
    let before = events(dir.path());
    assert!(matches!(
        before.last(),
        Some(Event::RunFinished {
            completed: false,
            ..
        })
    ));

    let mut e = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    let report = e.run().await.unwrap();
    drop(e);
    assert!(report.completed, "{}", report.reason);
    assert_eq!(report.goal_reachable, Some(true));
    assert_eq!(report.correction_iterations, 1, "the failed call used none");
    assert_eq!(report.error_count_per_iteration.last(), Some(&0));
    assert!(dir.path().join("plan.txt").exists());

    // The journal keeps everything before the resume, byte for byte, then records it honestly:
    // the resume, and a new attempt of step 3 with the same iteration and prompt.
    let after = events(dir.path());
    assert_eq!(after[..before.len()], before[..]);
    assert!(matches!(after[before.len()], Event::Resumed { .. }));
    assert!(after[..before.len()].iter().any(|e| matches!(
        e,
        Event::LlmFailed {
            step: Step::Correct,
            ..
        }
    )));
    let corrections = prompts_of(&after, Step::Correct);
    assert_eq!(corrections.len(), 2, "the failed attempt and its retry");
    assert_eq!(corrections[0], corrections[1]);
    assert!(matches!(
        after.last(),
        Some(Event::RunFinished {
            completed: true,
            ..
        })
    ));
    // The retry sent the same request the failed attempts sent.
    let reqs = server.requests();
    assert_eq!(reqs.len(), 5);
    assert_eq!(reqs[2].body, reqs[4].body);
    assert_eq!(reqs[3].body, reqs[4].body);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_killed_just_after_the_failure_also_retries() {
    let server = failing_then_answering().await;
    let full = tempfile::tempdir().unwrap();
    first_run(&server, full.path()).await;
    // Keep the journal up to the failure only: the process died before it recorded the finish.
    let text = std::fs::read_to_string(full.path().join("journal.jsonl")).unwrap();
    let cut = text.find("{\"event\":\"run_finished\"").unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("journal.jsonl"), &text[..cut]).unwrap();
    let mut e = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    let report = e.run().await.unwrap();
    assert!(report.completed, "{}", report.reason);
    let evs = events(dir.path());
    assert_eq!(
        evs.iter()
            .filter(|e| matches!(e, Event::RunFinished { .. }))
            .count(),
        1
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn a_failure_that_persists_stops_the_resumed_run_again() {
    // Only errors after step 2's model: the first run and the resumed one both stop on step 3.
    let server = MockServer::start(vec![
        Reply::openai_stream(PLAN),
        Reply::openai_stream(BROKEN),
        server_error(),
        server_error(),
        server_error(),
        server_error(),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    first_run(&server, dir.path()).await;
    let mut e = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    let report = e.run().await.unwrap();
    drop(e);
    assert!(!report.completed);
    assert!(report.reason.starts_with("the LLM call failed"));
    let evs = events(dir.path());
    let failures = evs
        .iter()
        .filter(|e| matches!(e, Event::LlmFailed { .. }))
        .count();
    assert_eq!(failures, 2);
    assert_eq!(server.requests().len(), 6);
    // And it stays resumable.
    let again = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    assert!(again.state().llm_failure.is_none());
    assert!(again.state().finished.is_none());
}

#[tokio::test(flavor = "multi_thread")]
async fn a_successful_run_is_not_rerun() {
    let server = MockServer::start(vec![
        Reply::openai_stream(PLAN),
        Reply::openai_stream(CLEAN),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let done = first_run(&server, dir.path()).await;
    assert!(
        done.completed && done.goal_reachable == Some(true),
        "{}",
        done.reason
    );
    let journal = journal_bytes(dir.path());
    let mut e = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    let again = e.run().await.unwrap();
    drop(e);
    assert_eq!(again, done);
    assert_eq!(server.requests().len(), 2, "no new LLM call");
    assert_eq!(journal_bytes(dir.path()), journal, "nothing journaled");
}

#[tokio::test]
async fn a_run_stopped_at_the_iteration_limit_stays_finished() {
    let never = CLEAN.replace("move(from: ROOM, to: ROOM)", "move(from: ROOM, to)");
    let demo = || {
        Backend::Demo(Demo {
            script: Script {
                plan: PLAN.into(),
                model: BROKEN.into(),
                corrections: vec![never.clone()],
                feedback: vec![],
            },
            chunk_delay: Duration::ZERO,
        })
    };
    let dir = tempfile::tempdir().unwrap();
    let mut o = opts();
    o.config.max_iterations = 2;
    let mut e = Engine::start(dir.path(), demo(), o.clone(), "carry balls", None).unwrap();
    let stopped = e.run().await.unwrap();
    drop(e);
    assert!(!stopped.completed);
    assert!(
        stopped.reason.contains("iteration limit"),
        "{}",
        stopped.reason
    );
    let journal = journal_bytes(dir.path());
    let mut e = Engine::resume(dir.path(), demo(), o).unwrap();
    assert_eq!(e.run().await.unwrap(), stopped);
    drop(e);
    assert_eq!(journal_bytes(dir.path()), journal);
}

fn forge(args: &[&str], base: &str) -> std::process::Output {
    llm_mock::forge_openai(args, base, KEY, &["--max-retries", "1"])
}

#[tokio::test(flavor = "multi_thread")]
async fn run_resume_on_the_command_line_retries_a_failed_first_call() {
    // Step 1 fails (both attempts) in the first run; the resumed run gets every answer.
    let server = MockServer::start(vec![
        server_error(),
        server_error(),
        Reply::openai_stream(PLAN),
        Reply::openai_stream(CLEAN),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("session").display().to_string();
    let base = format!("{}/v1", server.base);
    let (o, b) = (out.clone(), base.clone());
    let first = tokio::task::spawn_blocking(move || {
        forge(&["run", "--scenario", "gripper", "--out", &o], &b)
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert_eq!(first.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("the LLM call failed"), "{stderr}");
    assert!(
        stderr.contains(&format!("pddl-forge run --resume {out}")),
        "{stderr}"
    );
    let resumed = tokio::task::spawn_blocking(move || forge(&["run", "--resume", &out], &base))
        .await
        .unwrap();
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert_eq!(resumed.status.code(), Some(0), "{stderr}");
    let reqs = server.requests();
    assert_eq!(reqs.len(), 4);
    assert_eq!(
        reqs[0].body, reqs[2].body,
        "step 1 asked again, same prompt"
    );
    let session = dir.path().join("session");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(session.join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["completed"], true);
    assert_eq!(report["goal_reachable"], true);
    let journal = std::fs::read_to_string(session.join("journal.jsonl")).unwrap();
    assert!(journal.contains("\"llm_failed\""));
    assert!(journal.contains("\"resumed\""));
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_killed_mid_write_and_mid_save_resumes_with_its_history_intact() {
    let server = failing_then_answering().await;
    let dir = tempfile::tempdir().unwrap();
    first_run(&server, dir.path()).await;
    // Killed while journaling its next event and while saving model.json.
    let complete = journal_bytes(dir.path());
    let mut torn = complete.clone();
    torn.extend_from_slice(b"{\"event\":\"resumed\",\"vers");
    std::fs::write(dir.path().join("journal.jsonl"), &torn).unwrap();
    let temp = dir.path().join(".pddl-forge-Zq81xW.tmp");
    std::fs::write(&temp, "{ half a mod").unwrap();
    let mut e = Engine::resume(dir.path(), live(&server), opts()).unwrap();
    let report = e.run().await.unwrap();
    drop(e);
    assert!(report.completed, "{}", report.reason);
    assert!(!temp.exists(), "the interrupted save's temporary is gone");
    let after = journal_bytes(dir.path());
    assert_eq!(
        after[..complete.len()],
        complete[..],
        "history kept byte for byte"
    );
    assert!(after[complete.len()..].starts_with(b"{\"event\":\"resumed\",\"version\":"));
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("model.json")).unwrap())
            .unwrap();
    assert!(model.is_object());
}
