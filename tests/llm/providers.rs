//! The HTTP providers against a scripted local server speaking the real OpenAI and Anthropic wire
//! formats: streaming split at awkward bytes, retries and Retry-After, errors inside 200 replies,
//! cancellation, idle timeouts, the size cap, and API keys that never leak into errors.
#![allow(clippy::unwrap_used)]

use crate::llm_mock;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use llm_mock::{MockServer, Reply};
use pddl_forge::llm::schema::model_schema;
use pddl_forge::llm::{
    CancellationToken, ChatRequest, FinishReason, LlmError, Message, Provider, ProviderKind,
    ProviderSettings, Secret, Usage,
};
use serde_json::json;

const KEY: &str = "sk-test-SECRET-0123456789";

fn settings(kind: ProviderKind, base: &str) -> ProviderSettings {
    let base = match kind {
        ProviderKind::OpenAi => format!("{base}/v1"),
        _ => base.to_string(),
    };
    let mut s = ProviderSettings::new(kind, base, "test-model");
    s.api_key = Some(Secret::new(KEY));
    s.retry.base_delay = Duration::from_millis(10);
    s.retry.max_delay = Duration::from_millis(50);
    s.read_timeout = Duration::from_secs(10);
    s.connect_timeout = Duration::from_secs(2);
    s
}

fn request(stream: bool) -> ChatRequest {
    ChatRequest {
        system: Some("You write PDDL models.".into()),
        messages: vec![Message::user("Model a gripper robot.")],
        stream,
        ..ChatRequest::default()
    }
}

/// Runs a completion, collecting the deltas.
async fn run(
    p: &Provider,
    req: &ChatRequest,
) -> (Result<pddl_forge::llm::ChatResponse, LlmError>, Vec<String>) {
    let mut deltas = Vec::new();
    let r = p
        .complete(
            req,
            |d| deltas.push(d.to_string()),
            &CancellationToken::new(),
        )
        .await;
    (r, deltas)
}

fn openai_chunk(content: &str) -> String {
    let v = json!({"id": "c1", "object": "chat.completion.chunk", "model": "gpt-test",
        "choices": [{"index": 0, "delta": {"content": content}, "finish_reason": null}]});
    format!("data: {v}\n\n")
}

const OPENAI_TAIL: &str = concat!(
    "data: {\"id\":\"c1\",\"model\":\"gpt-test\",\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"stop\"}]}\n\n",
    "data: {\"id\":\"c1\",\"model\":\"gpt-test\",\"choices\":[],\"usage\":{\"prompt_tokens\":12,\"completion_tokens\":5,\"total_tokens\":17}}\n\n",
    "data: [DONE]\n\n"
);

/// Splits `s` at these byte offsets.
fn split_at(s: &str, cuts: &[usize]) -> Vec<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut prev = 0;
    for &c in cuts {
        out.push(b[prev..c].to_vec());
        prev = c;
    }
    out.push(b[prev..].to_vec());
    out
}

fn openai_success() -> Reply {
    Reply::json(
        200,
        &json!({"id": "c2", "object": "chat.completion", "model": "gpt-test",
            "choices": [{"index": 0, "message": {"role": "assistant", "content": "{\"domain\": \"x\"}"},
                         "finish_reason": "stop"}],
            "usage": {"prompt_tokens": 7, "completion_tokens": 3, "total_tokens": 10}}),
    )
}

