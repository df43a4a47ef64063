//! The run's state as a pure fold over journal events, and the pure decision of what to do next.
//! No I/O here: the engine performs the next action and journals its event; replaying the journal
//! rebuilds this state exactly (that is how `--resume` works).

use super::event::{Event, FailureKind, Origin, PlanSummary, Step, Verdict};
use crate::diagnostic::{has_errors, Diagnostic, Severity};
use crate::digest::Fingerprint;
use crate::llm::ProviderKind;
use crate::model::{read_model, Model};
use crate::planner_kind::PlannerKind;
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
    /// A behaviour test suite run on every consistent model after step 4; its failing cases are
    /// fed back to the LLM within the iteration limit.
    pub tests: Option<std::path::PathBuf>,
    /// A reference domain (and problem) every consistent model is compared with after step 4;
    /// the witnesses of a difference are fed back to the LLM within the iteration limit.
    pub reference: Vec<std::path::PathBuf>,
    /// An alignment file (as `compare --align` reads it) for the `reference` comparison.
    pub align: Option<std::path::PathBuf>,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            max_iterations: 15,
            repairs: false,
            reachability_feedback: false,
            tests: None,
            reference: Vec::new(),
            align: None,
        }
    }
}

/// The accepted model of the run, with its diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct Current {
    pub model: Model,
    /// Canonical JSON (`model::to_json_string`).
    pub json: String,
    pub diagnostics: Vec<Diagnostic>,
    /// The fingerprint of `json`: what a step-4 verdict is bound to.
    pub fingerprint: Fingerprint,
    /// The index in the timeline of the proposal this model is (what screens call its iteration).
    pub at: usize,
}

impl Current {
    /// A model from its canonical JSON (`None` when it cannot be read).
    pub fn from_json(json: &str, diagnostics: &[Diagnostic], at: usize) -> Option<Current> {
        let model = read_model(json).model?;
        Some(Current {
            model,
            json: json.to_string(),
            diagnostics: diagnostics.to_vec(),
            fingerprint: Fingerprint::of(json),
            at,
        })
    }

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
    /// As the provider reported them (`None`: it did not; a failed call has none).
    pub input_tokens: Option<u64>,
    pub output_tokens: Option<u64>,
    pub failed: bool,
}

impl CallStat {
    /// An answered call whose provider did not report both token counts.
    pub fn usage_unknown(&self) -> bool {
        !self.failed && (self.input_tokens.is_none() || self.output_tokens.is_none())
    }
}

/// A step-4 job journaled as started and not yet finished.
#[derive(Clone, Debug, PartialEq)]
pub struct Step4Run {
    pub job: u64,
    pub planner: PlannerKind,
    pub timeout_seconds: f64,
    pub fingerprint: Fingerprint,
}

