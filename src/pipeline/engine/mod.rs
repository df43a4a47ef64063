//! The engine: performs what `RunState::next` decides — LLM calls, reviews, repairs, step 4 — and
//! journals one event per step. It runs without any UI: progress goes out on a channel. Headless, it
//! accepts every proposal and returns when the run is done. Given a command channel (the TUI), it is
//! the session's one writer: reviews, roll backs, edits, repairs, step 4 and exports are commands it
//! journals, and after the run finishes it stays and serves them until the channel closes.

mod behaviour_commands;
mod commands;
mod llm_call;
mod step4;

use super::backend::Backend;
use super::event::{Actor, Event, Origin, Step, Verdict};
use super::journal::{self, Journal, JournalError};
use super::metrics::RunReport;
use super::outputs::{self, ExportError};
use super::state::{Next, Pending, RunConfig, RunState};
use crate::check::{check, read_and_check, repair};
use crate::llm::prompt::PromptError;
use crate::llm::{CancellationToken, ProviderKind};
use crate::model::to_json_string;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tokio::sync::mpsc;

pub use crate::plan::Planner;
pub use step4::{step4_threads_running, summarize, summarize_improving};

/// Longest raw reply kept in the journal when it could not be read.
const MAX_RAW: usize = 256 * 1024;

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
    /// Step 4 with the built-in planner goes on from its first plan to cheaper ones while time is
    /// left within the limit (`plan::step4_improving`).
    pub improve: bool,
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
            improve: false,
        }
    }
}

/// What the engine tells a UI as it works.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    /// An event was journaled (the UI folds it into its own `RunState`).
    Event(Box<Event>),
    /// Text streamed from the LLM for `step`.
    Delta { step: Step, text: String },
    /// A step started: the UI shows a spinner.
    Working { what: String },
    /// Something the user should read (e.g. an edit that does not parse, a refused command).
    Notice(String),
    /// The pending proposal waits for a decision (`Command::Decide`).
    ReviewRequested,
    /// The run is done; the engine waits for commands.
    Idle,
    /// The answer to `Command::Export`: the directory written, or why not.
    Exported(Result<String, ExportError>),
    /// The answer to `Command::ChooseSuite`, `Command::ChooseReference` and
    /// `Command::ChooseAlignment`: what the run checks now, or why the files (or the alignment)
    /// cannot be used (naming the file and the problem).
    BehaviourChosen(Result<String, String>),
    /// Step 4 `job` found a plan and validated it on the model (improving: each cheaper one too);
    /// progress only, not journaled: its `planned` event holds the plan it ends with.
    Step4Plan {
        job: u64,
        plan: crate::plan::ImprovedPlan,
    },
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
    /// Reject the proposal and stop: the previous model stays, no LLM is asked again, and the run
    /// finishes (`c` continues it).
    RejectAndStop,
}