#[tokio::test]
async fn openai_stream_split_mid_utf8_and_mid_event() {
    let role = "data: {\"id\":\"c1\",\"model\":\"gpt-test\",\"choices\":[{\"index\":0,\"delta\":{\"role\":\"assistant\",\"content\":\"\"},\"finish_reason\":null}]}\n\n";
    let stream = format!(
        ": keep-alive\n\n{role}{}{}{OPENAI_TAIL}",
        openai_chunk("Grüße "),
        openai_chunk("🤖 PDDL")
    );
    let u = stream.find('ü').unwrap();
    let robot = stream.find('🤖').unwrap();
    let done = stream.find("[DONE]").unwrap();
    // Inside ü, twice inside the 4-byte robot, inside a `data:` prefix, inside the [DONE] marker.
    let cuts = [u + 1, robot + 1, robot + 3, role.len() + 16, done + 3];
    let mut cuts = cuts.to_vec();
    cuts.sort();
    let server = MockServer::start(vec![Reply::sse(split_at(&stream, &cuts))]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();

    let (r, deltas) = run(&p, &request(true)).await;
    let r = r.unwrap();
    assert_eq!(r.text, "Grüße 🤖 PDDL");
    assert_eq!(deltas, vec!["Grüße ", "🤖 PDDL"]);
    assert_eq!(r.usage, Usage::reported(12, 5));
    assert_eq!(r.finish_reason, Some(FinishReason::Stop));
    assert_eq!(r.model, "gpt-test");
    assert_eq!(r.attempts, 1);

    let reqs = server.requests();
    assert_eq!(reqs.len(), 1);
    assert_eq!(reqs[0].method, "POST");
    assert_eq!(reqs[0].path, "/v1/chat/completions");
    assert_eq!(
        reqs[0].header("authorization"),
        Some(format!("Bearer {KEY}").as_str())
    );
    let body = reqs[0].json();
    assert_eq!(body["model"], "test-model");
    assert_eq!(body["stream"], true);
    assert_eq!(body["stream_options"]["include_usage"], true);
    assert_eq!(body["messages"][0]["role"], "system");
    assert_eq!(body["messages"][1]["content"], "Model a gripper robot.");
    assert!(body.get("response_format").is_none());
}

#[tokio::test]
async fn anthropic_stream_with_ping_and_usage() {
    let ev = |name: &str, data: serde_json::Value| format!("event: {name}\ndata: {data}\n\n");
    let stream = [
        ev("message_start", json!({"type": "message_start", "message": {"id": "msg_1", "type": "message",
            "role": "assistant", "model": "claude-test", "content": [], "stop_reason": null,
            "usage": {"input_tokens": 25, "output_tokens": 1}}})),
        ev("content_block_start", json!({"type": "content_block_start", "index": 0,
            "content_block": {"type": "text", "text": ""}})),
        ev("ping", json!({"type": "ping"})),
        ev("content_block_delta", json!({"type": "content_block_delta", "index": 0,
            "delta": {"type": "text_delta", "text": "{\"domain\":"}})),
        ev("content_block_delta", json!({"type": "content_block_delta", "index": 0,
            "delta": {"type": "text_delta", "text": " \"grüne Ä\"}"}})),
        ev("content_block_stop", json!({"type": "content_block_stop", "index": 0})),
        ev("message_delta", json!({"type": "message_delta",
            "delta": {"stop_reason": "end_turn", "stop_sequence": null}, "usage": {"output_tokens": 15}})),
        ev("message_stop", json!({"type": "message_stop"})),
    ]
    .concat();
    let a = stream.find('Ä').unwrap();
    let server = MockServer::start(vec![Reply::sse(split_at(&stream, &[40, a + 1]))]).await;
    let p = Provider::from_settings(&settings(ProviderKind::Anthropic, &server.base)).unwrap();
    let mut req = request(true);
    req.json_schema = Some(model_schema());
    req.temperature = Some(0.25);

    let (r, deltas) = run(&p, &req).await;
    let r = r.unwrap();
    assert_eq!(r.text, "{\"domain\": \"grüne Ä\"}");
    assert_eq!(deltas.len(), 2);
    assert_eq!(r.usage, Usage::reported(25, 15));
    assert_eq!(r.finish_reason, Some(FinishReason::Stop));
    assert_eq!(r.model, "claude-test");

    let reqs = server.requests();
    assert_eq!(reqs[0].path, "/v1/messages");
    assert_eq!(reqs[0].header("x-api-key"), Some(KEY));
    assert_eq!(reqs[0].header("anthropic-version"), Some("2023-06-01"));
    assert_eq!(reqs[0].header("authorization"), None);
    let body = reqs[0].json();
    assert_eq!(body["max_tokens"], 8192);
    assert_eq!(body["temperature"], 0.25);
    let system = body["system"].as_str().unwrap();
    assert!(system.starts_with("You write PDDL models."));
    assert!(system.contains("JSON Schema") && system.contains("\"additionalProperties\":false"));
    assert_eq!(body["messages"].as_array().unwrap().len(), 1);
    assert!(body.get("response_format").is_none());
}

#[tokio::test]
async fn anthropic_non_streaming() {
    let server = MockServer::start(vec![Reply::json(
        200,
        &json!({"id": "msg_2", "type": "message", "role": "assistant", "model": "claude-test",
            "content": [{"type": "text", "text": "hello "}, {"type": "text", "text": "there"}],
            "stop_reason": "max_tokens", "usage": {"input_tokens": 4, "output_tokens": 2}}),
    )])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::Anthropic, &server.base)).unwrap();
    let (r, deltas) = run(&p, &request(false)).await;
    let r = r.unwrap();
    assert_eq!(r.text, "hello there");
    assert_eq!(deltas, vec!["hello there"]);
    assert_eq!(r.finish_reason, Some(FinishReason::Length));
    assert_eq!(r.usage, Usage::reported(4, 2));
}

