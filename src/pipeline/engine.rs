//! The engine: performs what `RunState::next` decides — LLM calls, reviews, repairs, planning — and
//! journals one event per step. It runs without any UI: progress goes out on a channel, reviews come
//! back on one (or are accepted automatically), so the TUI and headless runs share it.

use super::backend::Backend;
use super::event::{Event, Origin, PlanSummary, Step, Verdict};
use super::journal::{replay, Journal, JournalError};
use super::metrics::RunReport;
use super::prompts;
use super::state::{Next, Pending, RunConfig, RunState};
use crate::check::{check, repair};
use crate::diagnostic::Diagnostic;
use crate::llm::prompt::PromptError;
use crate::llm::{schema::model_schema, CancellationToken, ChatRequest, LlmError, Message};
use crate::model::{read_model, to_json_string};
use crate::plan::{self, Limits};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{mpsc, oneshot};

/// Longest raw reply kept in the journal when it could not be read.
const MAX_RAW: usize = 256 * 1024;

const SYSTEM: &str =
    "You are an expert in automated planning and PDDL. Follow the requested output format exactly.";

/// Which planner step 4 uses.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Planner {
    Builtin,
    /// The real Fast Downward, through its driver script.
    FastDownward(PathBuf),
}

#[derive(Clone, Debug)]
pub struct EngineOptions {
    pub config: RunConfig,
    pub prompts_dir: Option<PathBuf>,
    pub planner: Planner,
    pub plan_timeout: Duration,
    /// Ask for schema-constrained JSON in steps 2–4.
    pub structured_output: bool,
    pub max_tokens: Option<u32>,
    pub temperature: Option<f32>,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            config: RunConfig::default(),
            prompts_dir: None,
            planner: Planner::Builtin,
            plan_timeout: Duration::from_secs(30),
            structured_output: true,
            max_tokens: None,
            temperature: Some(0.2),
        }
    }
}

/// What the engine tells a UI as it works.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    /// An event was journaled (the UI may fold it into its own `RunState`).
    Event(Box<Event>),
    /// Text streamed from the LLM for `step`.
    Delta { step: Step, text: String },
    /// A step started: the UI shows a spinner.
    Working { what: String },
    /// Something the user should read (e.g. an edit that does not parse).
    Notice(String),
}

/// A reviewer's answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Decision {
    Accept,
    Reject {
        note: Option<String>,
        ask_again: bool,
    },
    /// Replace the proposal: edited plan text (step 1) or edited model JSON.
    Replace(String),
}

/// A proposal handed to a reviewer.
#[derive(Debug)]
pub struct ReviewRequest {
    pub pending: Pending,
    pub reply: oneshot::Sender<Decision>,
}

