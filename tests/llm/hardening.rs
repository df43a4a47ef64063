//! Issue 10, the network and LLM part, against the loopback mock server: absurd `Retry-After` hints
//! are refused (never a panic), keep-alive comments do not hold the idle timer, every call has an
//! overall deadline (`--call-timeout`), a reply over the size cap or an empty step-1 reply is fed
//! back (bounded), a refused API key is a typed failure without a resume hint, and a config file
//! holding a key that others can read gets a warning.
#![allow(clippy::unwrap_used)]

use crate::llm_mock;
use crate::util;
use std::collections::HashMap;
use std::time::Duration;

use llm_mock::{forge_openai, MockServer, Reply};
use pddl_forge::llm::config::{resolve, DEFAULT_CALL_TIMEOUT};
use pddl_forge::llm::{
    CancellationToken, ChatRequest, LlmError, Message, Overrides, Provider, ProviderKind,
    ProviderSettings, Secret,
};
use pddl_forge::pipeline::event::FailureKind;
use pddl_forge::pipeline::{Backend, Engine, EngineOptions, Event, RunConfig};
use serde_json::json;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const PLAN: &str = "Initial state: the robot and the balls in room A.\nGoal: balls in room B.";

fn settings(base: &str) -> ProviderSettings {
    let mut s = ProviderSettings::new(ProviderKind::OpenAi, format!("{base}/v1"), "gpt-mock");
    s.api_key = Some(Secret::new("sk-test"));
    s.retry.base_delay = Duration::from_millis(10);
    s.retry.max_delay = Duration::from_millis(50);
    s.read_timeout = Duration::from_secs(10);
    s
}

async fn complete(s: &ProviderSettings) -> (Result<String, LlmError>, Vec<String>) {
    let p = Provider::from_settings(s).unwrap();
    let req = ChatRequest {
        messages: vec![Message::user("Model a gripper robot.")],
        stream: true,
        ..ChatRequest::default()
    };
    let mut deltas = Vec::new();
    let r = p
        .complete(
            &req,
            |d| deltas.push(d.to_string()),
            &CancellationToken::new(),
        )
        .await;
    (r.map(|r| r.text), deltas)
}

fn chunk(content: &str) -> Vec<u8> {
    let v = json!({"id": "c1", "model": "gpt-mock",
        "choices": [{"index": 0, "delta": {"content": content}, "finish_reason": null}]});
    format!("data: {v}\n\n").into_bytes()
}

const TAIL: &str = "data: {\"id\":\"c1\",\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"stop\"}]}\n\ndata: [DONE]\n\n";

/// "slow", then `n` pieces of `filler` (one every ~15 ms), then a proper end of the reply.
fn trickle(filler: &[u8], n: usize) -> Reply {
    let mut pieces = vec![chunk("slow")];
    pieces.extend(std::iter::repeat_n(filler.to_vec(), n));
    pieces.push(TAIL.as_bytes().to_vec());
    Reply::sse(pieces)
}

#[tokio::test]
async fn absurd_retry_after_hints_are_refused_not_a_panic() {
    for (name, value) in [
        ("Retry-After", "1e20"),
        ("Retry-After", "18446744073709551616"),
        ("retry-after-ms", "1e300"),
        ("Retry-After", "Fri, 31 Dec 9999 23:59:59 GMT"),
    ] {
        let server = MockServer::start(vec![Reply::full(429, &[(name, value)], "slow down")]).await;
        let (r, _) = complete(&settings(&server.base)).await;
        match r {
            Err(LlmError::Http {
                status: 429,
                message,
                ..
            }) => assert!(
                message.contains("waits are capped at 120 s, so not retrying"),
                "{name}: {value}: {message}"
            ),
            other => panic!("{name}: {value}: expected HTTP 429, got {other:?}"),
        }
        assert_eq!(server.requests().len(), 1, "{name}: {value}");
    }
}