#[tokio::test]
async fn rate_limit_retry_after_is_honoured() {
    let limited = Reply::full(
        429,
        &[("Retry-After", "1"), ("Content-Type", "application/json")],
        r#"{"error":{"message":"Rate limit reached","type":"requests"}}"#,
    );
    let server = MockServer::start(vec![limited, openai_success()]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let t = Instant::now();
    let (r, _) = run(&p, &request(false)).await;
    let r = r.unwrap();
    assert!(
        t.elapsed() >= Duration::from_millis(990),
        "waited {:?}",
        t.elapsed()
    );
    assert!(t.elapsed() < Duration::from_secs(5));
    assert_eq!(r.attempts, 2);
    assert!(r.duration >= Duration::from_millis(990));
    assert_eq!(r.text, "{\"domain\": \"x\"}");
    assert_eq!(r.usage, Usage::reported(7, 3));
    assert_eq!(server.requests().len(), 2);
}

#[tokio::test]
async fn server_error_then_success() {
    let server = MockServer::start(vec![
        Reply::full(500, &[], "internal error"),
        Reply::full(503, &[("retry-after-ms", "20")], ""),
        openai_success(),
    ])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, _) = run(&p, &request(true)).await;
    assert_eq!(r.unwrap().attempts, 3);
}

#[tokio::test]
async fn retries_stop_at_max_attempts() {
    let server = MockServer::start(vec![
        Reply::full(502, &[], "bad gateway"),
        Reply::full(502, &[], "bad gateway"),
        openai_success(),
    ])
    .await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.retry.max_attempts = 2;
    let p = Provider::from_settings(&s).unwrap();
    let (r, _) = run(&p, &request(false)).await;
    match r {
        Err(LlmError::Http {
            status, message, ..
        }) => {
            assert_eq!(status, 502);
            assert_eq!(message, "bad gateway");
        }
        other => panic!("expected HTTP 502, got {other:?}"),
    }
    assert_eq!(server.requests().len(), 2);
}

#[tokio::test]
async fn unauthorized_is_not_retried_and_never_shows_the_key() {
    let body = format!(
        r#"{{"error":{{"message":"Incorrect API key provided: {KEY}. Find yours at the dashboard.","type":"invalid_request_error","code":"invalid_api_key"}}}}"#
    );
    let server = MockServer::start(vec![
        Reply::full(401, &[("Content-Type", "application/json")], &body),
        openai_success(),
    ])
    .await;
    let s = settings(ProviderKind::OpenAi, &server.base);
    let p = Provider::from_settings(&s).unwrap();
    let (r, deltas) = run(&p, &request(true)).await;
    let err = r.unwrap_err();
    match &err {
        LlmError::Http {
            status, message, ..
        } => {
            assert_eq!(*status, 401);
            assert!(
                message.starts_with("Incorrect API key provided: ***."),
                "{message}"
            );
        }
        other => panic!("expected HTTP 401, got {other:?}"),
    }
    assert!(deltas.is_empty());
    assert_eq!(server.requests().len(), 1, "401 must not be retried");
    // The key went out in the header, and shows up in no error or Debug output.
    assert_eq!(
        server.requests()[0].header("authorization"),
        Some(format!("Bearer {KEY}").as_str())
    );
    for text in [
        err.to_string(),
        format!("{err:?}"),
        format!("{p:?}"),
        format!("{s:?}"),
    ] {
        assert!(!text.contains(KEY), "key leaked: {text}");
        assert!(!text.contains("SECRET"), "key leaked: {text}");
    }
    assert!(format!("{s:?}").contains("api_key: Some(***)"));
}

