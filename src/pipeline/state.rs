//! The run's state as a pure fold over journal events, and the pure decision of what to do next.
//! No I/O here: the engine performs the next action and journals its event; replaying the journal
//! rebuilds this state exactly (that is how `--resume` works).

use super::event::{Event, Origin, PlanSummary, Step, Verdict};
use crate::diagnostic::{has_errors, Diagnostic, Severity};
use crate::model::{read_model, Model};
use std::collections::BTreeMap;

/// Settings that shape the run's decisions.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Correction iterations allowed (the paper uses 15).
    pub max_iterations: usize,
    /// Apply deterministic repairs before spending an LLM call.
    pub repairs: bool,
    /// Feed step-4 findings back to the LLM (the paper's future work).
    pub reachability_feedback: bool,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            max_iterations: 15,
            repairs: false,
            reachability_feedback: false,
        }
    }
}

/// The accepted model of the run, with its diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct Current {
    pub model: Model,
    pub json: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl Current {
    pub fn errors(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }
}

/// A proposal waiting for a decision.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    PlanText(String),
    Model {
        iteration: usize,
        origin: Origin,
        current: Box<Current>,
    },
}

/// One proposal in the iteration timeline (what the TUI steps through).
#[derive(Clone, Debug, PartialEq)]
pub struct Iteration {
    pub iteration: usize,
    pub origin: Origin,
    /// Canonical JSON, or `None` for an unreadable reply.
    pub json: Option<String>,
    pub raw: Option<String>,
    pub diagnostics: Vec<Diagnostic>,
    pub errors: usize,
    pub warnings: usize,
    /// `Some(true)` accepted, `Some(false)` rejected, `None` undecided (or unreadable).
    pub accepted: Option<bool>,
}

/// Seconds and tokens of one LLM call.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CallStat {
    pub step: Option<Step>,
    pub seconds: f64,
    pub input_tokens: u64,
    pub output_tokens: u64,
    pub failed: bool,
}

/// What the engine should do next.
#[derive(Clone, Debug, PartialEq)]
pub enum Next {
    /// Ask the LLM for this step.
    Call(Step),
    /// Ask the reviewer (or accept automatically) about the pending proposal.
    Review,
    /// Apply deterministic repairs to the current model.
    Repair,
    /// Compile, plan and analyse the current model.
    Plan,
    /// Turn a received reply into a proposal (a run killed between the two resumes here).
    Process(Step),
    /// Stop; `completed` as in the paper's metric (zero errors within the limit).
    Finish { completed: bool, reason: String },
    /// The run has finished.
    Done,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunState {
    pub goal: String,
    pub scenario: Option<String>,
    pub provider: String,
    pub model_name: String,
    pub max_iterations: usize,
    pub repairs: bool,
    pub reachability_feedback: bool,
    pub started: bool,
    pub plan_text: Option<String>,
    pub current: Option<Current>,
    pub pending: Option<Pending>,
    /// Correction iterations used (LLM calls of steps 3 and 4, and repeated step-2 calls).
    pub iterations: usize,
    /// Step-2 calls made.
    pub model_calls: usize,
    pub timeline: Vec<Iteration>,
    /// Errors of the first model that could be read (the paper's "initial error count").
    pub initial_errors: Option<usize>,
    pub initial_diagnostics: Vec<Diagnostic>,
    /// The last LLM reply that could not be used, with why: fed back in the next correction.
    pub unreadable: Option<(String, Vec<Diagnostic>)>,
    /// A reviewer's note for the next prompt, and whether to ask again even without errors.
    pub note: Option<String>,
    pub ask_again: bool,
    /// Whether repairs were already tried on the current model.
    pub repaired_current: bool,
    pub calls: Vec<CallStat>,
    pub plan: Option<PlanSummary>,
    pub feedback_rounds: usize,
    pub llm_failure: Option<String>,
    pub finished: Option<(bool, String)>,
    /// The step whose prompt was sent last and whose reply has not arrived.
    pub in_flight: Option<(Step, usize)>,
    /// A reply received but not yet turned into a proposal.
    pub unprocessed: Option<(Step, String)>,
}

/// Feedback rounds allowed after a model is clean (each also counts as an iteration).
pub const MAX_FEEDBACK_ROUNDS: usize = 3;

fn current_from_json(json: &str, diagnostics: &[Diagnostic]) -> Option<Current> {
    let model = read_model(json).model?;
    Some(Current {
        model,
        json: json.to_string(),
        diagnostics: diagnostics.to_vec(),
    })
}

impl RunState {
    /// Replays events from the start.
    pub fn replay<'a>(events: impl IntoIterator<Item = &'a Event>) -> RunState {
        let mut s = RunState::default();
        for e in events {
            s.apply(e);
        }
        s
    }

