//! The native Anthropic Messages API (`POST {base_url}/v1/messages`, headers `x-api-key` and
//! `anthropic-version: 2023-06-01`).
//!
//! `system` messages go to the top-level `system` field; `max_tokens` is required, so the settings'
//! default fills it in. The API has no schema-constrained output, so a requested JSON Schema is stated
//! in the system prompt ("reply with only a JSON object conforming to ...") and the reply is checked
//! by the model reader like any other. Streams: `message_start` (model, input usage),
//! `content_block_delta` with `text_delta`, `message_delta` (output usage, stop reason),
//! `message_stop` (the end), `ping` (ignored), and `error` events, which become errors.

use reqwest::header::{HeaderMap, HeaderName, HeaderValue};
use serde_json::{json, Value};

use super::chat::{ChatRequest, FinishReason, Role};
use super::config::ProviderSettings;
use super::error::LlmError;
use super::sse::SseEvent;
use super::transport::{self, Dialect, Endpoint, Reply, StreamState};

pub const API_VERSION: &str = "2023-06-01";
/// Used when neither the request nor the settings give `max_tokens` (the API requires it).
pub const DEFAULT_MAX_TOKENS: u32 = 8192;

#[derive(Debug)]
pub struct Anthropic {
    settings: ProviderSettings,
    http: reqwest::Client,
}

/// The instruction that replaces schema-constrained decoding on Anthropic.
pub fn schema_instruction(schema: &Value) -> String {
    format!(
        "Reply with only one JSON object, no prose and no code fences, that conforms to this JSON Schema:\n{schema}"
    )
}

impl Anthropic {
    pub fn new(settings: ProviderSettings) -> Result<Self, LlmError> {
        let http = transport::client(&settings)?;
        Ok(Anthropic { settings, http })
    }

    pub fn settings(&self) -> &ProviderSettings {
        &self.settings
    }
}

impl Endpoint for Anthropic {
    type Wire = AnthropicWire;
    const WIRE: AnthropicWire = AnthropicWire;

    fn parts(&self) -> (&reqwest::Client, &ProviderSettings) {
        (&self.http, &self.settings)
    }

    fn url(&self) -> String {
        let base = self.settings.base_url.trim_end_matches('/');
        let base = base.strip_suffix("/v1").unwrap_or(base);
        format!("{base}/v1/messages")
    }

    fn body(&self, req: &ChatRequest) -> Value {
        let mut system: Vec<String> = req.system.iter().cloned().collect();
        let mut messages = Vec::new();
        for m in &req.messages {
            match m.role {
                Role::System => system.push(m.content.clone()),
                Role::User | Role::Assistant => {
                    messages.push(json!({"role": m.role, "content": m.content}))
                }
            }
        }
        if let Some(schema) = &req.json_schema {
            system.push(schema_instruction(schema));
        }
        let max_tokens = req
            .max_tokens
            .or(self.settings.max_tokens)
            .unwrap_or(DEFAULT_MAX_TOKENS);
        let mut body = json!({
            "model": self.settings.model,
            "max_tokens": max_tokens,
            "messages": messages,
            "stream": req.stream,
        });
        if !system.is_empty() {
            body["system"] = json!(system.join("\n\n"));
        }
        if let Some(t) = req.temperature {
            body["temperature"] = json!(t);
        }
        body
    }

    fn headers(&self) -> Result<HeaderMap, LlmError> {
        let mut h = HeaderMap::new();
        h.insert(
            HeaderName::from_static("anthropic-version"),
            HeaderValue::from_static(API_VERSION),
        );
        if let Some(v) = transport::key_header(&self.settings, str::to_string)? {
            h.insert(HeaderName::from_static("x-api-key"), v);
        }
        Ok(h)
    }
}

/// The Anthropic Messages reply format.
pub(crate) struct AnthropicWire;

fn count(v: &Value, key: &str) -> Option<u64> {
    v.get("usage")
        .and_then(|u| u.get(key))
        .and_then(Value::as_u64)
}

impl Dialect for AnthropicWire {
    const NAME: &'static str = "anthropic";

    fn parse_body(&self, body: &Value) -> Result<Reply, LlmError> {
        let content = body
            .get("content")
            .and_then(Value::as_array)
            .ok_or_else(|| LlmError::BadResponse {
                provider: Self::NAME,
                message: "no content array in the reply".into(),
            })?;
        let text: String = content
            .iter()
            .filter(|b| b.get("type").and_then(Value::as_str) == Some("text"))
            .filter_map(|b| b.get("text").and_then(Value::as_str))
            .collect();
        let mut reply = Reply {
            text,
            ..Reply::default()
        };
        reply.usage.input_tokens = count(body, "input_tokens");
        reply.usage.output_tokens = count(body, "output_tokens");
        reply.finish_reason = body
            .get("stop_reason")
            .and_then(Value::as_str)
            .map(FinishReason::from_wire);
        reply.model = body
            .get("model")
            .and_then(Value::as_str)
            .map(str::to_string);
        Ok(reply)
    }

    fn on_event(&self, ev: &SseEvent, st: &mut StreamState) -> Result<Option<String>, LlmError> {
        if ev.data.trim().is_empty() {
            return Ok(None);
        }
        let v: Value = serde_json::from_str(&ev.data).map_err(|e| LlmError::BadResponse {
            provider: Self::NAME,
            message: format!("stream event is not JSON ({e}): {:.200}", ev.data),
        })?;
        // The event name is repeated in the data's `type`; prefer the SSE field when present.
        let kind = ev
            .event
            .as_deref()
            .or_else(|| v.get("type").and_then(Value::as_str))
            .unwrap_or("");
        match kind {
            "message_start" => {
                let m = &v["message"];
                st.model = m.get("model").and_then(Value::as_str).map(str::to_string);
                st.usage.input_tokens = count(m, "input_tokens");
                if let Some(n) = count(m, "output_tokens") {
                    st.usage.output_tokens = Some(n);
                }
                Ok(None)
            }
            "content_block_delta" => {
                let d = &v["delta"];
                match d.get("type").and_then(Value::as_str) {
                    Some("text_delta") => {
                        Ok(d.get("text").and_then(Value::as_str).map(str::to_string))
                    }
                    _ => Ok(None), // thinking / tool-input deltas carry no reply text
                }
            }
            "message_delta" => {
                if let Some(r) = v["delta"].get("stop_reason").and_then(Value::as_str) {
                    st.finish_reason = Some(FinishReason::from_wire(r));
                }
                if let Some(n) = count(&v, "output_tokens") {
                    st.usage.output_tokens = Some(n);
                }
                if let Some(n) = count(&v, "input_tokens") {
                    st.usage.input_tokens = Some(n);
                }
                Ok(None)
            }
            "message_stop" => {
                st.done = true;
                Ok(None)
            }
            "error" => Err(LlmError::Provider {
                provider: Self::NAME,
                message: transport::embedded_error(&v).unwrap_or_else(|| v.to_string()),
            }),
            // ping, content_block_start, content_block_stop, and event types added later.
            _ => Ok(None),
        }
    }
}
