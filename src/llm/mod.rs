//! LLM access: prompt templates, the streaming wire protocol, and the HTTP providers.
//!
//! - `prompt` (templates) and `schema` (the model's JSON Schema for constrained output).
//! - `provider`: [`provider::Provider`] — what the pipeline calls, with `chat`'s values
//!   ([`chat::ChatRequest`], [`chat::ChatResponse`]); `openai` and `anthropic` speak the two wire
//!   protocols over `transport` (one completion for both, with retries, timeouts, size cap,
//!   cancellation) with `retry` (backoff, `Retry-After`) and `sse` (stream decoding).
//! - `config`: settings resolved from flags, environment and the config file; `secret`: API keys that
//!   never print; `error`: [`error::LlmError`].

pub mod anthropic;
pub mod chat;
pub mod config;
pub mod error;
pub mod openai;
pub mod prompt;
pub mod provider;
pub mod retry;
pub mod retrying;
pub mod schema;
pub mod secret;
pub mod sse;
mod transport;

pub use chat::{ChatRequest, ChatResponse, FinishReason, Message, Role, Usage};
pub use config::{Overrides, ProviderKind, ProviderSettings};
pub use error::LlmError;
pub use provider::Provider;
pub use secret::Secret;
pub use tokio_util::sync::CancellationToken;