    /// Folds one event into the state. Pure and total: a journal from any version of the engine
    /// replays without panicking (unknown situations are ignored).
    pub fn apply(&mut self, e: &Event) {
        match e {
            Event::RunStarted {
                goal,
                scenario,
                provider,
                model,
                max_iterations,
                repairs,
                reachability_feedback,
                ..
            } => {
                self.goal = goal.clone();
                self.scenario = scenario.clone();
                self.provider = provider.clone();
                self.model_name = model.clone();
                self.max_iterations = *max_iterations;
                self.repairs = *repairs;
                self.reachability_feedback = *reachability_feedback;
                self.started = true;
            }
            Event::PromptSent {
                step, iteration, ..
            } => self.in_flight = Some((*step, *iteration)),
            Event::ResponseReceived {
                step,
                seconds,
                input_tokens,
                output_tokens,
                text,
                ..
            } => {
                self.in_flight = None;
                self.unprocessed = Some((*step, text.clone()));
                self.count_call(*step);
                self.calls.push(CallStat {
                    step: Some(*step),
                    seconds: *seconds,
                    input_tokens: *input_tokens,
                    output_tokens: *output_tokens,
                    failed: false,
                });
            }
            Event::LlmFailed {
                step,
                error,
                seconds,
                ..
            } => {
                self.in_flight = None;
                self.calls.push(CallStat {
                    step: Some(*step),
                    seconds: *seconds,
                    failed: true,
                    ..CallStat::default()
                });
                self.llm_failure = Some(error.clone());
            }
            Event::PlanTextProposed { text, .. } => {
                self.unprocessed = None;
                self.pending = Some(Pending::PlanText(text.clone()));
            }
            Event::PlanTextAccepted { text, .. } => {
                self.plan_text = Some(text.clone());
                self.pending = None;
            }
            Event::ModelProposed {
                iteration,
                origin,
                model,
                raw,
                diagnostics,
                ..
            } => {
                if *origin == Origin::Llm {
                    self.unprocessed = None;
                }
                let errors = diagnostics
                    .iter()
                    .filter(|d| d.severity == Severity::Error)
                    .count();
                let warnings = diagnostics
                    .iter()
                    .filter(|d| d.severity == Severity::Warning)
                    .count();
                let parsed = model
                    .as_deref()
                    .and_then(|j| current_from_json(j, diagnostics));
                self.timeline.push(Iteration {
                    iteration: *iteration,
                    origin: *origin,
                    json: model.clone(),
                    raw: raw.clone(),
                    diagnostics: diagnostics.clone(),
                    errors,
                    warnings,
                    accepted: None,
                });
                match parsed {
                    Some(cur) => {
                        if self.initial_errors.is_none() {
                            self.initial_errors = Some(errors);
                            self.initial_diagnostics = diagnostics.clone();
                        }
                        self.unreadable = None;
                        self.pending = Some(Pending::Model {
                            iteration: *iteration,
                            origin: *origin,
                            current: Box::new(cur),
                        });
                    }
                    None => {
                        self.unreadable =
                            Some((raw.clone().unwrap_or_default(), diagnostics.clone()));
                        self.pending = None;
                    }
                }
            }
            Event::NothingToRepair { .. } => self.repaired_current = true,
            Event::Decided { verdict, .. } => {
                let current_and_origin = match self.pending.take() {
                    Some(Pending::Model {
                        current, origin, ..
                    }) => (current, origin),
                    // A rejected plan text is asked for again.
                    Some(Pending::PlanText(_)) | None => return,
                };
                let (current, origin) = current_and_origin;
                let accepted = matches!(verdict, Verdict::Accept);
                if let Some(last) = self.timeline.last_mut() {
                    last.accepted = Some(accepted);
                }
                match verdict {
                    Verdict::Accept => {
                        self.current = Some(*current);
                        self.repaired_current = origin == Origin::Repair;
                        self.note = None;
                        self.ask_again = false;
                        self.plan = None;
                    }
                    Verdict::Reject { note, ask_again } => {
                        if origin == Origin::Repair {
                            self.repaired_current = true;
                        }
                        self.note = note.clone();
                        self.ask_again = *ask_again;
                    }
                }
            }
            Event::Planned { summary } => self.plan = Some(summary.clone()),
            Event::RunFinished { completed, reason } => {
                self.finished = Some((*completed, reason.clone()))
            }
            Event::Resumed { .. } => {
                // An LLM failure is the only stop a resume undoes: the failed call decided nothing,
                // so the next decision is the same step again, with the same prompt.
                if self.llm_failure.take().is_some() {
                    self.finished = None;
                }
            }
        }
    }

