//! The provider the pipeline calls: [`ChatRequest`] in, streamed text deltas out through a callback,
//! [`ChatResponse`] (text, usage, duration, attempts) at the end (the types are `chat`'s).
//!
//! [`Provider`] is an enum, one variant per wire protocol. To add a backend (the scripted `Demo`
//! provider, say) add a variant, a match arm in [`Provider::complete`] and [`Provider::model`], and a
//! case in [`Provider::from_settings`] — nothing else depends on the set of variants.

use tokio_util::sync::CancellationToken;

use super::anthropic::Anthropic;
pub use super::chat::{ChatRequest, ChatResponse, FinishReason, Message, Role, Usage};
use super::config::{ProviderKind, ProviderSettings};
use super::error::LlmError;
use super::openai::OpenAi;
use super::transport;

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
            Provider::OpenAi(p) => transport::complete(p, req, &mut on_delta, cancel).await,
            Provider::Anthropic(p) => transport::complete(p, req, &mut on_delta, cancel).await,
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

    /// Which provider this is.
    pub fn kind(&self) -> ProviderKind {
        match self {
            Provider::OpenAi(_) => ProviderKind::OpenAi,
            Provider::Anthropic(_) => ProviderKind::Anthropic,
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