/// What a human asks the engine to do (the TUI sends these; each is journaled when it changes
/// anything, and refused with a `Progress::Notice` when it cannot be done now).
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Decide the pending proposal.
    Decide(Decision),
    /// Make the timeline's proposal at this index the current model again.
    RollBack { to: usize },
    /// Replace the current model by a human's edit (checked; kept only when it can be read).
    Edit(String),
    /// Propose the deterministic repairs of the current model, for review.
    Repair,
    /// Propose a finding's fix applied to a draft of the current model (a human's edit, checked and
    /// reviewed). `fingerprint` names the model the fix was computed for: a fix for another model
    /// is refused.
    ApplyFix {
        fingerprint: crate::digest::Fingerprint,
        code: crate::diagnostic::Code,
        path: String,
        fix: crate::diagnostic::Fix,
    },
    /// Run step 4 on the current model (cancelling a step 4 that runs).
    Plan(Planner),
    /// Cancel the running step 4.
    CancelStep4,
    /// Reopen a finished run for more correction iterations.
    Continue,
    /// Write the run's files into a directory.
    Export { dir: PathBuf, overwrite: bool },
    /// Cancel the running LLM call (its request is aborted; journaled; the run stops, resumable).
    CancelCall,
    /// Send these failing items of the current model's behaviour to the LLM as one behaviour round
    /// (its answer reviewed like any proposal). `fingerprint` names the model their verdicts were
    /// computed for: items of another model are refused, as are passes and unknowns.
    SendFeedback {
        fingerprint: crate::digest::Fingerprint,
        items: Vec<crate::pipeline::behaviour_feedback::ChosenItem>,
    },
    /// Make this manifest the run's behaviour test suite (`None`: none), once it reads; step 4's
    /// behaviour part then runs again on the current model.
    ChooseSuite(Option<PathBuf>),
    /// Make this domain (and problem) the run's reference (empty: none), once it reads; step 4's
    /// behaviour part then runs again on the current model.
    ChooseReference(Vec<PathBuf>),
    /// Make this the alignment of the model's names with the reference's (`None`: none, back to
    /// `--align` and the proposal), once its names read against both; `fingerprint` names the
    /// model it was made for (another model's is refused). Step 4's behaviour part then runs
    /// again on the current model.
    ChooseAlignment {
        fingerprint: crate::digest::Fingerprint,
        alignment: Option<Box<crate::behaviour::Alignment>>,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Journal(#[from] JournalError),
    #[error(transparent)]
    Prompt(#[from] PromptError),
    #[error("cancelled; the session can be resumed")]
    Cancelled,
    #[error("cannot write {path}: {source}")]
    Output {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The run's files could not be written into the session directory.
    #[error("cannot write {path}: {source}")]
    Outputs { path: PathBuf, source: ExportError },
    #[error("{} line {line}: {why}; the session is not resumed and nothing was written", journal.display())]
    Distrusted {
        journal: PathBuf,
        line: usize,
        why: super::verify::Distrust,
    },
    #[error(
        "{} was made with {made_with}; a resume continues with the same provider and model",
        dir.display()
    )]
    OtherBackend { dir: PathBuf, made_with: String },
}

/// One run of the pipeline over a session directory.
pub struct Engine {
    backend: Backend,
    opts: EngineOptions,
    dir: PathBuf,
    journal: Journal,
    state: RunState,
    progress: Option<mpsc::UnboundedSender<Progress>>,
    /// Commands from a human (the TUI). `None`: headless, every proposal is accepted.
    commands: Option<mpsc::UnboundedReceiver<Command>>,
    cancel: CancellationToken,
    job: Option<step4::Job>,
    next_job: u64,
    /// Events journaled by this process, and the count when outputs, a review request or idleness
    /// were last announced (so each is announced once per change).
    events: usize,
    written_at: Option<usize>,
    announced_at: Option<usize>,
    /// [`Engine::resume_notes`].
    notes: Vec<String>,
    /// Commands that came while an LLM call ran, served (in order) once it is over.
    queued: std::collections::VecDeque<Command>,
}

impl Engine {
    /// Starts a new run in `dir` (created). Whether `dir` holds a session already is decided holding
    /// its lock, so of two starts racing for one directory exactly one makes the session; the other
    /// is refused and writes nothing.
    pub fn start(
        dir: &Path,
        backend: Backend,
        opts: EngineOptions,
        goal: &str,
        scenario: Option<&str>,
    ) -> Result<Engine, EngineError> {
        let journal = Journal::create(dir)?;
        let mut e = Engine::with(dir, backend, opts, journal, RunState::default());
        let c = &e.opts.config;
        let started = Event::RunStarted {
            version: env!("CARGO_PKG_VERSION").to_string(),
            goal: goal.to_string(),
            scenario: scenario.map(str::to_string),
            provider: e.backend.provider_kind(),
            model: e.backend.model_name(),
            max_iterations: c.max_iterations,
            repairs: c.repairs,
            reachability_feedback: c.reachability_feedback,
            base_url: e.backend.base_url(),
            tests: c.tests.as_ref().map(|p| p.display().to_string()),
            reference: c
                .reference
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            align: c.align.as_ref().map(|p| p.display().to_string()),
        };
        e.record(started)?;
        Ok(e)
    }

    /// The run journaled in `dir`, folded, without taking its lock or changing anything: how it was
    /// made (provider, model, base URL, scenario) decides the backend a resume needs. A complete line
    /// that does not decode as an event is an error naming its line (a torn last line is dropped).
    pub fn recorded(dir: &Path) -> Result<RunState, EngineError> {
        let events = journal::read::<Event>(dir)?.events;
        started(dir, RunState::replay(&events))
    }

    /// Resumes the run journaled in `dir` from its last complete event. A run that stopped on an LLM
    /// failure retries the failed step (same prompt, a new attempt); a run that finished otherwise
    /// stays finished (`run` only rewrites its outputs). A step 4 the stopped process left running
    /// is journaled as interrupted.
    ///
    /// Everything is decided holding the session's lock, before anything is changed: a session that
    /// is in use, holds no run, has a line that does not decode, a line a run could not have written
    /// there, or a verdict its model does not bear out ([`super::verify::journal`]), or was made with
    /// another provider than `backend` is refused as it is — no torn tail cut, no temporary removed,
    /// nothing journaled, no output rewritten.
    pub fn resume(
        dir: &Path,
        backend: Backend,
        opts: EngineOptions,
    ) -> Result<Engine, EngineError> {
        let locked = Journal::lock::<Event>(dir)?;
        let state = started(dir, RunState::replay(&locked.replay.events))?;
        let limits = crate::plan::Limits::standard(opts.plan_timeout);
        if let Err(r) = super::verify::journal(&locked.replay.events, &limits) {
            return Err(EngineError::Distrusted {
                journal: dir.join(journal::JOURNAL_FILE),
                line: r.line,
                why: r.why,
            });
        }
        if let Some(made_with) = other_backend(&state, &backend) {
            return Err(EngineError::OtherBackend {
                dir: dir.to_path_buf(),
                made_with,
            });
        }
        let notes = torn_writes(dir, &locked.replay.events);
        let (_, journal) = locked.into_journal()?;
        let mut e = Engine::with(dir, backend, opts, journal, state);
        e.notes = notes;
        e.opts.config.max_iterations = e.state.max_iterations;
        e.opts.config.repairs = e.state.repairs;
        e.opts.config.reachability_feedback = e.state.reachability_feedback;
        e.opts.config.tests = e.state.tests.as_ref().map(PathBuf::from);
        e.opts.config.reference = e.state.reference.iter().map(PathBuf::from).collect();
        e.opts.config.align = e.state.align.as_ref().map(PathBuf::from);
        if let Some(run) = e.state.step4_running.clone() {
            e.record(step4::interrupted(&run))?;
        }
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
            commands: None,
            cancel: CancellationToken::new(),
            job: None,
            next_job: 1,
            events: 0,
            written_at: None,
            announced_at: None,
            notes: Vec::new(),
            queued: std::collections::VecDeque::new(),
        }
    }

    /// What a resume found that a human should know (a set of files a stopped write left torn);
    /// also sent as notices when the engine runs.
    pub fn resume_notes(&self) -> &[String] {
        &self.notes
    }

    pub fn with_progress(mut self, tx: mpsc::UnboundedSender<Progress>) -> Engine {
        self.progress = Some(tx);
        self
    }
    /// Human mode: proposals wait for `Command::Decide`, and the engine serves commands after the
    /// run is done, until the sender is dropped.
    pub fn with_commands(mut self, rx: mpsc::UnboundedReceiver<Command>) -> Engine {
        self.commands = Some(rx);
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

    /// Records a model opened from a file as the run's accepted model (no LLM step 1 or 2). The run
    /// is then finished (nothing was asked of an LLM); `Command::Continue` starts the correction loop.
    pub fn open_model(&mut self, text: &str, from: &str) -> Result<(), EngineError> {
        self.record(Event::PlanTextAccepted {
            text: String::new(),
            edited: false,
        })?;
        self.propose(text, Origin::Opened)?;
        if matches!(self.state.pending, Some(Pending::Model { .. })) {
            self.decided(0, Verdict::Accept, Actor::Open)?;
        }
        let errors = self.state.current_errors();
        self.record(Event::RunFinished {
            completed: errors == Some(0),
            reason: match errors {
                Some(n) => format!("opened {from} ({n} error(s)); no LLM step has run"),
                None => format!("{from} could not be read as a model"),
            },
        })
    }

    fn send(&self, p: Progress) {
        if let Some(tx) = &self.progress {
            let _ = tx.send(p);
        }
    }

    fn notice(&self, text: impl Into<String>) {
        self.send(Progress::Notice(text.into()));
    }

    fn record(&mut self, e: Event) -> Result<(), EngineError> {
        self.journal.append_stamped(&e)?;
        self.state.apply(&e);
        self.events += 1;
        if matches!(
            e,
            Event::Decided {
                verdict: Verdict::Accept,
                ..
            } | Event::RolledBack { .. }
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

    /// Runs until the pipeline finishes (or is cancelled), writing the run's files into the session
    /// directory. With a command channel it then serves commands until the channel closes.
    pub async fn run(&mut self) -> Result<RunReport, EngineError> {
        let result = self.drive().await;
        if let Some(job) = self.job.take() {
            job.cancel();
        }
        result?;
        Ok(RunReport::of(&self.state))
    }

    async fn drive(&mut self) -> Result<(), EngineError> {
        for n in std::mem::take(&mut self.notes) {
            self.notice(n);
        }
        loop {
            if self.cancel.is_cancelled() {
                return Err(EngineError::Cancelled);
            }
            let next = match self.commands {
                Some(_) => self.state.next_reviewed(),
                None => self.state.next(),
            };
            match next {
                Next::Done => {
                    if self.written_at != Some(self.events) {
                        self.write_outputs()?;
                        self.written_at = Some(self.events);
                    }
                    if self.commands.is_none() {
                        return Ok(());
                    }
                    self.announce(Progress::Idle);
                    if !self.wait().await? {
                        return Ok(());
                    }
                }
                Next::Finish { completed, reason } => {
                    self.record(Event::RunFinished { completed, reason })?
                }
                Next::Call(step) => self.call(step).await?,
                Next::Review if self.commands.is_none() => {
                    self.decide(Decision::Accept, Actor::Auto)?
                }
                Next::Review => {
                    self.announce(Progress::ReviewRequested);
                    if !self.wait().await? {
                        return Ok(());
                    }
                }
                Next::Repair => self.repair()?,
                Next::Plan => {
                    let planner = self.opts.planner.clone();
                    if !self.job_runs_for_current() {
                        self.start_step4(planner)?;
                    }
                    if !self.wait().await? {
                        return Ok(());
                    }
                }
                Next::Process(step) => self.process(step)?,
            }
        }
    }

    /// Sends a review request or idleness once per state change.
    fn announce(&mut self, p: Progress) {
        if self.announced_at != Some(self.events) {
            self.announced_at = Some(self.events);
            self.send(p);
        }
    }

    /// Waits for a command, the running step 4, or the cancel token. `false`: the command channel
    /// closed and there is nothing else to wait for.
    async fn wait(&mut self) -> Result<bool, EngineError> {
        if let Some(c) = self.queued.pop_front() {
            self.command(c)?;
            return Ok(true);
        }
        enum Woke {
            Command(Option<Command>),
            Job(Box<step4::JobResult>),
            Cancelled,
        }
        let woke = {
            let commands = self.commands.as_mut();
            let job = self.job.as_mut();
            let has_job = job.is_some();
            tokio::select! {
                c = async {
                    match commands {
                        Some(rx) => rx.recv().await,
                        None => std::future::pending().await,
                    }
                } => Woke::Command(c),
                r = async {
                    match job {
                        Some(j) => j.finished().await,
                        None => std::future::pending().await,
                    }
                }, if has_job => Woke::Job(Box::new(r)),
                _ = self.cancel.cancelled() => Woke::Cancelled,
            }
        };
        match woke {
            Woke::Cancelled => Err(EngineError::Cancelled),
            Woke::Job(r) => {
                self.finish_step4(*r)?;
                Ok(true)
            }
            Woke::Command(Some(c)) => {
                self.command(c)?;
                Ok(true)
            }
            Woke::Command(None) => {
                self.commands = None;
                // Headless from here: a job still running is awaited by the loop.
                Ok(self.job.is_some())
            }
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

    /// Applies a decision to the pending proposal.
    fn decide(&mut self, decision: Decision, by: Actor) -> Result<(), EngineError> {
        let Some(pending) = self.state.pending.clone() else {
            return self.decide_unreadable(decision, by);
        };
        match (pending, decision) {
            (Pending::PlanText(text), Decision::Accept) => self.record(Event::PlanTextAccepted {
                text,
                edited: false,
            }),
            (Pending::PlanText(_), Decision::Replace(text)) => {
                self.record(Event::PlanTextAccepted { text, edited: true })
            }
            (Pending::PlanText(_), Decision::Reject { note, ask_again }) => {
                self.decided(0, Verdict::Reject { note, ask_again }, by)
            }
            (pending, Decision::RejectAndStop) => {
                let (iteration, what) = match &pending {
                    Pending::PlanText(_) => (0, "the textual plan".to_string()),
                    Pending::Model {
                        iteration, current, ..
                    } => (*iteration, format!("iteration {}", current.at)),
                };
                self.decided(iteration, Verdict::KEEP_PREVIOUS, by)?;
                // A proposal made after the run finished (repairs, a fix) stops nothing more.
                if self.state.finished.is_some() {
                    return Ok(());
                }
                let errors = self.state.current_errors();
                self.record(Event::RunFinished {
                    completed: errors == Some(0),
                    reason: format!(
                        "stopped by you after rejecting {what}; c continues the correction loop"
                    ),
                })
            }
            (Pending::Model { iteration, .. }, Decision::Accept) => {
                self.decided(iteration, Verdict::Accept, by)
            }
            (Pending::Model { iteration, .. }, Decision::Reject { note, ask_again }) => {
                self.decided(iteration, Verdict::Reject { note, ask_again }, by)
            }
            (Pending::Model { iteration, .. }, Decision::Replace(text)) => {
                let Some((json, diagnostics)) = self.read_edit(&text) else {
                    return Ok(()); // still pending: asked again
                };
                self.decided(iteration, Verdict::KEEP_PREVIOUS, by)?;
                self.accept_edit(iteration, json, diagnostics, by)
            }
        }
    }

    /// A decision about an LLM reply that could not be read (shown to a human first): rejected and
    /// asked again (fed back with why, and the note), or rejected and the run stopped. There is
    /// nothing to accept or edit.
    fn decide_unreadable(&mut self, decision: Decision, by: Actor) -> Result<(), EngineError> {
        let Some(it) = self.state.unreadable_waiting() else {
            self.notice("nothing is waiting for a decision");
            return Ok(());
        };
        let (iteration, at) = (it.iteration, self.state.unreadable_review.unwrap_or(0));
        match decision {
            Decision::Reject { note, .. } => self.decided(
                iteration,
                Verdict::Reject {
                    note,
                    ask_again: true,
                },
                by,
            ),
            Decision::RejectAndStop => {
                self.decided(iteration, Verdict::KEEP_PREVIOUS, by)?;
                let errors = self.state.current_errors();
                self.record(Event::RunFinished {
                    completed: errors == Some(0),
                    reason: format!(
                        "stopped by you after the unreadable reply of iteration {at}; c continues the correction loop"
                    ),
                })
            }
            Decision::Accept | Decision::Replace(_) => {
                self.notice(
                    "the reply could not be read: nothing to accept — n asks again, r stops",
                );
                Ok(())
            }
        }
    }

    /// Journals a decision about the proposal of `iteration`.
    fn decided(
        &mut self,
        iteration: usize,
        verdict: Verdict,
        by: Actor,
    ) -> Result<(), EngineError> {
        self.record(Event::Decided {
            iteration,
            verdict,
            by,
        })
    }

    /// A human's edit read and checked: its canonical JSON and diagnostics, or `None` (with a
    /// notice saying why) when it cannot be read.
    fn read_edit(&self, text: &str) -> Option<(String, Vec<crate::diagnostic::Diagnostic>)> {
        let (json, diagnostics) = read_and_check(text);
        if json.is_none() {
            let why = diagnostics
                .first()
                .map(|d| d.message.clone())
                .unwrap_or_default();
            self.notice(format!("the edited model cannot be read: {why}"));
        }
        Some((json?, diagnostics))
    }

    /// A human's edit, proposed and accepted at once (the human made it).
    fn accept_edit(
        &mut self,
        iteration: usize,
        json: String,
        diagnostics: Vec<crate::diagnostic::Diagnostic>,
        by: Actor,
    ) -> Result<(), EngineError> {
        self.record(Event::ModelProposed {
            iteration,
            origin: Origin::Edit,
            model: Some(json),
            raw: None,
            diagnostics,
            edits: Vec::new(),
        })?;
        self.decided(iteration, Verdict::Accept, by)
    }

    /// Proposes the deterministic repairs of the current model (reviewed like any proposal), or
    /// journals that none applies.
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
            what: format!("proposed {} deterministic repair(s)", r.edits.len()),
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

    /// Writes the run's files into the session directory (the same writer as the TUI's export).
    fn write_outputs(&mut self) -> Result<(), EngineError> {
        let files = outputs::files(&self.state);
        outputs::write(&self.dir, &files, true).map_err(|source| EngineError::Outputs {
            path: self.dir.clone(),
            source,
        })?;
        Ok(())
    }
}

impl Drop for Engine {
    /// A step 4 still running when the engine goes away is cancelled (its thread stops at the next
    /// limit check; nothing waits for it).
    fn drop(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel();
        }
    }
}

/// The sets of files a write stopped midway: the session directory's own and each directory an
/// export was journaled as started in. A write that got as far as its manifest is finished
/// ([`export_set::recover`]); what cannot be is reported torn ([`outputs::torn`]) — the session's
/// own set is written again when the run is done, an export is the human's to do again.
fn torn_writes(dir: &Path, events: &[Event]) -> Vec<String> {
    let mut dirs: Vec<&Path> = vec![dir];
    for e in events {
        if let Event::ExportStarted { dir: d, .. } = e {
            if !dirs.contains(&Path::new(d)) {
                dirs.push(Path::new(d));
            }
        }
    }
    let mut notes = Vec::new();
    for (i, d) in dirs.into_iter().enumerate() {
        let finished = super::export_set::recover(d);
        if finished > 0 {
            notes.push(format!(
                "a write to {} stopped midway; it was finished: {finished} file(s) put in place",
                crate::text::sanitize_line(&d.display().to_string())
            ));
        }
        match outputs::torn(d) {
            Some(t) if i == 0 => notes.push(format!(
                "{t}; they are written again as one set when the run is done"
            )),
            Some(t) => notes.push(format!("an export did not finish: {t}; export again (x)")),
            None => {}
        }
    }
    notes
}

/// `state` when it holds a started run, else why `dir` cannot be resumed.
fn started(dir: &Path, state: RunState) -> Result<RunState, EngineError> {
    if !state.started {
        return Err(JournalError::NoSession(dir.to_path_buf()).into());
    }
    Ok(state)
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

/// What the session was made with when `backend` is another provider, model or API root (`None`:
/// the same). A session recorded before base URLs were journaled is compared on the rest.
fn other_backend(state: &RunState, backend: &Backend) -> Option<String> {
    let trim = |u: &str| u.trim_end_matches('/').to_string();
    let same_url = match (&state.base_url, backend.base_url()) {
        (Some(a), Some(b)) => trim(a) == trim(&b),
        _ => true,
    };
    let same = state.provider == Some(backend.provider_kind())
        && (backend.is_demo() || state.model_name == backend.model_name())
        && same_url;
    let describe = |provider: Option<ProviderKind>, model: &str, url: Option<&str>| {
        let name = provider.map_or("", ProviderKind::name);
        match url {
            _ if provider == Some(ProviderKind::Demo) => "the demo provider".to_string(),
            Some(url) => format!("{name} ({model} at {url})"),
            None => format!("{name} ({model})"),
        }
    };
    (!same).then(|| {
        format!(
            "{}, not {}",
            describe(state.provider, &state.model_name, state.base_url.as_deref()),
            describe(
                Some(backend.provider_kind()),
                &backend.model_name(),
                backend.base_url().as_deref()
            )
        )
    })
}