    fn count_call(&mut self, step: Step) {
        match step {
            Step::Plan => {}
            Step::Model => {
                self.model_calls += 1;
                if self.model_calls > 1 {
                    self.iterations += 1;
                }
            }
            Step::Correct => self.iterations += 1,
            Step::Feedback => {
                self.iterations += 1;
                self.feedback_rounds += 1;
            }
        }
    }

    /// Whether a resume has work to do: the run has not finished, or it stopped on an LLM failure
    /// (which a resume retries). A run finished for any other reason stays finished.
    pub fn resumable(&self) -> bool {
        self.finished.is_none() || self.llm_failure.is_some()
    }

    /// Errors of the current model (`None` before any model was accepted).
    pub fn current_errors(&self) -> Option<usize> {
        self.current.as_ref().map(Current::errors)
    }

    /// The pure decision: what the engine does next.
    pub fn next(&self) -> Next {
        if self.finished.is_some() {
            return Next::Done;
        }
        if let Some(f) = &self.llm_failure {
            return Next::Finish {
                completed: false,
                reason: format!("the LLM call failed: {f}"),
            };
        }
        if let Some((step, _)) = &self.unprocessed {
            return Next::Process(*step);
        }
        if let Some(p) = &self.pending {
            return match p {
                Pending::PlanText(_) | Pending::Model { .. } => Next::Review,
            };
        }
        let Some(_) = &self.plan_text else {
            return Next::Call(Step::Plan);
        };
        let limit_reached = self.iterations >= self.max_iterations;
        let Some(cur) = &self.current else {
            if self.model_calls == 0 {
                return Next::Call(Step::Model);
            }
            if limit_reached {
                return Next::Finish {
                    completed: false,
                    reason: format!("no readable model after {} iterations", self.iterations),
                };
            }
            return Next::Call(Step::Model);
        };
        if has_errors(&cur.diagnostics) || self.unreadable.is_some() || self.ask_again {
            if self.repairs && !self.repaired_current && has_errors(&cur.diagnostics) {
                return Next::Repair;
            }
            if limit_reached {
                return Next::Finish {
                    completed: !has_errors(&cur.diagnostics),
                    reason: format!(
                        "iteration limit of {} reached with {} error(s)",
                        self.max_iterations,
                        cur.errors()
                    ),
                };
            }
            if self.ask_again && !has_errors(&cur.diagnostics) && self.plan.is_some() {
                return Next::Call(Step::Feedback);
            }
            return Next::Call(Step::Correct);
        }
        let Some(plan) = &self.plan else {
            return Next::Plan;
        };
        if self.reachability_feedback
            && plan.has_findings()
            && !limit_reached
            && self.feedback_rounds < MAX_FEEDBACK_ROUNDS
        {
            return Next::Call(Step::Feedback);
        }
        let reason = if plan.status == "solved" {
            format!("consistent model; {} ({})", plan.verdict_text, plan.message)
        } else {
            format!("consistent model; no plan: {}", plan.message)
        };
        Next::Finish {
            completed: true,
            reason,
        }
    }

    /// Seconds spent per step (LLM calls) — the paper's per-step durations.
    pub fn step_seconds(&self) -> BTreeMap<Step, f64> {
        let mut m = BTreeMap::new();
        for c in &self.calls {
            if let Some(s) = c.step {
                *m.entry(s).or_insert(0.0) += c.seconds;
            }
        }
        m
    }

    /// How many replies of the same kind came before a call of `step` now: corrections (step 3 and
    /// repeated step-2 calls) are counted together; the demo provider picks its scripted reply by this.
    pub fn call_index(&self, step: Step) -> usize {
        // Failed calls brought no reply: a retry gets the index the failed call had.
        let answered = |s: Step| {
            self.calls
                .iter()
                .filter(|c| c.step == Some(s) && !c.failed)
                .count()
        };
        let model_calls = answered(Step::Model);
        match step {
            Step::Plan => answered(Step::Plan),
            Step::Model if model_calls == 0 => 0,
            Step::Model | Step::Correct => model_calls.saturating_sub(1) + answered(Step::Correct),
            Step::Feedback => answered(Step::Feedback),
        }
    }

    pub fn tokens(&self) -> (u64, u64) {
        self.calls.iter().fold((0, 0), |(i, o), c| {
            (i + c.input_tokens, o + c.output_tokens)
        })
    }
}