#[tokio::test]
async fn client_errors_are_not_retried() {
    for status in [400u16, 403, 404, 422] {
        let server = MockServer::start(vec![
            Reply::json(
                status,
                &json!({"type": "error", "error": {"type": "invalid_request_error", "message": format!("bad {status}")}}),
            ),
            openai_success(),
        ])
        .await;
        let p = Provider::from_settings(&settings(ProviderKind::Anthropic, &server.base)).unwrap();
        let (r, _) = run(&p, &request(false)).await;
        match r {
            Err(LlmError::Http {
                status: s, message, ..
            }) => {
                assert_eq!(s, status);
                assert_eq!(message, format!("bad {status} (invalid_request_error)"));
            }
            other => panic!("expected HTTP {status}, got {other:?}"),
        }
        assert_eq!(server.requests().len(), 1);
    }
}

#[tokio::test]
async fn stream_dropped_after_text_is_an_error_without_retry() {
    let first = openai_chunk("half of ");
    let second = openai_chunk("the reply");
    let cut = &second.as_bytes()[..20];
    let server = MockServer::start(vec![
        Reply::sse_open(vec![first.into_bytes(), cut.to_vec()]).drop_connection(),
        openai_success(),
    ])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, deltas) = run(&p, &request(true)).await;
    match r {
        Err(LlmError::Stream { partial, .. }) => assert_eq!(partial, "half of "),
        other => panic!("expected a broken stream, got {other:?}"),
    }
    assert_eq!(deltas, vec!["half of "]);
    assert_eq!(
        server.requests().len(),
        1,
        "no retry once text was delivered"
    );
}

#[tokio::test]
async fn stream_dropped_before_any_text_is_retried() {
    let role = "data: {\"choices\":[{\"index\":0,\"delta\":{\"role\":\"assistant\"},\"finish_reason\":null}]}\n\n";
    let ok = format!("{}{OPENAI_TAIL}", openai_chunk("fine"));
    let server = MockServer::start(vec![
        Reply::sse_open(vec![role.as_bytes().to_vec()]).drop_connection(),
        Reply::sse(vec![ok.into_bytes()]),
    ])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, deltas) = run(&p, &request(true)).await;
    let r = r.unwrap();
    assert_eq!((r.text.as_str(), r.attempts), ("fine", 2));
    assert_eq!(deltas, vec!["fine"]);
}

#[tokio::test]
async fn stream_ending_without_end_marker_is_an_error() {
    let server = MockServer::start(vec![Reply::sse(vec![openai_chunk("cut").into_bytes()])]).await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.retry.max_attempts = 1;
    let p = Provider::from_settings(&s).unwrap();
    let (r, _) = run(&p, &request(true)).await;
    assert!(
        matches!(&r, Err(LlmError::Stream { partial, message, .. }) if partial == "cut" && message.contains("ended before")),
        "{r:?}"
    );
}

#[tokio::test]
async fn garbage_json_in_a_200_body() {
    let server = MockServer::start(vec![
        Reply::full(
            200,
            &[("Content-Type", "application/json")],
            "{\"choices\": [oops",
        ),
        openai_success(),
    ])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, _) = run(&p, &request(false)).await;
    match r {
        Err(LlmError::BadResponse { message, .. }) => {
            assert!(
                message.contains("not JSON") && message.contains("oops"),
                "{message}"
            )
        }
        other => panic!("expected a malformed reply, got {other:?}"),
    }
    assert_eq!(server.requests().len(), 1);

    // Garbage inside a stream event, too.
    let server = MockServer::start(vec![Reply::sse(vec![b"data: {nope\n\n".to_vec()])]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, _) = run(&p, &request(true)).await;
    assert!(matches!(r, Err(LlmError::BadResponse { .. })), "{r:?}");
}

#[tokio::test]
async fn error_object_inside_a_200_stream() {
    let err = "data: {\"error\":{\"message\":\"The server had an error while processing your request.\",\"type\":\"server_error\"}}\n\n";
    let server = MockServer::start(vec![Reply::sse(vec![
        openai_chunk("partial").into_bytes(),
        err.as_bytes().to_vec(),
    ])])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, _) = run(&p, &request(true)).await;
    match r {
        Err(LlmError::Provider { message, .. }) => assert_eq!(
            message,
            "The server had an error while processing your request. (server_error)"
        ),
        other => panic!("expected a provider error, got {other:?}"),
    }

    let anthropic_err = "event: error\ndata: {\"type\":\"error\",\"error\":{\"type\":\"overloaded_error\",\"message\":\"Overloaded\"}}\n\n";
    let server = MockServer::start(vec![Reply::sse(vec![anthropic_err.as_bytes().to_vec()])]).await;
    let p = Provider::from_settings(&settings(ProviderKind::Anthropic, &server.base)).unwrap();
    let (r, _) = run(&p, &request(true)).await;
    match r {
        Err(LlmError::Provider { message, .. }) => {
            assert_eq!(message, "Overloaded (overloaded_error)")
        }
        other => panic!("expected a provider error, got {other:?}"),
    }
}