/// An export journaled by the TUI.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportRecord {
    pub dir: String,
    pub files: Vec<String>,
    /// `None`: no model was current.
    pub fingerprint: Option<Fingerprint>,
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
    /// `None` before the run started.
    pub provider: Option<ProviderKind>,
    pub model_name: String,
    pub max_iterations: usize,
    pub repairs: bool,
    pub reachability_feedback: bool,
    /// The behaviour test suite of the run (`--tests`), as journaled.
    pub tests: Option<String>,
    /// The reference domain (and problem) of the run (`--reference`), as journaled.
    pub reference: Vec<String>,
    /// The alignment file of the reference comparison (`--align`), as journaled.
    pub align: Option<String>,
    /// The alignment a human gave in the TUI, in place of `align` (dropped with its reference).
    pub given_alignment: Option<super::given_alignment::GivenAlignment>,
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
    /// The timeline index of an LLM reply that could not be read and has not been decided about:
    /// a human reviewer sees it before it is fed back ([`RunState::next_reviewed`]); headless, it
    /// is fed back at once.
    pub unreadable_review: Option<usize>,
    /// A reviewer's note for the next prompt, and whether to ask again even without errors.
    pub note: Option<String>,
    pub ask_again: bool,
    /// Whether repairs were already tried on the current model.
    pub repaired_current: bool,
    pub calls: Vec<CallStat>,
    /// The last step-4 result, whatever model it was computed for: compare its `fingerprint` with
    /// the current model's ([`RunState::plan_for_current`], [`RunState::step4_stale`]).
    pub step4: Option<PlanSummary>,
    /// A step-4 job started and not finished (after a resume: one the stopped process left running).
    pub step4_running: Option<Step4Run>,
    /// The highest step-4 job id journaled (a new job gets a higher one, also after a resume).
    pub last_step4_job: u64,
    pub exports: Vec<ExportRecord>,
    /// The provider's API root the run was made with (none for the demo).
    pub base_url: Option<String>,
    pub feedback_rounds: usize,
    /// Behaviour-feedback calls made (each also counts as an iteration).
    pub behaviour_rounds: usize,
    /// The model the last behaviour-feedback call was about: when the LLM answers with that same
    /// model, asking again would only repeat the round, so the run finishes instead.
    pub behaviour_asked_for: Option<Fingerprint>,
    /// The failing behaviour a human chose to send (`feedback_chosen`): the behaviour round about
    /// these items, until the run finishes again (or a continue hands the run back to the loop).
    pub chosen: Option<super::chosen_item::ChosenFeedback>,
    /// Whether the chosen round's prompt was answered (a failed or cancelled call is asked again).
    pub chosen_sent: bool,
    pub llm_failure: Option<String>,
    /// The step whose LLM call a human cancelled (the run stops; a resume asks it again).
    pub cancelled_call: Option<Step>,
    /// What kind of failure `llm_failure` is (a refused API key gets no resume hint).
    pub llm_failure_kind: FailureKind,
    /// Why the last step-1 reply could not be used (fed back in the next step-1 prompt), and how
    /// many could not be used (bounded by the iteration limit).
    pub plan_unusable: Option<String>,
    pub unusable_plans: usize,
    pub finished: Option<(bool, String)>,
    /// The step whose prompt was sent last and whose reply has not arrived.
    pub in_flight: Option<(Step, usize)>,
    /// A reply received but not yet turned into a proposal.
    pub unprocessed: Option<(Step, String)>,
    /// The size cap `unprocessed` went over, when it did (it was cut off there).
    pub unprocessed_cut_off: Option<usize>,
}