#[tokio::test]
async fn run_with_an_absurd_retry_after_ends_with_an_error_not_a_panic() {
    let server = MockServer::start(vec![Reply::full(
        429,
        &[("Retry-After", "1e20")],
        "slow down",
    )])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s").display().to_string();
    let base = format!("{}/v1", server.base);
    let o = tokio::task::spawn_blocking(move || {
        forge_openai(&["run", "--goal", "g", "--out", &out], &base, "sk-x", &[])
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("HTTP 429"), "{stderr}");
}

#[tokio::test]
async fn keep_alive_comments_do_not_reset_the_idle_timer() {
    // Two seconds of keep-alives after some text, then a complete reply: idle after 0.5 s.
    let server = MockServer::start(vec![trickle(b": keep-alive\n\n", 140)]).await;
    let mut s = settings(&server.base);
    s.read_timeout = Duration::from_millis(500);
    let (r, deltas) = complete(&s).await;
    assert!(matches!(r, Err(LlmError::Timeout { .. })), "{r:?}");
    assert_eq!(deltas, vec!["slow"]);
    assert_eq!(server.requests().len(), 1, "text was delivered: no retry");
}

#[tokio::test]
async fn a_steady_trickle_meets_the_overall_call_deadline() {
    // Data (empty deltas) every ~15 ms for 4 s: never idle, but over the 1 s call deadline.
    let server = MockServer::start(vec![trickle(&chunk(""), 270)]).await;
    let mut s = settings(&server.base);
    s.call_timeout = Duration::from_secs(1);
    let (r, deltas) = complete(&s).await;
    assert!(matches!(r, Err(LlmError::CallTimeout { .. })), "{r:?}");
    assert!(r.unwrap_err().to_string().contains("call timeout"));
    assert_eq!(deltas, vec!["slow"]);

    // The deadline also covers the waits between attempts.
    let server = MockServer::start(vec![
        Reply::full(503, &[("Retry-After", "30")], "busy"),
        Reply::openai_stream("late"),
    ])
    .await;
    let mut s = settings(&server.base);
    s.call_timeout = Duration::from_millis(300);
    let (r, _) = complete(&s).await;
    assert!(matches!(r, Err(LlmError::CallTimeout { .. })), "{r:?}");
    assert_eq!(server.requests().len(), 1);
}

#[tokio::test]
async fn run_call_timeout_flag_reaches_the_transport() {
    let server = MockServer::start(vec![trickle(&chunk(""), 400)]).await;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s").display().to_string();
    let base = format!("{}/v1", server.base);
    let o = tokio::task::spawn_blocking(move || {
        forge_openai(
            &["run", "--goal", "g", "--out", &out],
            &base,
            "sk-x",
            &[
                "--read-timeout",
                "2",
                "--call-timeout",
                "1",
                "--max-retries",
                "0",
            ],
        )
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("within 1.0 s (call timeout"), "{stderr}");
    assert!(
        stderr.contains("--resume"),
        "a timeout can be resumed: {stderr}"
    );
}

fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
    let map: HashMap<String, String> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    move |k: &str| map.get(k).cloned()
}

#[test]
fn call_timeout_comes_from_flag_environment_or_file_and_absurd_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("config.toml");
    std::fs::write(
        &path,
        "[llm]\nbase_url = \"http://127.0.0.1:9/v1\"\ncall_timeout = 42\n",
    )
    .unwrap();
    let none = Overrides::default();
    let base = [("PDDL_FORGE_BASE_URL", "http://127.0.0.1:9/v1")];
    assert_eq!(
        resolve(&none, &env(&base), None).unwrap().call_timeout,
        DEFAULT_CALL_TIMEOUT
    );
    assert_eq!(
        resolve(&none, &env(&[]), Some(&path)).unwrap().call_timeout,
        Duration::from_secs(42)
    );
    let with_env = env(&[("PDDL_FORGE_CALL_TIMEOUT", "7.5")]);
    assert_eq!(
        resolve(&none, &with_env, Some(&path)).unwrap().call_timeout,
        Duration::from_millis(7500)
    );
    let flag = Overrides {
        call_timeout: Some(Duration::from_secs(3)),
        ..Overrides::default()
    };
    assert_eq!(
        resolve(&flag, &with_env, Some(&path)).unwrap().call_timeout,
        Duration::from_secs(3)
    );
    for bad in ["1e300", "-1", "0", "NaN", "inf"] {
        let e = resolve(
            &none,
            &env(&[("PDDL_FORGE_CALL_TIMEOUT", bad), base[0]]),
            None,
        );
        assert!(
            matches!(&e, Err(LlmError::Config(m)) if m.contains("PDDL_FORGE_CALL_TIMEOUT")),
            "{bad}: {e:?}"
        );
    }
    std::fs::write(
        &path,
        "[llm]\nbase_url = \"http://127.0.0.1:9/v1\"\ncall_timeout = 1e300\n",
    )
    .unwrap();
    let e = resolve(&none, &env(&[]), Some(&path));
    assert!(
        matches!(&e, Err(LlmError::Config(m)) if m.contains("[llm].call_timeout")),
        "{e:?}"
    );
}

