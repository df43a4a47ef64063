//! The session: starting one (a goal, a scenario, a model opened from a file, a resumed session),
//! the engine's reports folded into the run state, review requests, idleness and the engine's end.
//! The app never holds a model of its own: what the screens show is the fold of the journal.

use super::{App, Overlay, Pane, Screen};
use crate::pipeline::{Command, Decision, Event, Progress, RunReport, RunState};
use crate::tui::msg::Effect;
use std::path::PathBuf;

impl App {
    /// Opens a model from a file without any LLM: a session is started on it (so edits, repairs,
    /// step 4 and exports are journaled like any other).
    pub(super) fn open_model(&mut self, text: String, label: String) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.run = RunState::default();
        self.focus = Pane::Model;
        vec![Effect::OpenSession { text, label }]
    }

    pub(super) fn start_run(&mut self, goal: String, scenario: Option<String>) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.running = true;
        self.started = self.now;
        self.run = RunState::default();
        self.focus = Pane::Plan;
        vec![Effect::StartRun { goal, scenario }]
    }

    pub(super) fn resume(&mut self, dir: PathBuf) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.started = self.now;
        vec![Effect::Resume(dir)]
    }

    /// `c`: reopen the finished run for more correction iterations on the current model.
    pub(super) fn start_correction(&mut self) -> Vec<Effect> {
        if self.running {
            self.notice = Some("a run is already in progress".into());
            return Vec::new();
        }
        if self.opts.demo {
            self.notice = Some("the demo provider only replays its scripted scenarios; configure a live model to correct your own".into());
            return Vec::new();
        }
        if self.current().is_none() {
            self.notice = Some("no model to correct".into());
            return Vec::new();
        }
        if !self.engine {
            self.notice = Some("no session is open".into());
            return Vec::new();
        }
        self.running = true;
        self.started = self.now;
        vec![Effect::Command(Command::Continue)]
    }

    /// The shell started the engine of a session: its state so far is the journal's fold.
    pub(super) fn on_session_started(&mut self, dir: PathBuf, state: RunState) {
        self.run = state;
        self.engine = true;
        self.running = self.run.resumable() && self.run.started;
        self.notice = Some(format!("session: {}", dir.display()));
        self.session = Some(dir);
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
            Progress::Notice(n) => self.notice = Some(n),
            Progress::ReviewRequested => return self.on_review_requested(),
            Progress::Idle => {
                self.running = false;
                self.working = None;
            }
            Progress::Exported(r) => self.on_exported(r),
            Progress::Event(e) => self.on_event(&e),
        }
        Vec::new()
    }

    fn on_event(&mut self, e: &Event) {
        match e {
            Event::PromptSent { step, .. } => {
                self.stream.clear();
                self.stream_step = Some(*step);
                self.running = true;
            }
            Event::Continued { .. } | Event::Resumed { .. } => self.running = true,
            Event::Decided { .. } | Event::PlanTextAccepted { .. } | Event::RolledBack { .. } => {
                self.review_waiting = false;
                self.trace = None;
                self.plan_step = 0;
            }
            Event::Step4Started { .. } => self.step4_since = self.now,
            Event::Planned { .. } => {
                self.trace = None;
                self.plan_step = 0;
                self.scroll[Pane::Step4.index()] = 0;
            }
            Event::RunFinished { reason, .. } => self.working = Some(format!("finished: {reason}")),
            _ => {}
        }
        self.run.apply(e);
        if let Event::Planned { summary, .. } = e {
            if self.run.plan_for_current() == Some(summary) {
                self.notice = Some(format!(
                    "step 4: {} — {}",
                    summary.status, summary.verdict_text
                ));
            }
        }
    }

    pub(super) fn on_review_requested(&mut self) -> Vec<Effect> {
        self.review_waiting = true;
        self.running = false;
        if self.auto {
            self.review_waiting = false;
            return vec![Effect::Command(Command::Decide(Decision::Accept))];
        }
        if self.overlay.is_none() {
            self.overlay = Some(Overlay::Review { scroll: 0 });
        }
        Vec::new()
    }

    pub(super) fn on_run_ended(&mut self, r: Result<RunReport, String>) {
        self.running = false;
        self.engine = false;
        self.working = None;
        self.review_waiting = false;
        self.notice = Some(match r {
            Ok(rep) => format!("session closed: {}", rep.reason),
            Err(e) => format!("run stopped: {e}"),
        });
    }
}