#[tokio::test]
async fn cancellation_mid_stream_returns_promptly() {
    let server = MockServer::start(vec![Reply::sse_open(vec![
        openai_chunk("first").into_bytes()
    ])
    .hang()])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let token = CancellationToken::new();
    let cancelled_at = Arc::new(Mutex::new(None));
    let (t2, at2) = (token.clone(), cancelled_at.clone());
    let r = p
        .complete(
            &request(true),
            move |_| {
                *at2.lock().unwrap() = Some(Instant::now());
                t2.cancel();
            },
            &token,
        )
        .await;
    assert!(matches!(r, Err(LlmError::Cancelled)), "{r:?}");
    let at = cancelled_at.lock().unwrap().expect("a delta arrived");
    assert!(at.elapsed() < Duration::from_millis(500));

    // Cancelled while waiting for the reply headers, from another task.
    let server = MockServer::start(vec![Reply::silent()]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let token = CancellationToken::new();
    let t2 = token.clone();
    tokio::spawn(async move {
        tokio::time::sleep(Duration::from_millis(100)).await;
        t2.cancel();
    });
    let t = Instant::now();
    let r = p.complete(&request(true), |_| {}, &token).await;
    assert!(matches!(r, Err(LlmError::Cancelled)), "{r:?}");
    assert!(t.elapsed() < Duration::from_secs(2));
}

#[tokio::test]
async fn cancellation_during_backoff() {
    let server = MockServer::start(vec![Reply::full(429, &[("Retry-After", "30")], "")]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let token = CancellationToken::new();
    let t2 = token.clone();
    tokio::spawn(async move {
        tokio::time::sleep(Duration::from_millis(200)).await;
        t2.cancel();
    });
    let t = Instant::now();
    let r = p.complete(&request(false), |_| {}, &token).await;
    assert!(matches!(r, Err(LlmError::Cancelled)), "{r:?}");
    assert!(t.elapsed() < Duration::from_secs(2));
}

#[tokio::test]
async fn idle_read_timeout() {
    // Silent mid-stream after text: a timeout, not retried.
    let server = MockServer::start(vec![
        Reply::sse_open(vec![openai_chunk("slow").into_bytes()]).hang(),
        openai_success(),
    ])
    .await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.read_timeout = Duration::from_millis(300);
    let p = Provider::from_settings(&s).unwrap();
    let t = Instant::now();
    let (r, deltas) = run(&p, &request(true)).await;
    assert!(matches!(r, Err(LlmError::Timeout { .. })), "{r:?}");
    assert!(t.elapsed() >= Duration::from_millis(300) && t.elapsed() < Duration::from_secs(3));
    assert_eq!(deltas, vec!["slow"]);
    assert_eq!(server.requests().len(), 1);

    // No headers at all: timed out, and retried since nothing was delivered.
    let server = MockServer::start(vec![Reply::silent(), Reply::silent()]).await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.read_timeout = Duration::from_millis(200);
    s.retry.max_attempts = 2;
    let p = Provider::from_settings(&s).unwrap();
    let (r, _) = run(&p, &request(false)).await;
    let err = r.unwrap_err();
    assert!(matches!(err, LlmError::Timeout { .. }), "{err:?}");
    assert!(err.to_string().contains("0.2 s"), "{err}");
    assert_eq!(server.requests().len(), 2);
}

#[tokio::test]
async fn structured_output_request_carries_the_schema() {
    let server = MockServer::start(vec![openai_success()]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let mut req = request(false);
    req.json_schema = Some(model_schema());
    req.max_tokens = Some(2048);
    let (r, _) = run(&p, &req).await;
    assert_eq!(r.unwrap().text, "{\"domain\": \"x\"}");
    let body = server.requests()[0].json();
    assert_eq!(body["response_format"]["type"], "json_schema");
    assert_eq!(
        body["response_format"]["json_schema"]["schema"],
        model_schema()
    );
    assert_eq!(body["response_format"]["json_schema"]["strict"], true);
    assert!(body["response_format"]["json_schema"]["name"].is_string());
    assert_eq!(body["max_tokens"], 2048);
    assert_eq!(body["stream"], false);
    assert!(body.get("stream_options").is_none());
    assert!(body.get("temperature").is_none());
}

#[tokio::test]
async fn replies_over_the_cap_are_cut_off() {
    let stream = format!(
        "{}{}{OPENAI_TAIL}",
        openai_chunk("0123456789"),
        openai_chunk("abcdefghijklmnop")
    );
    let server = MockServer::start(vec![Reply::sse(vec![stream.into_bytes()])]).await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.max_reply_bytes = 16;
    let p = Provider::from_settings(&s).unwrap();
    let (r, deltas) = run(&p, &request(true)).await;
    match r {
        Err(LlmError::TooLarge { limit, partial, .. }) => {
            assert_eq!(limit, 16);
            assert_eq!(partial, "0123456789abcdef");
        }
        other => panic!("expected the cap, got {other:?}"),
    }
    assert_eq!(deltas, vec!["0123456789"]);

    // A non-streamed body far over the cap is not read to the end.
    let huge = format!(
        "{{\"choices\":[{{\"message\":{{\"content\":\"{}\"}}}}]}}",
        "x".repeat(200_000)
    );
    let server = MockServer::start(vec![Reply::full(200, &[], &huge)]).await;
    let mut s = settings(ProviderKind::OpenAi, &server.base);
    s.max_reply_bytes = 1000;
    let p = Provider::from_settings(&s).unwrap();
    let (r, _) = run(&p, &request(false)).await;
    assert!(
        matches!(r, Err(LlmError::TooLarge { limit: 1000, .. })),
        "{r:?}"
    );
}

#[tokio::test]
async fn a_json_reply_to_a_stream_request_is_accepted() {
    // Some servers ignore `stream: true` and answer with one JSON body.
    let server = MockServer::start(vec![openai_success()]).await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let (r, deltas) = run(&p, &request(true)).await;
    assert_eq!(r.unwrap().text, "{\"domain\": \"x\"}");
    assert_eq!(deltas, vec!["{\"domain\": \"x\"}"]);
}

#[tokio::test]
async fn connection_refused_is_retried_then_reported() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    drop(listener);
    let mut s = settings(ProviderKind::OpenAi, &base);
    s.retry.max_attempts = 3;
    let p = Provider::from_settings(&s).unwrap();
    let t = Instant::now();
    let (r, _) = run(&p, &request(true)).await;
    match r {
        Err(LlmError::Connect { url, message, .. }) => {
            assert!(url.ends_with("/v1/chat/completions"));
            assert!(!message.is_empty());
        }
        other => panic!("expected a connection error, got {other:?}"),
    }
    assert!(t.elapsed() < Duration::from_secs(3));
}

#[tokio::test]
async fn calls_run_on_spawned_tasks() {
    // The pipeline runs calls on their own tasks and forwards deltas over a channel.
    let stream = format!("{}{OPENAI_TAIL}", openai_chunk("spawned"));
    let server = MockServer::start(vec![Reply::sse(vec![stream.into_bytes()])]).await;
    let p =
        Arc::new(Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap());
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<String>();
    let task = tokio::spawn(async move {
        let token = CancellationToken::new();
        p.complete(
            &request(true),
            move |d| {
                let _ = tx.send(d.to_string());
            },
            &token,
        )
        .await
    });
    let r = task.await.unwrap().unwrap();
    assert_eq!(r.text, "spawned");
    assert_eq!(rx.recv().await.as_deref(), Some("spawned"));
}

#[tokio::test]
async fn a_retry_after_beyond_the_limit_is_not_waited_for() {
    let server = MockServer::start(vec![
        Reply::full(429, &[("Retry-After", "3600")], "slow down"),
        openai_success(),
    ])
    .await;
    let p = Provider::from_settings(&settings(ProviderKind::OpenAi, &server.base)).unwrap();
    let t = Instant::now();
    let (r, _) = run(&p, &request(false)).await;
    match r {
        Err(LlmError::Http {
            status, message, ..
        }) => {
            assert_eq!(status, 429);
            assert!(
                message.contains("slow down") && message.contains("3600 s"),
                "{message}"
            );
        }
        other => panic!("expected HTTP 429, got {other:?}"),
    }
    assert!(t.elapsed() < Duration::from_secs(2));
    assert_eq!(server.requests().len(), 1);
}
