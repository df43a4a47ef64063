//! A chat call's values, provider-neutral: the request (system prompt, messages, schema, limits),
//! the reply (text, token usage, duration, why the model stopped, attempts). The providers and the
//! transport speak them; nothing here knows a wire protocol.

use std::time::Duration;

use serde::Serialize;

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
