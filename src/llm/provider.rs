//! The provider abstraction the pipeline calls: [`ChatRequest`] in, streamed text deltas out through a
//! callback, [`ChatResponse`] (text, usage, duration, attempts) at the end.
//!
//! [`Provider`] is an enum, one variant per wire protocol. To add a backend (the scripted `Demo`
//! provider, say) add a variant, a match arm in [`Provider::complete`] and [`Provider::model`], and a
//! case in [`Provider::from_settings`] — nothing else depends on the set of variants.

use std::time::Duration;

use serde::Serialize;
use tokio_util::sync::CancellationToken;

use super::anthropic::Anthropic;
use super::config::{ProviderKind, ProviderSettings};
use super::error::LlmError;
use super::openai::OpenAi;

/// Who says a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    System,
    User,
    Assistant,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Message {
    pub role: Role,
    pub content: String,
}

impl Message {
    pub fn user(content: impl Into<String>) -> Self {
        Message {
            role: Role::User,
            content: content.into(),
        }
    }
    pub fn assistant(content: impl Into<String>) -> Self {
        Message {
            role: Role::Assistant,
            content: content.into(),
        }
    }
}

/// One chat completion request, provider-neutral.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ChatRequest {
    /// The system prompt (OpenAI: a leading `system` message; Anthropic: the `system` field).
    pub system: Option<String>,
    pub messages: Vec<Message>,
    /// Constrain the reply to this JSON Schema. OpenAI-compatible servers get it as
    /// `response_format: json_schema`; Anthropic has no such field, so it is stated in the system prompt.
    pub json_schema: Option<serde_json::Value>,
    /// Reply length limit in tokens; `None`: the settings' default (Anthropic requires one).
    pub max_tokens: Option<u32>,
    pub temperature: Option<f32>,
    /// Ask for a streamed reply (text deltas go to `on_delta` as they arrive).
    pub stream: bool,
}

/// Token counts as the provider reported them (`None` when it did not: never a guessed 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Usage {
    pub input_tokens: Option<u64>,
    pub output_tokens: Option<u64>,
}

impl Usage {
    /// Counts a provider reported.
    pub fn reported(input_tokens: u64, output_tokens: u64) -> Usage {
        Usage {
            input_tokens: Some(input_tokens),
            output_tokens: Some(output_tokens),
        }
    }
}

/// Why the model stopped, normalised across providers.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub enum FinishReason {
    /// A natural end (OpenAI `stop`, Anthropic `end_turn` / `stop_sequence`).
    Stop,
    /// The token limit was hit: the reply is probably cut off (OpenAI `length`, Anthropic `max_tokens`).
    Length,
    /// Anything else, verbatim (`content_filter`, `tool_calls`, `refusal`, ...).
    Other(String),
}

impl FinishReason {
    pub fn from_wire(s: &str) -> Self {
        match s {
            "stop" | "end_turn" | "stop_sequence" => FinishReason::Stop,
            "length" | "max_tokens" => FinishReason::Length,
            other => FinishReason::Other(other.to_string()),
        }
    }
}

/// A finished call.
#[derive(Clone, Debug, PartialEq)]
pub struct ChatResponse {
    pub text: String,
    pub usage: Usage,
    /// Wall time of the whole call, retries and their waits included.
    pub duration: Duration,
    /// `None` when the provider did not say.
    pub finish_reason: Option<FinishReason>,
    /// The model that answered, as the provider named it (else the requested one).
    pub model: String,
    /// Attempts made (1 = no retry was needed).
    pub attempts: u32,
}

/// A configured LLM backend.
#[derive(Debug)]
pub enum Provider {
    /// Any OpenAI-compatible `/chat/completions` endpoint (OpenAI, Ollama `/v1`, vLLM, llama.cpp
    /// server, LM Studio, OpenRouter).
    OpenAi(OpenAi),
    /// The native Anthropic Messages API.
    Anthropic(Anthropic),
}

impl Provider {
    /// Builds the provider the settings name. `ProviderKind::Demo` is not built here (the pipeline
    /// owns the scripted demo backend): it gives a `Config` error.
    pub fn from_settings(settings: &ProviderSettings) -> Result<Provider, LlmError> {
        match settings.kind {
            ProviderKind::OpenAi => Ok(Provider::OpenAi(OpenAi::new(settings.clone())?)),
            ProviderKind::Anthropic => Ok(Provider::Anthropic(Anthropic::new(settings.clone())?)),
            ProviderKind::Demo => Err(LlmError::Config(
                "the demo provider is not an HTTP provider; build it in the pipeline".into(),
            )),
        }
    }

    /// Runs one completion. Text deltas are passed to `on_delta` as they arrive (once, whole, for a
    /// non-streamed reply). Failures before the first delta are retried per the settings' retry
    /// policy; once a delta has been delivered, a failure is returned as is. Cancelling `cancel`
    /// drops the request at once and returns [`LlmError::Cancelled`].
    pub async fn complete(
        &self,
        req: &ChatRequest,
        mut on_delta: impl FnMut(&str) + Send,
        cancel: &CancellationToken,
    ) -> Result<ChatResponse, LlmError> {
        match self {
            Provider::OpenAi(p) => p.complete(req, &mut on_delta, cancel).await,
            Provider::Anthropic(p) => p.complete(req, &mut on_delta, cancel).await,
        }
    }

    /// The API root requests go to.
    pub fn base_url(&self) -> &str {
        match self {
            Provider::OpenAi(p) => &p.settings().base_url,
            Provider::Anthropic(p) => &p.settings().base_url,
        }
    }

    /// The model name requests are sent with.
    pub fn model(&self) -> &str {
        match self {
            Provider::OpenAi(p) => &p.settings().model,
            Provider::Anthropic(p) => &p.settings().model,
        }
    }

    /// A short name for logs and the status line (`openai`, `anthropic`).
    pub fn name(&self) -> &'static str {
        match self {
            Provider::OpenAi(_) => "openai",
            Provider::Anthropic(_) => "anthropic",
        }
    }
}
