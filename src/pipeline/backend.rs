//! Where LLM replies come from: a live provider (OpenAI-compatible or Anthropic) or the offline
//! `demo` provider, which replays scripted replies shipped with the project and says so everywhere.

use super::event::Step;
use crate::llm::{
    CancellationToken, ChatRequest, ChatResponse, FinishReason, LlmError, Provider, ProviderKind,
    Usage,
};
use std::time::{Duration, Instant};

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/demo_scripts.rs"));
}

/// What the demo provider reports as its model, so no screen or file mistakes it for a live model.
pub const DEMO_MODEL: &str = "scripted replay (not a live model)";

/// The replies of one scripted run.
#[derive(Clone, Debug, Default)]
pub struct Script {
    pub plan: String,
    pub model: String,
    pub corrections: Vec<String>,
    pub feedback: Vec<String>,
}

impl Script {
    /// The script shipped for a scenario (see `src/pipeline/demo/README.md`).
    pub fn shipped(scenario: &str) -> Option<Script> {
        let (_, files) = embedded::SCRIPTS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(scenario))?;
        let mut s = Script::default();
        for (name, text) in files.iter() {
            let text = text.to_string();
            match name {
                n if n.starts_with("1-") => s.plan = text,
                n if n.starts_with("2-") => s.model = text,
                n if n.starts_with("3-") => s.corrections.push(text),
                n if n.starts_with("4-") => s.feedback.push(text),
                _ => {}
            }
        }
        (!s.plan.is_empty() && !s.model.is_empty()).then_some(s)
    }

    /// Scenario names that have a shipped script.
    pub fn scenarios() -> Vec<&'static str> {
        embedded::SCRIPTS.iter().map(|(n, _)| *n).collect()
    }

    /// The reply for the `call`-th request of its kind (see `RunState::call_index`): step 2's first
    /// call gets the model; later step-2 calls and step-3 calls walk through the corrections.
    fn reply(&self, step: Step, call: usize, first_model: bool) -> &str {
        let pick =
            |v: &[String]| -> Option<usize> { (!v.is_empty()).then(|| call.min(v.len() - 1)) };
        match step {
            Step::Plan => &self.plan,
            Step::Model if first_model => &self.model,
            Step::Model | Step::Correct => {
                pick(&self.corrections).map_or(&self.model, |i| &self.corrections[i])
            }
            Step::Feedback | Step::Behaviour => match pick(&self.feedback) {
                Some(i) => &self.feedback[i],
                None => self.corrections.last().unwrap_or(&self.model),
            },
        }
    }
}

/// The offline provider: replays a script, streaming it in small chunks like a live model.
#[derive(Clone, Debug)]
pub struct Demo {
    pub script: Script,
    /// Pause between streamed chunks (0 in tests).
    pub chunk_delay: Duration,
}

impl Demo {
    pub fn new(script: Script) -> Demo {
        Demo {
            script,
            chunk_delay: Duration::from_millis(4),
        }
    }

    async fn complete(
        &self,
        step: Step,
        call: usize,
        first_model: bool,
        mut on_delta: impl FnMut(&str) + Send,
        cancel: &CancellationToken,
    ) -> Result<ChatResponse, LlmError> {
        let started = Instant::now();
        let text = self.script.reply(step, call, first_model).to_string();
        let mut rest = text.as_str();
        while !rest.is_empty() {
            if cancel.is_cancelled() {
                return Err(LlmError::Cancelled);
            }
            let mut cut = rest.len().min(48);
            while !rest.is_char_boundary(cut) {
                cut += 1;
            }
            on_delta(&rest[..cut]);
            rest = &rest[cut..];
            if !self.chunk_delay.is_zero() {
                tokio::select! {
                    _ = tokio::time::sleep(self.chunk_delay) => {}
                    _ = cancel.cancelled() => return Err(LlmError::Cancelled),
                }
            }
        }
        Ok(ChatResponse {
            text,
            // A scripted replay spends no tokens: that is known, not missing.
            usage: Usage::reported(0, 0),
            duration: started.elapsed(),
            finish_reason: Some(FinishReason::Stop),
            model: DEMO_MODEL.to_string(),
            attempts: 1,
        })
    }
}

/// The source of LLM replies for a run.
#[derive(Debug)]
pub enum Backend {
    Live(Provider),
    Demo(Demo),
}

impl Backend {
    /// Which provider this is.
    pub fn provider_kind(&self) -> ProviderKind {
        match self {
            Backend::Live(p) => p.kind(),
            Backend::Demo(_) => ProviderKind::Demo,
        }
    }
    pub fn provider_name(&self) -> &'static str {
        match self {
            Backend::Live(p) => p.name(),
            Backend::Demo(_) => "demo",
        }
    }
    pub fn model_name(&self) -> String {
        match self {
            Backend::Live(p) => p.model().to_string(),
            Backend::Demo(_) => DEMO_MODEL.to_string(),
        }
    }
    /// The API root of a live provider (recorded in the session, so a resume uses the same).
    pub fn base_url(&self) -> Option<String> {
        match self {
            Backend::Live(p) => Some(p.base_url().to_string()),
            Backend::Demo(_) => None,
        }
    }
    pub fn is_demo(&self) -> bool {
        matches!(self, Backend::Demo(_))
    }

    /// Sends one request. `call` is `RunState::call_index(step)` and `first_model` whether this is the
    /// run's first step-2 call (the demo uses them to pick the scripted reply).
    pub async fn complete(
        &self,
        step: Step,
        call: usize,
        first_model: bool,
        req: &ChatRequest,
        on_delta: impl FnMut(&str) + Send,
        cancel: &CancellationToken,
    ) -> Result<ChatResponse, LlmError> {
        match self {
            Backend::Live(p) => p.complete(req, on_delta, cancel).await,
            Backend::Demo(d) => d.complete(step, call, first_model, on_delta, cancel).await,
        }
    }
}
