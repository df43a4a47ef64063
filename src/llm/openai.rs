//! OpenAI-compatible chat completions (`POST {base_url}/chat/completions`): OpenAI itself, Ollama's
//! `/v1`, vLLM, the llama.cpp server, LM Studio, OpenRouter.
//!
//! Wire details: the system prompt is a leading `system` message; `max_tokens` (not OpenAI's newer
//! `max_completion_tokens`, which local servers ignore); a JSON Schema goes in
//! `response_format: {"type": "json_schema", "json_schema": {"name", "schema", "strict": true}}`, which
//! OpenAI and llama.cpp's server both honour (llama.cpp's own top-level `json_schema` field is not
//! sent: OpenAI rejects unknown fields). Streams ask for `stream_options.include_usage`, read text
//! from `choices[0].delta.content`, take usage from the final chunk (whose `choices` is empty), end
//! at `data: [DONE]`, and turn an `error` object inside the stream into an error.

use reqwest::header::{HeaderMap, AUTHORIZATION};
use serde_json::{json, Value};

use super::chat::{ChatRequest, FinishReason, Usage};
use super::config::ProviderSettings;
use super::error::LlmError;
use super::sse::SseEvent;
use super::transport::{self, Dialect, Endpoint, Reply, StreamState};

/// The schema's name in `response_format` (OpenAI requires one).
const SCHEMA_NAME: &str = "reply";

#[derive(Debug)]
pub struct OpenAi {
    settings: ProviderSettings,
    http: reqwest::Client,
}

impl OpenAi {
    pub fn new(settings: ProviderSettings) -> Result<Self, LlmError> {
        let http = transport::client(&settings)?;
        Ok(OpenAi { settings, http })
    }

    pub fn settings(&self) -> &ProviderSettings {
        &self.settings
    }
}

impl Endpoint for OpenAi {
    type Wire = OpenAiWire;
    const WIRE: OpenAiWire = OpenAiWire;

    fn parts(&self) -> (&reqwest::Client, &ProviderSettings) {
        (&self.http, &self.settings)
    }

    fn url(&self) -> String {
        format!(
            "{}/chat/completions",
            self.settings.base_url.trim_end_matches('/')
        )
    }

    fn body(&self, req: &ChatRequest) -> Value {
        let mut messages = Vec::new();
        if let Some(system) = &req.system {
            messages.push(json!({"role": "system", "content": system}));
        }
        for m in &req.messages {
            messages.push(json!({"role": m.role, "content": m.content}));
        }
        let mut body = json!({
            "model": self.settings.model,
            "messages": messages,
            "stream": req.stream,
        });
        if req.stream {
            body["stream_options"] = json!({"include_usage": true});
        }
        if let Some(n) = req.max_tokens.or(self.settings.max_tokens) {
            body["max_tokens"] = json!(n);
        }
        if let Some(t) = req.temperature {
            body["temperature"] = json!(t);
        }
        if let Some(schema) = &req.json_schema {
            body["response_format"] = json!({
                "type": "json_schema",
                "json_schema": {"name": SCHEMA_NAME, "schema": schema, "strict": true},
            });
        }
        body
    }

    fn headers(&self) -> Result<HeaderMap, LlmError> {
        let mut h = HeaderMap::new();
        if let Some(v) = transport::key_header(&self.settings, |key| format!("Bearer {key}"))? {
            h.insert(AUTHORIZATION, v);
        }
        Ok(h)
    }
}

/// The OpenAI chat-completions reply format.
pub(crate) struct OpenAiWire;

fn usage(v: &Value) -> Option<Usage> {
    let u = v.get("usage").filter(|u| u.is_object())?;
    let n = |k: &str| u.get(k).and_then(Value::as_u64);
    Some(Usage {
        input_tokens: n("prompt_tokens"),
        output_tokens: n("completion_tokens"),
    })
}

fn model(v: &Value) -> Option<String> {
    v.get("model")
        .and_then(Value::as_str)
        .filter(|m| !m.is_empty())
        .map(str::to_string)
}

fn finish(choice: &Value) -> Option<FinishReason> {
    choice
        .get("finish_reason")
        .and_then(Value::as_str)
        .map(FinishReason::from_wire)
}

impl Dialect for OpenAiWire {
    const NAME: &'static str = "openai";

    fn parse_body(&self, body: &Value) -> Result<Reply, LlmError> {
        let bad = |m: &str| LlmError::BadResponse {
            provider: Self::NAME,
            message: m.to_string(),
        };
        let choice = body
            .get("choices")
            .and_then(|c| c.get(0))
            .ok_or_else(|| bad("no choices[0] in the reply"))?;
        let message = choice
            .get("message")
            .ok_or_else(|| bad("no choices[0].message in the reply"))?;
        let text = match message.get("content") {
            Some(Value::String(s)) => s.clone(),
            Some(Value::Null) | None => match message.get("refusal").and_then(Value::as_str) {
                Some(r) => {
                    return Err(LlmError::Provider {
                        provider: Self::NAME,
                        message: format!("the model refused: {r}"),
                    })
                }
                None => String::new(),
            },
            Some(_) => return Err(bad("choices[0].message.content is not a string")),
        };
        Ok(Reply {
            text,
            usage: usage(body).unwrap_or_default(),
            finish_reason: finish(choice),
            model: model(body),
        })
    }

    fn on_event(&self, ev: &SseEvent, st: &mut StreamState) -> Result<Option<String>, LlmError> {
        let data = ev.data.trim();
        if data == "[DONE]" {
            st.done = true;
            return Ok(None);
        }
        if data.is_empty() {
            return Ok(None);
        }
        let v: Value = serde_json::from_str(data).map_err(|e| LlmError::BadResponse {
            provider: Self::NAME,
            message: format!("stream event is not JSON ({e}): {data:.200}"),
        })?;
        if let Some(message) = transport::embedded_error(&v) {
            return Err(LlmError::Provider {
                provider: Self::NAME,
                message,
            });
        }
        if let Some(u) = usage(&v) {
            st.usage = u;
        }
        if st.model.is_none() {
            st.model = model(&v);
        }
        let Some(choice) = v.get("choices").and_then(|c| c.get(0)) else {
            return Ok(None); // the usage-only final chunk
        };
        if let Some(f) = finish(choice) {
            st.finish_reason = Some(f);
        }
        Ok(choice
            .get("delta")
            .and_then(|d| d.get("content"))
            .and_then(Value::as_str)
            .map(str::to_string))
    }
}