#[cfg(unix)]
#[test]
fn a_key_file_others_can_read_gets_a_warning() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("config.toml");
    let set_mode =
        |mode: u32| std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
    std::fs::write(&path, "[llm]\napi_key = \"sk-file-key\"\n").unwrap();
    for mode in [0o644, 0o640, 0o604] {
        set_mode(mode);
        let s = resolve(&Overrides::default(), &env(&[]), Some(&path)).unwrap();
        assert_eq!(s.warnings.len(), 1, "{mode:o}");
        let w = &s.warnings[0];
        assert!(w.contains(&path.display().to_string()), "{w}");
        assert!(w.contains(&format!("chmod 600 {}", path.display())), "{w}");
        assert!(!w.contains("sk-file-key"), "{w}");
    }
    set_mode(0o600);
    let s = resolve(&Overrides::default(), &env(&[]), Some(&path)).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // No key in the file: nothing to protect.
    std::fs::write(&path, "[llm]\nmodel = \"m\"\n").unwrap();
    set_mode(0o644);
    let s = resolve(&Overrides::default(), &env(&[]), Some(&path)).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

/// A live engine run against `server` with a 2,000-byte reply cap and `max_attempts` per call.
async fn live_run(
    server: &MockServer,
    max_iterations: usize,
    max_attempts: u32,
) -> (tempfile::TempDir, Engine) {
    let mut s = settings(&server.base);
    s.max_reply_bytes = 2000;
    s.retry.max_attempts = max_attempts;
    let dir = tempfile::tempdir().unwrap();
    let opts = EngineOptions {
        config: RunConfig {
            max_iterations,
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    };
    let backend = Backend::Live(Provider::from_settings(&s).unwrap());
    let e = Engine::start(dir.path(), backend, opts, "carry balls", None).unwrap();
    (dir, e)
}

fn prompt(server: &MockServer, i: usize) -> String {
    let body = server.requests()[i].json();
    body["messages"]
        .as_array()
        .and_then(|m| m.last())
        .and_then(|m| m["content"].as_str())
        .unwrap()
        .to_string()
}

#[tokio::test]
async fn oversized_and_empty_replies_are_fed_back_not_run_failures() {
    let server = MockServer::start(vec![
        Reply::openai_stream(&"x".repeat(2500)),
        Reply::openai_stream(""),
        Reply::openai_stream(PLAN),
        Reply::openai_stream(&format!("{{\"domain\": \"{}\"}}", "y".repeat(2500))),
        Reply::openai_stream(CLEAN),
    ])
    .await;
    let (dir, mut e) = live_run(&server, 15, 1).await;
    let r = e.run().await.unwrap();
    assert!(r.completed, "{}", r.reason);
    assert_eq!(e.state().plan_text.as_deref(), Some(PLAN));
    assert_eq!(server.requests().len(), 5);
    assert!(
        prompt(&server, 1).contains("could not be used: it went over the 2000-byte reply limit"),
        "{}",
        prompt(&server, 1)
    );
    assert!(prompt(&server, 2).contains("could not be used: it was empty"));
    assert!(!prompt(&server, 3).contains("could not be used"));
    assert!(
        prompt(&server, 4).contains("cut off after 2000 bytes"),
        "{}",
        prompt(&server, 4)
    );

    // The journal keeps what arrived, up to the cap, and says it was cut off.
    let events = util::journal_events(dir.path());
    let cut: Vec<(usize, usize)> = events
        .iter()
        .filter_map(|e| match e {
            Event::ResponseReceived {
                text,
                cut_off_at: Some(limit),
                ..
            } => Some((text.len(), *limit)),
            _ => None,
        })
        .collect();
    assert_eq!(cut, vec![(2000, 2000), (2000, 2000)]);
    assert!(events.iter().any(|e| matches!(
        e,
        Event::ModelProposed { model: None, raw: Some(raw), .. } if raw.starts_with("{\"domain\": \"yyy")
    )));
    assert!(!events.iter().any(|e| matches!(e, Event::LlmFailed { .. })));
}

#[tokio::test]
async fn an_oversized_reply_after_a_retry_records_its_attempts_and_known_tokens() {
    // Step 1 twice: each time a retryable 503, then a reply over the cap. The first is one JSON body
    // whose usage says 70 + 30 tokens; the second is a stream cut off before its usage chunk.
    let busy = || Reply::full(503, &[], "{\"error\":{\"message\":\"busy\"}}");
    let body = json!({"id": "c1", "model": "gpt-mock",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": "x".repeat(2500)},
            "finish_reason": "stop"}],
        "usage": {"prompt_tokens": 70, "completion_tokens": 30, "total_tokens": 100}});
    let server = MockServer::start(vec![
        busy(),
        Reply::json(200, &body),
        busy(),
        Reply::openai_stream(&"z".repeat(2500)),
        Reply::openai_stream(PLAN),
        Reply::openai_stream(CLEAN),
    ])
    .await;
    let (dir, mut e) = live_run(&server, 15, 3).await;
    let r = e.run().await.unwrap();
    assert!(r.completed, "{}", r.reason);
    assert_eq!(server.requests().len(), 6);
    // (attempts, input tokens, output tokens, cut off at)
    type Received = (u32, Option<u64>, Option<u64>, Option<usize>);
    let received: Vec<Received> = util::journal_events(dir.path())
        .iter()
        .filter_map(|e| match e {
            Event::ResponseReceived {
                attempts,
                input_tokens,
                output_tokens,
                cut_off_at,
                ..
            } => Some((*attempts, *input_tokens, *output_tokens, *cut_off_at)),
            _ => None,
        })
        .collect();
    assert_eq!(
        received,
        vec![
            (2, Some(70), Some(30), Some(2000)),
            // Cut off before the stream reported any usage: unknown, not 0.
            (2, None, None, Some(2000)),
            (1, Some(100), Some(50), None),
            (1, Some(100), Some(50), None),
        ]
    );
}

