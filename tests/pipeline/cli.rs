//! `pddl-forge run` against a local mock server speaking the real OpenAI streaming wire format:
//! a whole run converges, a 429 with Retry-After is waited out, and the API key reaches no file of the
//! session. Also the exit code when no provider is reachable.
#![allow(clippy::unwrap_used)]

use crate::llm_mock;
use llm_mock::{MockServer, Reply};
use std::process::Command;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");
const KEY: &str = "sk-test-DO-NOT-LEAK-4f9a";

fn openai_stream(text: &str) -> Reply {
    Reply::openai_stream(text)
}

fn one_error() -> String {
    CLEAN.replace("move(from: ROOM, to: ROOM)", "move(from: ROOM, to)")
}

fn forge(args: &[&str], base: &str) -> std::process::Output {
    llm_mock::forge_openai(args, base, KEY, &[])
}

#[tokio::test(flavor = "multi_thread")]
async fn a_headless_run_against_an_openai_compatible_server() {
    let server = MockServer::start(vec![
        Reply::full(429, &[("Retry-After", "1"), ("Content-Type", "application/json")], "{\"error\":{\"message\":\"slow down\"}}"),
        openai_stream("Initial state: three balls in room A.\nGoal: all balls in room B. ✓\nActions: move, pick, drop."),
        openai_stream(&format!("Here you go:\n```json\n{BROKEN}\n```")),
        Reply::full(500, &[], "oops"),
        openai_stream(&one_error()),
        openai_stream(CLEAN),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("session");
    let base = format!("{}/v1", server.base);
    let out_arg = out.display().to_string();
    let o = tokio::task::spawn_blocking(move || {
        forge(
            &[
                "run",
                "--scenario",
                "gripper",
                "--out",
                &out_arg,
                "--max-retries",
                "3",
            ],
            &base,
        )
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    // Each wait is said as it starts: why, how long, which attempt.
    assert!(
        stderr.contains("openai: rate limited, retrying in 1 s (attempt 2/4)"),
        "{stderr}"
    );
    assert!(stderr.contains("openai: HTTP 500, retrying in"), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["completed"], true);
    assert_eq!(report["initial_error_count"], 8);
    assert_eq!(report["correction_iterations"], 2);
    assert_eq!(report["goal_reachable"], true);
    assert_eq!(report["scripted_replay"], false);
    assert_eq!(report["output_tokens"], 200);
    assert_eq!(
        report["tokens_by_step"]["plan"],
        serde_json::json!([100, 50])
    );
    assert_eq!(
        report["tokens_by_step"]["correct"],
        serde_json::json!([200, 100])
    );
    for f in [
        "model.json",
        "domain.pddl",
        "problem.pddl",
        "plan.txt",
        "journal.jsonl",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // Requests: structured output asked for in step 2+, the key only in the Authorization header.
    let reqs = server.requests();
    assert_eq!(reqs.len(), 6);
    assert!(
        reqs[1].json().get("response_format").is_none(),
        "step 1 is prose"
    );
    assert_eq!(reqs[2].json()["response_format"]["type"], "json_schema");
    assert_eq!(
        reqs[1].header("authorization"),
        Some(format!("Bearer {KEY}").as_str())
    );
    // The key appears in no file of the session, nor in what was printed.
    for entry in std::fs::read_dir(&out).unwrap().flatten() {
        let bytes = std::fs::read(entry.path()).unwrap_or_default();
        assert!(
            !String::from_utf8_lossy(&bytes).contains(KEY),
            "{} leaks the key",
            entry.path().display()
        );
    }
    assert!(!stderr.contains(KEY) && !String::from_utf8_lossy(&o.stdout).contains(KEY));
}

#[tokio::test(flavor = "multi_thread")]
async fn a_reply_without_usage_is_counted_as_unknown_not_as_zero_tokens() {
    // Step 1's server sends no usage frame; step 2's does.
    let server = MockServer::start(vec![
        Reply::openai_stream_usage("Initial state: balls in A.\nGoal: balls in B.", false),
        openai_stream(CLEAN),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("session");
    let (base, out_arg) = (format!("{}/v1", server.base), out.display().to_string());
    let o = tokio::task::spawn_blocking(move || {
        forge(&["run", "--scenario", "gripper", "--out", &out_arg], &base)
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("tokens not reported"), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["llm_calls"], 2);
    assert_eq!(report["llm_calls_without_usage"], 1);
    assert_eq!(
        (
            report["input_tokens"].as_u64(),
            report["output_tokens"].as_u64()
        ),
        (Some(100), Some(50))
    );
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let first = journal
        .lines()
        .find(|l| l.contains("\"response_received\""))
        .unwrap();
    let first: serde_json::Value = serde_json::from_str(first).unwrap();
    assert!(
        first["input_tokens"].is_null() && first["output_tokens"].is_null(),
        "{first}"
    );
}

#[test]
fn no_reachable_provider_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    // Nothing listens on port 9 of loopback.
    let o = forge(
        &[
            "run",
            "--goal",
            "tidy up",
            "--out",
            out.to_str().unwrap(),
            "--max-retries",
            "0",
            "--connect-timeout",
            "2",
        ],
        "http://127.0.0.1:9/v1",
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert!(journal.contains("llm_failed"), "{journal}");
    assert!(!journal.contains(KEY));
}

#[test]
fn the_demo_runs_every_scenario_offline() {
    for name in ["gripper", "pizza", "logistics", "household", "tyreworld"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join(name);
        let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args([
                "run",
                "--scenario",
                name,
                "--out",
                out.to_str().unwrap(),
                "--reachability-feedback",
            ])
            .env_remove("OPENAI_API_KEY")
            .env_remove("ANTHROPIC_API_KEY")
            .env_remove("OPENAI_BASE_URL")
            .env_remove("PDDL_FORGE_PROVIDER")
            .env("XDG_CONFIG_HOME", "/nonexistent-pddl-forge-test")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{name}: {stderr}");
        assert!(
            stderr.contains("not a live model"),
            "{name}: the demo must say it is a replay: {stderr}"
        );
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(report["scripted_replay"], true);
        assert_eq!(report["completed"], true, "{name}");
        assert_eq!(report["involved_actions_rate"], 1.0, "{name}");
        assert!(
            report["initial_error_count"].as_u64().unwrap() > 5,
            "{name}"
        );
    }
}

#[test]
fn bench_prints_table_two_offline() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args([
            "bench",
            "--scenarios",
            "gripper,logistics",
            "--runs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .env_remove("OPENAI_BASE_URL")
        .env_remove("PDDL_FORGE_PROVIDER")
        .env("XDG_CONFIG_HOME", "/nonexistent-pddl-forge-test")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("Scripted replay"), "{stdout}");
    assert!(
        stdout.contains("| Scenario | gripper | logistics |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| Initial error count range (step 2) | 11 | 22 |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| Rate of non completed generations (step 3) | 0% (0/2) | 0% (0/2) |"),
        "{stdout}"
    );
    assert!(stdout.contains("| Error Type | Count | Rate |"), "{stdout}");
    assert!(out.join("table2.md").exists() && out.join("bench.json").exists());
    assert!(out.join("gripper/run-2/report.json").exists());
}