/// How proposals are decided.
#[derive(Debug)]
pub enum Review {
    /// Accept everything (headless runs).
    Auto,
    /// Ask over a channel (the TUI).
    Ask(mpsc::UnboundedSender<ReviewRequest>),
}

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Journal(#[from] JournalError),
    #[error(transparent)]
    Prompt(#[from] PromptError),
    #[error("cancelled; the session can be resumed")]
    Cancelled,
    #[error("the reviewer went away; the session can be resumed")]
    ReviewerGone,
    #[error("cannot write {path}: {source}")]
    Output {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Resume(String),
}

/// One run of the pipeline over a session directory.
pub struct Engine {
    backend: Backend,
    opts: EngineOptions,
    dir: PathBuf,
    journal: Journal,
    state: RunState,
    progress: Option<mpsc::UnboundedSender<Progress>>,
    review: Review,
    cancel: CancellationToken,
}

impl Engine {
    /// Starts a new run in `dir` (created; it must not hold a journal already).
    pub fn start(
        dir: &Path,
        backend: Backend,
        opts: EngineOptions,
        goal: &str,
        scenario: Option<&str>,
    ) -> Result<Engine, EngineError> {
        if dir.join(super::journal::JOURNAL_FILE).exists() {
            return Err(EngineError::Resume(format!(
                "{} already holds a session; use --resume {0} or another directory",
                dir.display()
            )));
        }
        let journal = Journal::open(dir)?;
        let mut e = Engine::with(dir, backend, opts, journal, RunState::default());
        let c = &e.opts.config;
        let started = Event::RunStarted {
            version: env!("CARGO_PKG_VERSION").to_string(),
            goal: goal.to_string(),
            scenario: scenario.map(str::to_string),
            provider: e.backend.provider_name().to_string(),
            model: e.backend.model_name(),
            max_iterations: c.max_iterations,
            repairs: c.repairs,
            reachability_feedback: c.reachability_feedback,
        };
        e.record(started)?;
        Ok(e)
    }

    /// Resumes the run journaled in `dir` from its last complete event. A run that stopped on an LLM
    /// failure retries the failed step (same prompt, a new attempt); a run that finished otherwise
    /// stays finished (`run` only rewrites its outputs).
    pub fn resume(
        dir: &Path,
        backend: Backend,
        opts: EngineOptions,
    ) -> Result<Engine, EngineError> {
        let r = replay(dir)?;
        let journal = Journal::open(dir)?;
        let events: Vec<Event> = r
            .events
            .into_iter()
            .filter_map(|v| serde_json::from_value(v).ok())
            .collect();
        let state = RunState::replay(&events);
        if !state.started {
            return Err(EngineError::Resume(format!(
                "{} holds no run to resume",
                dir.display()
            )));
        }
        let mut e = Engine::with(dir, backend, opts, journal, state);
        e.opts.config.max_iterations = e.state.max_iterations;
        e.opts.config.repairs = e.state.repairs;
        e.opts.config.reachability_feedback = e.state.reachability_feedback;
        // Journal the resume when there is work left; this also reopens a run that stopped on an
        // LLM failure, so its failed step is asked again. A finished run's journal is left as it is.
        if e.state.resumable() {
            e.record(Event::Resumed {
                version: env!("CARGO_PKG_VERSION").to_string(),
            })?;
        }
        Ok(e)
    }

    fn with(
        dir: &Path,
        backend: Backend,
        opts: EngineOptions,
        journal: Journal,
        state: RunState,
    ) -> Engine {
        Engine {
            backend,
            opts,
            dir: dir.to_path_buf(),
            journal,
            state,
            progress: None,
            review: Review::Auto,
            cancel: CancellationToken::new(),
        }
    }

    pub fn with_progress(mut self, tx: mpsc::UnboundedSender<Progress>) -> Engine {
        self.progress = Some(tx);
        self
    }
    pub fn with_review(mut self, review: Review) -> Engine {
        self.review = review;
        self
    }
    pub fn with_cancel(mut self, cancel: CancellationToken) -> Engine {
        self.cancel = cancel;
        self
    }
    pub fn state(&self) -> &RunState {
        &self.state
    }
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Records a model opened from a file as the run's accepted model (no LLM step 1 or 2).
    pub fn open_model(&mut self, text: &str) -> Result<(), EngineError> {
        self.record(Event::PlanTextAccepted {
            text: String::new(),
            edited: false,
        })?;
        self.propose(text, Origin::Opened)?;
        if matches!(self.state.pending, Some(Pending::Model { .. })) {
            self.record(Event::Decided {
                iteration: 0,
                verdict: Verdict::Accept,
                by: "open".into(),
            })?;
        }
        Ok(())
    }

    fn send(&self, p: Progress) {
        if let Some(tx) = &self.progress {
            let _ = tx.send(p);
        }
    }

    fn record(&mut self, e: Event) -> Result<(), EngineError> {
        self.journal.append(&e)?;
        self.state.apply(&e);
        if matches!(
            e,
            Event::Decided {
                verdict: Verdict::Accept,
                ..
            }
        ) {
            self.save_current()?;
        }
        self.send(Progress::Event(Box::new(e)));
        Ok(())
    }

    fn write(&self, name: &str, text: &str) -> Result<(), EngineError> {
        let path = self.dir.join(name);
        crate::atomic::write_atomic(&path, text.as_bytes())
            .map_err(|source| EngineError::Output { path, source })
    }

    fn save_current(&self) -> Result<(), EngineError> {
        match &self.state.current {
            Some(c) => self.write("model.json", &c.json),
            None => Ok(()),
        }
    }

    /// Runs until the pipeline finishes (or is cancelled), then writes the outputs and the report.
    pub async fn run(&mut self) -> Result<RunReport, EngineError> {
        loop {
            if self.cancel.is_cancelled() {
                return Err(EngineError::Cancelled);
            }
            match self.state.next() {
                Next::Done => break,
                Next::Finish { completed, reason } => {
                    self.record(Event::RunFinished { completed, reason })?
                }
                Next::Call(step) => self.call(step).await?,
                Next::Review => self.review().await?,
                Next::Repair => self.repair()?,
                Next::Plan => self.plan().await?,
                Next::Process(step) => self.process(step)?,
            }
        }
        self.write_outputs()
    }

    fn iteration_of(&self, step: Step) -> usize {
        match step {
            Step::Plan => 0,
            Step::Model if self.state.model_calls == 0 => 0,
            _ => self.state.iterations + 1,
        }
    }

    async fn call(&mut self, step: Step) -> Result<(), EngineError> {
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
    fn process(&mut self, step: Step) -> Result<(), EngineError> {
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

    /// Reads and checks a proposed model text; records the proposal (readable or not).
    fn propose(&mut self, text: &str, origin: Origin) -> Result<(), EngineError> {
        let iteration = match origin {
            Origin::Opened => 0,
            _ => self.state.iterations,
        };
        let (json, diagnostics) = read_and_check(text);
        let raw = json.is_none().then(|| cap(text, MAX_RAW));
        self.record(Event::ModelProposed {
            iteration,
            origin,
            model: json,
            raw,
            diagnostics,
            edits: Vec::new(),
        })
    }

    async fn review(&mut self) -> Result<(), EngineError> {
        let Some(pending) = self.state.pending.clone() else {
            return Ok(());
        };
        let decision = match &self.review {
            Review::Auto => Decision::Accept,
            Review::Ask(tx) => {
                let (reply, rx) = oneshot::channel();
                tx.send(ReviewRequest {
                    pending: pending.clone(),
                    reply,
                })
                .map_err(|_| EngineError::ReviewerGone)?;
                tokio::select! {
                    d = rx => d.map_err(|_| EngineError::ReviewerGone)?,
                    _ = self.cancel.cancelled() => return Err(EngineError::Cancelled),
                }
            }
        };
        let by = match self.review {
            Review::Auto => "auto",
            Review::Ask(_) => "human",
        }
        .to_string();
        match (pending, decision) {
            (Pending::PlanText(text), Decision::Accept) => self.record(Event::PlanTextAccepted {
                text,
                edited: false,
            }),
            (Pending::PlanText(_), Decision::Replace(text)) => {
                self.record(Event::PlanTextAccepted { text, edited: true })
            }
            (Pending::PlanText(_), Decision::Reject { note, ask_again }) => {
                self.record(Event::Decided {
                    iteration: 0,
                    verdict: Verdict::Reject { note, ask_again },
                    by,
                })
            }
            (Pending::Model { iteration, .. }, Decision::Accept) => self.record(Event::Decided {
                iteration,
                verdict: Verdict::Accept,
                by,
            }),
            (Pending::Model { iteration, .. }, Decision::Reject { note, ask_again }) => self
                .record(Event::Decided {
                    iteration,
                    verdict: Verdict::Reject { note, ask_again },
                    by,
                }),
            (Pending::Model { iteration, .. }, Decision::Replace(text)) => {
                let (json, diagnostics) = read_and_check(&text);
                let Some(json) = json else {
                    let why = diagnostics
                        .first()
                        .map(|d| d.message.clone())
                        .unwrap_or_default();
                    self.send(Progress::Notice(format!(
                        "the edited model cannot be read: {why}"
                    )));
                    return Ok(()); // still pending: asked again
                };
                let replaced = Verdict::Reject {
                    note: None,
                    ask_again: false,
                };
                self.record(Event::Decided {
                    iteration,
                    verdict: replaced,
                    by: by.clone(),
                })?;
                let edit = Event::ModelProposed {
                    iteration,
                    origin: Origin::Edit,
                    model: Some(json),
                    raw: None,
                    diagnostics,
                    edits: Vec::new(),
                };
                self.record(edit)?;
                self.record(Event::Decided {
                    iteration,
                    verdict: Verdict::Accept,
                    by,
                })
            }
        }
    }

    fn repair(&mut self) -> Result<(), EngineError> {
        let iteration = self.state.iterations;
        let Some(cur) = &self.state.current else {
            return Ok(());
        };
        let r = repair(&cur.model);
        if r.edits.is_empty() {
            return self.record(Event::NothingToRepair { iteration });
        }
        let json = to_json_string(&r.model);
        let diagnostics = check(&r.model);
        self.send(Progress::Working {
            what: format!("applied {} deterministic repair(s)", r.edits.len()),
        });
        self.record(Event::ModelProposed {
            iteration,
            origin: Origin::Repair,
            model: Some(json),
            raw: None,
            diagnostics,
            edits: r.edits,
        })
    }

    async fn plan(&mut self) -> Result<(), EngineError> {
        let Some(cur) = self.state.current.clone() else {
            return Ok(());
        };
        self.send(Progress::Working {
            what: "step 4: planning and reachability analysis".into(),
        });
        let flag = Arc::new(AtomicBool::new(false));
        let limits = Limits {
            cancel: Some(flag.clone()),
            ..Limits::standard(self.opts.plan_timeout)
        };
        let planner = self.opts.planner.clone();
        let dir = self.dir.clone();
        let model = cur.model.clone();
        let job = tokio::task::spawn_blocking(move || summarize(&model, &planner, &limits, &dir));
        let cancel = self.cancel.clone();
        let summary = tokio::select! {
            r = job => r.unwrap_or_else(|e| PlanSummary { status: "error".into(), message: format!("planner crashed: {e}"), ..PlanSummary::default() }),
            _ = cancel.cancelled() => {
                flag.store(true, std::sync::atomic::Ordering::Relaxed);
                return Err(EngineError::Cancelled);
            }
        };
        self.record(Event::Planned { summary })
    }

    fn write_outputs(&mut self) -> Result<RunReport, EngineError> {
        if let Some(c) = &self.state.current {
            self.write("model.json", &c.json)?;
            if c.errors() == 0 {
                self.write("domain.pddl", &crate::pddl::compile_domain(&c.model))?;
                self.write("problem.pddl", &crate::pddl::compile_problem(&c.model))?;
            }
        }
        if let Some(p) = self.state.plan.as_ref().filter(|p| p.status == "solved") {
            let mut text = p.plan.join("\n");
            text.push_str(&format!("\n; cost = {} (unit cost)\n", p.plan.len()));
            self.write("plan.txt", &text)?;
        }
        let report = RunReport::of(&self.state);
        let json = serde_json::to_string_pretty(&report).unwrap_or_default();
        self.write("report.json", &format!("{json}\n"))?;
        Ok(report)
    }
}

/// Reads a model reply; returns its canonical JSON (when readable) and every diagnostic: the reader's
/// findings on the reply, then the checks on the canonical model (whose pointers match that JSON).
pub fn read_and_check(text: &str) -> (Option<String>, Vec<Diagnostic>) {
    let out = read_model(text);
    let Some(m) = out.model else {
        return (None, out.diagnostics);
    };
    let json = to_json_string(&m);
    let mut diags = out.diagnostics;
    match read_model(&json).model {
        Some(canon) => diags.extend(check(&canon)),
        None => diags.extend(check(&m)),
    }
    (Some(json), diags)
}

fn cap(text: &str, max: usize) -> String {
    if text.len() <= max {
        return text.to_string();
    }
    let mut end = max;
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    format!(
        "{}\n[... {} more bytes not kept ...]",
        &text[..end],
        text.len() - end
    )
}

/// Step 4 on a model: plan with the chosen planner, then the reachability analysis.
pub fn summarize(
    model: &crate::model::Model,
    planner: &Planner,
    limits: &Limits,
    dir: &Path,
) -> PlanSummary {
    let report = match planner {
        Planner::Builtin => plan::solve(model, limits),
        Planner::FastDownward(driver) => {
            let work = dir.join("fd");
            let d = work.join("domain.pddl");
            let p = work.join("problem.pddl");
            let written = std::fs::create_dir_all(&work)
                .and_then(|_| std::fs::write(&d, crate::pddl::compile_domain(model)))
                .and_then(|_| std::fs::write(&p, crate::pddl::compile_problem(model)));
            match written {
                Ok(()) => plan::fast_downward::run(driver, &d, &p, limits),
                Err(e) => {
                    return PlanSummary {
                        planner: "fast-downward".into(),
                        status: "error".into(),
                        message: format!("cannot write the PDDL for Fast Downward: {e}"),
                        ..PlanSummary::default()
                    }
                }
            }
        }
    };
    let plan = report.outcome.plan();
    let a = plan::analyze(model, plan);
    PlanSummary {
        planner: report.planner.clone(),
        status: report.outcome.status().to_string(),
        message: report.outcome.message(),
        plan: plan
            .map(|p| p.steps.iter().map(ToString::to_string).collect())
            .unwrap_or_default(),
        seconds: report.seconds + a.seconds,
        verdict: serde_json::to_value(a.verdict)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        verdict_text: a.verdict_text.clone(),
        goal_reachable: plan.is_some(),
        involved_actions_rate: a.involved_actions_rate,
        unused_actions: a.unused_actions.clone(),
        unreachable_actions: a
            .unreachable_actions
            .iter()
            .map(|u| u.action.clone())
            .collect(),
        unreachable_goals: a.unreachable_goals.iter().map(|g| g.goal.clone()).collect(),
        findings: a.diagnostics.clone(),
    }
}