#[tokio::test]
async fn unusable_step_1_replies_are_bounded_by_the_iteration_limit() {
    let server = MockServer::start(vec![
        Reply::openai_stream(""),
        Reply::openai_stream("  \n"),
        Reply::openai_stream(PLAN),
    ])
    .await;
    let (_dir, mut e) = live_run(&server, 2, 1).await;
    let r = e.run().await.unwrap();
    assert!(!r.completed);
    assert!(
        r.reason
            .starts_with("no usable textual plan after 2 replies"),
        "{}",
        r.reason
    );
    assert_eq!(server.requests().len(), 2);
    assert!(e.state().plan_text.is_none());
}

#[tokio::test]
async fn a_refused_key_is_typed_and_run_says_to_fix_it_without_a_resume_hint() {
    for status in [401u16, 403] {
        let server = MockServer::start(vec![Reply::json(
            status,
            &json!({"error": {"message": "Incorrect API key provided", "type": "invalid_request_error"}}),
        )])
        .await;
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("s");
        let out = session.display().to_string();
        let base = format!("{}/v1", server.base);
        let o = tokio::task::spawn_blocking(move || {
            forge_openai(&["run", "--goal", "g", "--out", &out], &base, "sk-bad", &[])
        })
        .await
        .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("the provider refused the API key: fix it"),
            "{stderr}"
        );
        assert!(!stderr.contains("--resume"), "{stderr}");
        let events = util::journal_events(&session);
        assert!(events.iter().any(|e| matches!(
            e,
            Event::LlmFailed {
                kind: FailureKind::Auth,
                ..
            }
        )));
    }
}

#[test]
fn journals_from_before_these_fields_still_replay() {
    let failed: Event = serde_json::from_str(
        r#"{"event":"llm_failed","step":"plan","iteration":0,"error":"x","seconds":1.5}"#,
    )
    .unwrap();
    assert!(matches!(
        failed,
        Event::LlmFailed {
            kind: FailureKind::Other,
            ..
        }
    ));
    let received: Event = serde_json::from_str(
        r#"{"event":"response_received","step":"plan","iteration":0,"text":"t","input_tokens":1,"output_tokens":2,"seconds":0.5,"attempts":1}"#,
    )
    .unwrap();
    assert!(matches!(
        received,
        Event::ResponseReceived {
            cut_off_at: None,
            ..
        }
    ));
    let proposed: Event =
        serde_json::from_str(r#"{"event":"plan_text_proposed","text":"t","edited":false}"#)
            .unwrap();
    assert!(matches!(
        proposed,
        Event::PlanTextProposed { unusable: None, .. }
    ));
    // And new lines leave the new fields out when they say nothing.
    let line = serde_json::to_string(&failed).unwrap();
    assert!(!line.contains("kind"), "{line}");
}