/// Feedback rounds allowed after a model is clean (each also counts as an iteration).
pub const MAX_FEEDBACK_ROUNDS: usize = 3;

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
                base_url,
                tests,
                reference,
                align,
                ..
            } => {
                self.base_url = base_url.clone();
                self.tests = tests.clone();
                self.reference = reference.clone();
                self.align = align.clone();
                self.goal = goal.clone();
                self.scenario = scenario.clone();
                self.provider = Some(*provider);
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
                cut_off_at,
                ..
            } => {
                self.in_flight = None;
                if *step == Step::Behaviour && self.chosen.is_some() {
                    self.chosen_sent = true;
                }
                self.unprocessed = Some((*step, text.clone()));
                self.unprocessed_cut_off = *cut_off_at;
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
                kind,
                ..
            } => {
                self.in_flight = None;
                self.llm_failure_kind = *kind;
                self.calls.push(CallStat {
                    step: Some(*step),
                    seconds: *seconds,
                    failed: true,
                    ..CallStat::default()
                });
                self.llm_failure = Some(error.clone());
            }
            Event::LlmCancelled { step, .. } => {
                self.in_flight = None;
                self.cancelled_call = Some(*step);
            }
            Event::PlanTextProposed {
                text,
                unusable: None,
                ..
            } => {
                self.unprocessed = None;
                self.pending = Some(Pending::PlanText(text.clone()));
            }
            Event::PlanTextProposed {
                unusable: Some(why),
                ..
            } => {
                self.unprocessed = None;
                self.plan_unusable = Some(why.clone());
                self.unusable_plans += 1;
            }
            Event::PlanTextAccepted { text, .. } => {
                self.plan_text = Some(text.clone());
                self.pending = None;
                self.note = None;
                self.plan_unusable = None;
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
                self.unreadable_review = None;
                let errors = diagnostics
                    .iter()
                    .filter(|d| d.severity == Severity::Error)
                    .count();
                let warnings = diagnostics
                    .iter()
                    .filter(|d| d.severity == Severity::Warning)
                    .count();
                let at = self.timeline.len();
                let parsed = model
                    .as_deref()
                    .and_then(|j| Current::from_json(j, diagnostics, at));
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
                        if *origin == Origin::Llm {
                            self.unreadable_review = Some(at);
                        }
                    }
                }
            }
            Event::NothingToRepair { .. } => self.repaired_current = true,
            Event::Decided { verdict, .. } => {
                // A reply that could not be read, seen by a human: it is fed back (with the
                // reviewer's note) or the run stops; nothing else changes.
                if self.pending.is_none() && self.unreadable_review.take().is_some() {
                    if let Verdict::Reject { note, .. } = verdict {
                        self.note = note.clone();
                    }
                    return;
                }
                let current_and_origin = match self.pending.take() {
                    Some(Pending::Model {
                        current, origin, ..
                    }) => (current, origin),
                    // A rejected plan text is asked for again, with the reviewer's note.
                    Some(Pending::PlanText(_)) => {
                        // (`ask_again` means nothing here: a rejected plan text is always asked again.)
                        if let Verdict::Reject { note, .. } = verdict {
                            self.note = note.clone();
                        }
                        return;
                    }
                    None => return,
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
            Event::RolledBack { to, .. } => {
                let Some(it) = self.timeline.get(*to) else {
                    return;
                };
                let Some(cur) = it
                    .json
                    .as_deref()
                    .and_then(|j| Current::from_json(j, &it.diagnostics, *to))
                else {
                    return;
                };
                if self.pending.take().is_some() {
                    if let Some(last) = self.timeline.last_mut() {
                        last.accepted.get_or_insert(false);
                    }
                }
                // A chosen round not yet asked was about the model rolled away from.
                if !self.chosen_sent {
                    self.chosen = None;
                }
                self.current = Some(cur);
                self.unreadable = None;
                self.unreadable_review = None;
                self.repaired_current = false;
                self.note = None;
                self.ask_again = false;
            }
            Event::Continued { max_iterations, .. } => {
                self.max_iterations = *max_iterations;
                self.finished = None;
                self.llm_failure = None;
                self.cancelled_call = None;
                self.chosen = None;
                self.chosen_sent = false;
            }
            Event::FeedbackChosen {
                fingerprint, items, ..
            } => {
                self.chosen = Some(super::chosen_item::ChosenFeedback {
                    fingerprint: fingerprint.clone(),
                    items: items.clone(),
                });
                self.chosen_sent = false;
                self.finished = None;
                self.llm_failure = None;
                self.cancelled_call = None;
            }
            Event::SuiteChosen { tests, .. } => self.tests = tests.clone(),
            Event::ReferenceChosen { reference, .. } => {
                if *reference != self.reference {
                    self.given_alignment = None;
                }
                self.reference = reference.clone();
            }
            Event::AlignmentChosen {
                fingerprint,
                alignment,
                ..
            } => {
                self.given_alignment =
                    alignment
                        .clone()
                        .map(|alignment| super::given_alignment::GivenAlignment {
                            fingerprint: fingerprint.clone(),
                            alignment,
                        })
            }
            Event::Step4Started {
                job,
                planner,
                timeout_seconds,
                fingerprint,
                ..
            } => {
                self.last_step4_job = self.last_step4_job.max(*job);
                self.step4_running = Some(Step4Run {
                    job: *job,
                    planner: *planner,
                    timeout_seconds: *timeout_seconds,
                    fingerprint: fingerprint.clone(),
                })
            }
            Event::Planned { job, summary } => {
                if job.is_none() || self.step4_running.as_ref().map(|r| r.job) == *job {
                    self.step4_running = None;
                }
                let mut summary = summary.clone();
                if summary.fingerprint.is_none() {
                    // Journals older than fingerprints planned on the model current at this point.
                    if let Some(c) = &self.current {
                        summary.fingerprint = Some(c.fingerprint.clone());
                        summary.model_at = Some(c.at);
                    }
                }
                // Derived from how step 4 ended, whatever the line says: older journals wrote
                // "a plan was found" here, which a limit made `false`.
                summary.goal_reachable = summary.proved_goal();
                self.step4 = Some(summary);
            }
            Event::Exported {
                dir,
                files,
                fingerprint,
            } => self.exports.push(ExportRecord {
                dir: dir.clone(),
                files: files.iter().map(|f| f.name.clone()).collect(),
                fingerprint: fingerprint.clone(),
            }),
            // Only a resume reads it (to check a directory an export may have left torn).
            Event::ExportStarted { .. } => {}
            Event::RunFinished { completed, reason } => {
                self.finished = Some((*completed, reason.clone()));
                // The chosen round is over once answered; one a failure or a cancel stopped is
                // asked again by a resume.
                if self.chosen_sent {
                    self.chosen = None;
                    self.chosen_sent = false;
                }
            }
            Event::Resumed { .. } => {
                // An LLM failure is the only stop a resume undoes: the failed call decided nothing,
                // so the next decision is the same step again, with the same prompt.
                let failed = self.llm_failure.take().is_some();
                let cancelled = self.cancelled_call.take().is_some();
                if failed || cancelled {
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
            Step::Behaviour => {
                self.iterations += 1;
                self.behaviour_rounds += 1;
                self.behaviour_asked_for = self.current.as_ref().map(|c| c.fingerprint.clone());
            }
        }
    }

    /// The provider's name as journaled (`openai`, `anthropic`, `demo`; empty before the run started).
    pub fn provider_name(&self) -> &'static str {
        self.provider.map_or("", ProviderKind::name)
    }

    /// The run's LLM calls were the offline demo provider's.
    pub fn is_demo(&self) -> bool {
        self.provider == Some(ProviderKind::Demo)
    }

    /// Whether a resume has work to do: the run has not finished, or it stopped on an LLM failure
    /// (which a resume retries). A run finished for any other reason stays finished.
    pub fn resumable(&self) -> bool {
        self.finished.is_none() || self.llm_failure.is_some() || self.cancelled_call.is_some()
    }

    /// Errors of the current model (`None` before any model was accepted).
    pub fn current_errors(&self) -> Option<usize> {
        self.current.as_ref().map(Current::errors)
    }

    /// The step-4 result computed for the current model, if any (never one for another model).
    pub fn plan_for_current(&self) -> Option<&PlanSummary> {
        let cur = self.current.as_ref()?;
        self.step4
            .as_ref()
            .filter(|p| p.fingerprint.as_ref() == Some(&cur.fingerprint))
    }

    /// A step-4 result exists but was computed for another model than the current one.
    pub fn step4_stale(&self) -> bool {
        self.step4.is_some() && self.plan_for_current().is_none()
    }

    /// "step 4 ran on iteration 5; the current model is iteration 3": why a step-4 result is not
    /// shown as the current model's (`None` when it is the current model's, or there is none).
    pub fn step4_staleness(&self) -> Option<String> {
        if !self.step4_stale() {
            return None;
        }
        let ran = match self.step4.as_ref().and_then(|p| p.model_at) {
            Some(i) => format!("step 4 ran on iteration {i}"),
            None => "step 4 ran on another model".to_string(),
        };
        Some(match &self.current {
            Some(c) => format!("{ran}; the current model is iteration {}", c.at),
            None => ran,
        })
    }

    /// What the engine does next when a human reviews: as [`RunState::next`], but an LLM reply
    /// that could not be read is reviewed first (rejected and asked again, or rejected and stopped).
    pub fn next_reviewed(&self) -> Next {
        if self.unreadable_review.is_some() && self.finished.is_none() {
            return Next::Review;
        }
        self.next()
    }

    /// The unreadable LLM reply waiting for a human's decision: its timeline entry.
    pub fn unreadable_waiting(&self) -> Option<&Iteration> {
        self.unreadable_review.and_then(|i| self.timeline.get(i))
    }

    /// The pure decision: what the engine does next (headless: an unreadable reply is fed back
    /// without a review).
    pub fn next(&self) -> Next {
        // A proposal made after the run finished (deterministic repairs a human asked for) is
        // reviewed like any other.
        if self.finished.is_some() && self.pending.is_some() {
            return Next::Review;
        }
        // A chosen round's reply not yet turned into a proposal (a process stopped between them)
        // in a run that finished meanwhile.
        if let (Some(_), Some((step, _))) = (&self.finished, &self.unprocessed) {
            return Next::Process(*step);
        }
        if self.finished.is_some() {
            return Next::Done;
        }
        if let Some(f) = &self.llm_failure {
            let fix = match self.llm_failure_kind {
                FailureKind::Auth => " — the provider refused the API key; fix the key",
                FailureKind::Other => "",
            };
            return Next::Finish {
                completed: false,
                reason: format!("the LLM call failed: {f}{fix}"),
            };
        }
        if let Some(step) = self.cancelled_call {
            return Next::Finish {
                completed: false,
                reason: format!(
                    "you cancelled the LLM call of {}; r asks again",
                    step.label()
                ),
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
            if self.unusable_plans > 0 && self.unusable_plans >= self.max_iterations {
                return Next::Finish {
                    completed: false,
                    reason: format!(
                        "no usable textual plan after {} replies (the last: {})",
                        self.unusable_plans,
                        self.plan_unusable.as_deref().unwrap_or("unusable")
                    ),
                };
            }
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
        // The behaviour a human chose is sent first, whatever the limit (it bounds the loop).
        let chosen = self
            .chosen
            .as_ref()
            .filter(|c| c.fingerprint == cur.fingerprint);
        if chosen.is_some() && !self.chosen_sent && self.plan_for_current().is_some() {
            return Next::Call(Step::Behaviour);
        }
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
            if self.ask_again && !has_errors(&cur.diagnostics) && self.plan_for_current().is_some()
            {
                // Asked again about the chosen behaviour, with the reviewer's note.
                if chosen.is_some() {
                    return Next::Call(Step::Behaviour);
                }
                return Next::Call(Step::Feedback);
            }
            return Next::Call(Step::Correct);
        }
        let Some(plan) = self.plan_for_current().filter(|p| !p.interrupted) else {
            return Next::Plan;
        };
        if self.reachability_feedback
            && plan.has_findings()
            && !limit_reached
            && self.feedback_rounds < MAX_FEEDBACK_ROUNDS
        {
            return Next::Call(Step::Feedback);
        }
        let behaviour = plan.behaviour.as_ref();
        let reference = plan.reference.as_ref();
        let differs = reference.is_some_and(|r| r.differs());
        let failing = behaviour.is_some_and(|b| b.failed > 0) || differs;
        let unchanged = self.behaviour_asked_for.as_ref() == Some(&cur.fingerprint);
        let human_round = self.chosen.is_some();
        if failing && !limit_reached && !unchanged && !human_round {
            return Next::Call(Step::Behaviour);
        }
        let mut reason = match plan.goal_reachable {
            Some(true) => format!("consistent model; {} ({})", plan.verdict_text, plan.message),
            Some(false) => format!(
                "consistent model; the goal is unreachable: {}",
                plan.message
            ),
            None => format!(
                "consistent model; no verdict on the goal ({}): {}",
                plan.status, plan.message
            ),
        };
        if let Some(b) = behaviour {
            reason.push_str(&format!("; {}", b.verdict_line()));
        }
        if let Some(r) = reference {
            reason.push_str(&format!("; {}", r.verdict_line()));
        }
        if human_round {
            reason.push_str(
                " (the behaviour round you sent is done: f sends more, c continues the loop)",
            );
        } else if failing && unchanged && !limit_reached {
            reason.push_str(
                " (the LLM's answer to the behaviour feedback left the model unchanged; \
                 a human must decide)",
            );
        } else if failing {
            reason.push_str(&format!(
                " (iteration limit of {} reached)",
                self.max_iterations
            ));
        }
        Next::Finish {
            completed: true,
            reason,
        }
    }

    /// The cost of step 4's plan for the current model, when step 4 solved exactly this model: the
    /// summary's, or (a journal older than costs) computed again on the model. `None` when it cannot
    /// be computed (a step's cost has no value in the initial state).
    pub fn plan_cost(&self) -> Option<crate::plan::PlanCost> {
        let cur = self.current.as_ref()?;
        let p = self
            .plan_for_current()
            .filter(|p| p.status == crate::plan::Status::Solved)?;
        if p.cost.is_some() {
            return p.cost;
        }
        let plan = crate::plan::parse_plan(&p.plan.join("\n")).ok()?;
        crate::plan::plan_cost(&cur.model, &plan).ok()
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
            Step::Behaviour => answered(Step::Behaviour),
        }
    }

    /// The input and output tokens the providers reported, summed (saturating: the counts come
    /// from the network); [`RunState::calls_without_usage`] says how many calls are missing.
    pub fn tokens(&self) -> (u64, u64) {
        self.calls.iter().fold((0, 0), |(i, o), c| {
            (
                i.saturating_add(c.input_tokens.unwrap_or(0)),
                o.saturating_add(c.output_tokens.unwrap_or(0)),
            )
        })
    }

    /// Answered calls whose provider reported no token counts: [`RunState::tokens`] is then a
    /// lower bound.
    pub fn calls_without_usage(&self) -> usize {
        self.calls.iter().filter(|c| c.usage_unknown()).count()
    }
}
