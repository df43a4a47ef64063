//! One LLM call of the engine: the step's prompt is journaled, the reply streams to the UI, and the
//! reply (or the failure) is journaled and turned into a proposal.

use super::{Engine, EngineError, Progress};
use crate::llm::{schema::model_schema, ChatRequest, LlmError, Message};
use crate::pipeline::event::{Event, Origin, Step};
use crate::pipeline::prompts;

const SYSTEM: &str =
    "You are an expert in automated planning and PDDL. Follow the requested output format exactly.";

impl Engine {
    fn iteration_of(&self, step: Step) -> usize {
        match step {
            Step::Plan => 0,
            Step::Model if self.state.model_calls == 0 => 0,
            _ => self.state.iterations + 1,
        }
    }

    pub(super) async fn call(&mut self, step: Step) -> Result<(), EngineError> {
        let prompt = prompts::build(step, &self.state, self.opts.prompts_dir.as_deref())?;
        let iteration = self.iteration_of(step);
        self.record(Event::PromptSent {
            step,
            iteration,
            prompt: prompt.clone(),
        })?;
        let label = if iteration > 0 {
            format!("{} (iteration {iteration})", step.label())
        } else {
            step.label().to_string()
        };
        self.send(Progress::Working { what: label });
        let req = ChatRequest {
            system: Some(SYSTEM.to_string()),
            messages: vec![Message::user(prompt)],
            json_schema: (step != Step::Plan && self.opts.structured_output).then(model_schema),
            max_tokens: self.opts.max_tokens,
            temperature: self.opts.temperature,
            stream: true,
        };
        let call = self.state.call_index(step);
        let progress = self.progress.clone();
        let on_delta = move |t: &str| {
            if let Some(tx) = &progress {
                let _ = tx.send(Progress::Delta {
                    step,
                    text: t.to_string(),
                });
            }
        };
        let started = std::time::Instant::now();
        let first_model = step == Step::Model && self.state.model_calls == 0;
        let result = self
            .backend
            .complete(step, call, first_model, &req, on_delta, &self.cancel)
            .await;
        match result {
            Err(LlmError::Cancelled) => Err(EngineError::Cancelled),
            Err(e) => self.record(Event::LlmFailed {
                step,
                iteration,
                error: e.to_string(),
                seconds: started.elapsed().as_secs_f64(),
            }),
            Ok(resp) => {
                self.record(Event::ResponseReceived {
                    step,
                    iteration,
                    text: resp.text.clone(),
                    input_tokens: resp.usage.input_tokens,
                    output_tokens: resp.usage.output_tokens,
                    seconds: resp.duration.as_secs_f64(),
                    attempts: resp.attempts,
                })?;
                self.process(step)
            }
        }
    }

    /// Turns the last received reply into a proposal.
    pub(super) fn process(&mut self, step: Step) -> Result<(), EngineError> {
        let Some((_, text)) = self.state.unprocessed.clone() else {
            return Ok(());
        };
        match step {
            Step::Plan => self.record(Event::PlanTextProposed {
                text,
                edited: false,
            }),
            _ => self.propose(&text, Origin::Llm),
        }
    }
}
