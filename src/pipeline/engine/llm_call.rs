//! One LLM call of the engine: the step's prompt is journaled, the reply streams to the UI, and the
//! reply (or the failure) is journaled and turned into a proposal. Bad output is never a run failure:
//! a reply over the size cap is journaled as far as it arrived and fed back like any unreadable reply,
//! and an empty or cut-off step-1 reply is fed back and step 1 asked again (bounded by the state).

use super::{cap, Command, Engine, EngineError, Progress, MAX_RAW};
use crate::diagnostic::{Code, Diagnostic};
use crate::llm::{schema::model_schema, ChatRequest, LlmError, Message};
use crate::pipeline::event::{Actor, Event, FailureKind, Origin, Step};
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
        // A wait before another attempt is said as it starts (the message line, stderr headless).
        let notices = self.progress.clone();
        let observer: crate::llm::retrying::RetryObserver = std::sync::Arc::new(move |r| {
            if let Some(tx) = &notices {
                let _ = tx.send(Progress::Notice(r.to_string()));
            }
        });
        let result = {
            let call = crate::llm::retrying::observe_retries(
                observer,
                self.backend
                    .complete(step, call, first_model, &req, on_delta, &self.cancel),
            );
            // A human's commands are heard while the call runs: a cancel drops the call (its request
            // is aborted); any other command waits until the call is over.
            tokio::pin!(call);
            loop {
                let commands = self.commands.as_mut();
                tokio::select! {
                    r = &mut call => break Some(r),
                    c = async {
                        match commands {
                            Some(rx) => rx.recv().await,
                            None => std::future::pending().await,
                        }
                    } => match c {
                        Some(Command::CancelCall) => break None,
                        // Refused at once rather than served after the call.
                        Some(c @ (Command::SendFeedback { .. }
                        | Command::ChooseSuite(_)
                        | Command::ChooseReference(_)
                        | Command::ChooseAlignment { .. })) => self.refuse_during_call(&c),
                        Some(other) => self.queued.push_back(other),
                        None => self.commands = None,
                    },
                }
            }
        };
        let Some(result) = result else {
            return self.record(Event::LlmCancelled {
                step,
                iteration,
                seconds: started.elapsed().as_secs_f64(),
                by: Actor::Human,
            });
        };
        match result {
            Err(LlmError::Cancelled) => Err(EngineError::Cancelled),
            // Output, not a failure: what arrived up to the cap is recorded and fed back.
            // Its tokens are those the provider reported before the cut (unknown where it had not).
            Err(LlmError::TooLarge {
                limit,
                partial,
                usage,
                attempts,
                ..
            }) => {
                self.record(Event::ResponseReceived {
                    step,
                    iteration,
                    text: partial,
                    input_tokens: usage.input_tokens,
                    output_tokens: usage.output_tokens,
                    seconds: started.elapsed().as_secs_f64(),
                    attempts,
                    cut_off_at: Some(limit),
                })?;
                self.process(step)
            }
            Err(e) => self.record(Event::LlmFailed {
                step,
                iteration,
                error: e.to_string(),
                seconds: started.elapsed().as_secs_f64(),
                kind: if e.is_auth() {
                    FailureKind::Auth
                } else {
                    FailureKind::Other
                },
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
                    cut_off_at: None,
                })?;
                self.process(step)
            }
        }
    }

    /// Turns the last received reply into a proposal (or, when it cannot be one, into the error
    /// that is fed back).
    pub(super) fn process(&mut self, step: Step) -> Result<(), EngineError> {
        let Some((_, text)) = self.state.unprocessed.clone() else {
            return Ok(());
        };
        let cut_off = self.state.unprocessed_cut_off;
        match (step, cut_off) {
            (Step::Plan, _) => {
                let unusable = match cut_off {
                    Some(limit) => Some(format!(
                        "it went over the {limit}-byte reply limit and was cut off; answer much more briefly"
                    )),
                    None if text.trim().is_empty() => Some("it was empty".to_string()),
                    None => None,
                };
                let text = match unusable {
                    Some(_) => cap(&text, MAX_RAW),
                    None => text,
                };
                self.record(Event::PlanTextProposed {
                    text,
                    edited: false,
                    unusable,
                })
            }
            (_, Some(limit)) => self.record(Event::ModelProposed {
                iteration: self.state.iterations,
                origin: Origin::Llm,
                model: None,
                raw: Some(cap(&text, MAX_RAW)),
                diagnostics: vec![cut_off_diagnostic(limit, text.len())],
                edits: Vec::new(),
            }),
            (_, None) => self.propose(&text, Origin::Llm),
        }
    }
}

/// Why a reply cut off at the size cap cannot be read as a model.
fn cut_off_diagnostic(limit: usize, kept: usize) -> Diagnostic {
    Diagnostic::new(
        Code::InvalidJson,
        "",
        format!(
            "The reply went over the {limit}-byte reply limit and was cut off after {kept} bytes, \
             so it cannot be read as a model."
        ),
        "Answer with the JSON model only, once, without repetition or commentary.",
    )
}
