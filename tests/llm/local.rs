//! Smoke test against a real OpenAI-compatible server (llama.cpp's, from
//! `../shared/tools/local-llm.sh start`). It is `#[ignore]`d, so `cargo test` lists it as ignored rather
//! than pretending it ran; run it with
//! `PDDL_FORGE_LOCAL_LLM=http://127.0.0.1:8089/v1 cargo test --test llm local:: -- --ignored`
//! (without the variable it fails and says so).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use pddl_forge::llm::{
    CancellationToken, ChatRequest, FinishReason, Message, Provider, ProviderKind, ProviderSettings,
};
use serde_json::json;

fn local() -> Option<Provider> {
    let base = std::env::var("PDDL_FORGE_LOCAL_LLM").ok();
    assert!(
        base.is_some(),
        "set PDDL_FORGE_LOCAL_LLM to the local server's base URL (see the module doc)"
    );
    let base = base?;
    let mut s = ProviderSettings::new(ProviderKind::OpenAi, base, "local");
    s.read_timeout = Duration::from_secs(120);
    s.retry.max_attempts = 2;
    Some(Provider::from_settings(&s).unwrap())
}

#[tokio::test]
#[ignore = "needs a real llama.cpp server: PDDL_FORGE_LOCAL_LLM=URL cargo test --test llm local:: -- --ignored"]
async fn real_server_streams_and_honours_a_schema() {
    let Some(p) = local() else {
        eprintln!("PDDL_FORGE_LOCAL_LLM is not set: skipped");
        return;
    };
    let cancel = CancellationToken::new();

    let req = ChatRequest {
        system: Some("You are terse.".into()),
        messages: vec![Message::user("Name one colour.")],
        max_tokens: Some(24),
        temperature: Some(0.0),
        stream: true,
        ..ChatRequest::default()
    };
    let mut streamed = String::new();
    let r = p
        .complete(&req, |d| streamed.push_str(d), &cancel)
        .await
        .unwrap();
    assert!(!r.text.is_empty());
    assert_eq!(streamed, r.text);
    assert!(
        r.usage.input_tokens > Some(0) && r.usage.output_tokens > Some(0),
        "{:?}",
        r.usage
    );
    assert!(r.finish_reason.is_some());

    let schema = json!({
        "type": "object",
        "additionalProperties": false,
        "required": ["colour", "count"],
        "properties": {"colour": {"type": "string", "maxLength": 20}, "count": {"type": "integer"}}
    });
    let req = ChatRequest {
        messages: vec![Message::user("Give a colour and a number as JSON.")],
        json_schema: Some(schema),
        max_tokens: Some(200),
        temperature: Some(0.0),
        stream: false,
        ..ChatRequest::default()
    };
    let r = p.complete(&req, |_| {}, &cancel).await.unwrap();
    assert_eq!(r.finish_reason, Some(FinishReason::Stop), "{}", r.text);
    let v: serde_json::Value = serde_json::from_str(&r.text).unwrap();
    assert!(v["colour"].is_string() && v["count"].is_i64(), "{v}");
}
