//! The session: starting one (a goal, a scenario, a model opened from a file, a resumed session),
//! the engine's reports folded into the run state, review requests, idleness and the engine's end.
//! The app never holds a model of its own: what the screens show is the fold of the journal.

use super::{Activity, App, Overlay, Pane, PlanTrace, Screen, Session};
use crate::pipeline::{Command, Event, Progress, RunReport, RunState};
use crate::tui::msg::Effect;
use crate::tui::EngineEnded;
use std::path::PathBuf;

/// Said when the demo provider is asked for a goal of one's own (as the CLI says it).
pub const DEMO_GOAL: &str = "the demo provider has no script for your goal: it replays the scripted 'gripper' run (set OPENAI_API_KEY, ANTHROPIC_API_KEY or --base-url for a live model)";

impl App {
    /// Opens a model from a file without any LLM: a session is started on it (so edits, repairs,
    /// step 4 and exports are journaled like any other).
    pub(super) fn open_model(&mut self, text: String, label: String) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.run = RunState::default();
        self.review_diff = None;
        self.focus = Pane::Model;
        self.session = Session::Starting { busy: false };
        self.starting(Effect::OpenSession { text, label })
    }

    pub(super) fn start_run(&mut self, goal: String, scenario: Option<String>) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.session = Session::Starting { busy: true };
        self.started = self.now;
        self.worked_before = std::time::Duration::ZERO;
        self.elapsed = std::time::Duration::ZERO;
        self.run = RunState::default();
        self.review_diff = None;
        self.focus = Pane::Plan;
        if self.opts.demo && scenario.is_none() {
            self.warn(DEMO_GOAL);
        }
        self.starting(Effect::StartRun { goal, scenario })
    }

    pub(super) fn resume(&mut self, dir: PathBuf) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.session = Session::Starting { busy: false };
        self.started = self.now;
        self.starting(Effect::Resume(dir))
    }

    /// Remembers how the session is being started, so `r` can try again if it fails.
    fn starting(&mut self, e: Effect) -> Vec<Effect> {
        self.failure = None;
        self.retry = Some(e.clone());
        vec![e]
    }

    /// The session could not start: the reason is shown as an error (on the message line and in
    /// the plan pane), and `r` tries again.
    pub(super) fn on_start_failed(&mut self, err: crate::tui::StartError) {
        self.session = Session::Closed;
        let hint = match self.retry {
            Some(Effect::Resume(_)) | None => "",
            Some(_) => " (--sessions DIR sets where sessions are made)",
        };
        let text = format!("cannot start: {err} — r tries again{hint}");
        self.failure = Some(text.clone());
        self.error(text);
    }

    /// `r`: try the failed start again, or resume a run an LLM failure stopped (the engine is
    /// stopped first; the resume starts when it has ended, as `--resume` would).
    pub(super) fn retry(&mut self) -> Vec<Effect> {
        if self.failure.is_none() {
            self.warn("nothing failed: r retries a failed start or LLM call");
            return Vec::new();
        }
        if let Session::Open {
            resume_when_ended, ..
        } = &mut self.session
        {
            *resume_when_ended = true;
            self.info("stopping the session to resume it…");
            return vec![Effect::CancelRun];
        }
        let Some(e) = self.retry.clone() else {
            self.warn("nothing to retry");
            return Vec::new();
        };
        self.failure = None;
        self.session = Session::Starting {
            busy: !matches!(e, Effect::OpenSession { .. }),
        };
        self.started = self.now;
        vec![e]
    }

    /// `Esc` while an LLM call runs: the engine aborts its request and journals the cancel; the run
    /// stops there and `r` asks the same step again (the session stays open; `q` still quits).
    pub(super) fn cancel_call(&mut self) -> Vec<Effect> {
        if self.run.in_flight.is_none() || !self.session.engine_open() {
            self.warn("no LLM call is running: Esc cancels one while it runs; q quits");
            return Vec::new();
        }
        self.info("cancelling the LLM call…");
        vec![Effect::Command(Command::CancelCall)]
    }

    /// `c`: reopen the finished run for more correction iterations on the current model.
    pub(super) fn start_correction(&mut self) -> Vec<Effect> {
        if self.session.running() {
            self.warn("a run is already in progress");
            return Vec::new();
        }
        if self.opts.demo {
            self.warn("c needs a live model; the demo only replays its scripts");
            return Vec::new();
        }
        if self.current().is_none() {
            self.warn("no model to correct");
            return Vec::new();
        }
        if !self.session.engine_open() {
            self.warn("no session is open");
            return Vec::new();
        }
        self.session.work_started();
        // The clock goes on from the session's time so far.
        self.worked_before = self.elapsed;
        self.started = self.now;
        vec![Effect::Command(Command::Continue)]
    }

    /// The shell started the engine of a session: its state so far is the journal's fold.
    pub(super) fn on_session_started(
        &mut self,
        dir: PathBuf,
        state: RunState,
        worked: std::time::Duration,
    ) {
        self.run = state;
        // The clock reads the session's working time: what its journal shows before this process,
        // then this process's time from here on.
        self.worked_before = worked;
        self.elapsed = worked;
        self.started = self.now;
        self.refresh_review();
        self.failure = None;
        self.retry = Some(Effect::Resume(dir.clone()));
        let activity = if self.run.resumable() && self.run.started {
            Activity::Working
        } else {
            Activity::Idle
        };
        self.session = Session::Open {
            activity,
            resume_when_ended: false,
        };
        self.info(format!("session: {}", dir.display()));
        self.session_dir = Some(dir);
    }

    pub(super) fn on_progress(&mut self, p: Progress) -> Vec<Effect> {
        match p {
            Progress::Delta { step, text } => {
                if self.stream_step != Some(step) {
                    self.stream.clear();
                    self.stream_step = Some(step);
                }
                // Keep the visible tail bounded whatever the model writes.
                if self.stream.len() < 1 << 20 {
                    self.stream.push_str(&text);
                }
            }
            Progress::Working { what } => self.working = Some(what),
            Progress::Notice(n) => self.warn(n),
            Progress::ReviewRequested => return self.on_review_requested(),
            Progress::Idle => {
                self.session.work_done();
                self.working = None;
            }
            Progress::Exported(r) => self.on_exported(r),
            Progress::BehaviourChosen(r) => self.on_behaviour_chosen(r),
            Progress::Event(e) => self.on_event(&e),
            Progress::Step4Plan { job, plan } => self.on_step4_plan(job, plan),
        }
        Vec::new()
    }

    fn on_event(&mut self, e: &Event) {
        match e {
            Event::PromptSent { step, .. } => {
                self.stream.clear();
                self.stream_step = Some(*step);
                self.session.work_started();
            }
            Event::Continued { .. } | Event::Resumed { .. } => self.session.work_started(),
            Event::FeedbackChosen { .. } => {
                self.stage.marked.clear();
                self.session.work_started()
            }
            Event::Decided { .. } | Event::PlanTextAccepted { .. } | Event::RolledBack { .. } => {
                self.session.decided();
                self.trace = PlanTrace::NotAsked;
                self.plan_step = 0;
            }
            Event::Step4Started { .. } => {
                self.step4_since = self.now;
                self.step4_plans.clear();
            }
            Event::Planned { .. } => {
                // Marks name entries of the result this one replaces.
                self.stage.marked.clear();
                self.step4_plans.clear();
                self.trace = PlanTrace::NotAsked;
                self.plan_step = 0;
                self.scroll[Pane::Step4.index()] = 0;
            }
            Event::RunFinished { reason, .. } => {
                // Why it ended, on the message line too (a stop the human chose says so).
                self.working = Some(format!("finished: {reason}"));
                self.info(format!("the run finished: {reason}"));
            }
            Event::LlmCancelled { step, .. } => {
                self.stream.clear();
                self.failure = Some(format!(
                    "{}: you cancelled the LLM call — r asks again; to resume later: {}",
                    step.label(),
                    self.resume_command()
                ));
                self.info(format!(
                    "{}: LLM call cancelled — r asks again, q quits",
                    step.label()
                ));
            }
            Event::LlmFailed { step, error, .. } => {
                // What to do first (the error can be long): on the message line, and in full in
                // the plan pane, with the command that resumes the session later.
                self.failure = Some(format!(
                    "{}: the LLM call failed — r retries; to resume later: {}\n\n{error}",
                    step.label(),
                    self.resume_command()
                ));
                self.error(format!("{} failed — r retries: {error}", step.label()));
            }
            _ => {}
        }
        self.run.apply(e);
        self.refresh_review();
        if let Event::Planned { summary, .. } = e {
            if self.run.plan_for_current() == Some(summary) {
                // With the behaviour verdicts (what a new suite or reference is run again for).
                let mut said = format!("step 4: {} — {}", summary.status, summary.verdict_text);
                if let Some(b) = &summary.behaviour {
                    said.push_str(&format!("; {}", b.verdict_line()));
                }
                if let Some(r) = &summary.reference {
                    said.push_str(&format!("; {}", r.verdict_line()));
                }
                self.info(said);
            }
        }
    }

    pub(super) fn on_review_requested(&mut self) -> Vec<Effect> {
        self.session.set_activity(Activity::Review);
        self.session.work_done();
        if self.auto {
            self.session.decided();
            return vec![Effect::Command(Command::Decide(self.auto_decision()))];
        }
        if self.overlay.is_none() {
            self.overlay = Some(Overlay::Review {
                scroll: [0, 0],
                right: false,
            });
        }
        Vec::new()
    }

    pub(super) fn on_run_ended(&mut self, r: Result<RunReport, EngineEnded>) -> Vec<Effect> {
        let resume = matches!(
            self.session,
            Session::Open {
                resume_when_ended: true,
                ..
            }
        );
        self.session = Session::Closed;
        self.working = None;
        if resume {
            if let Some(dir) = self.session_dir.clone() {
                return self.retry_resume(dir);
            }
        }
        match r {
            Ok(rep) => self.info(format!("session closed: {}", rep.reason)),
            Err(e) => {
                let text = format!("run stopped: {e} — resume with {}", self.resume_command());
                self.failure = Some(text.clone());
                self.error(text);
            }
        }
        Vec::new()
    }

    fn retry_resume(&mut self, dir: PathBuf) -> Vec<Effect> {
        self.failure = None;
        self.session = Session::Starting { busy: true };
        self.retry = Some(Effect::Resume(dir.clone()));
        vec![Effect::Resume(dir)]
    }

    /// How to pick this session up again from a shell.
    pub fn resume_command(&self) -> String {
        match &self.session_dir {
            Some(d) => format!("pddl-forge --resume {}", d.display()),
            None => "pddl-forge --resume DIR".into(),
        }
    }
}
