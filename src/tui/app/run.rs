//! The run: starting one (a goal, a scenario, a correction of the current model, a resumed session),
//! the session the shell started for it, the engine's progress, review requests, and its end; and
//! opening a model without any run.

use super::{App, Overlay, Pane, Screen};
use crate::model::read_model;
use crate::pipeline::engine::read_and_check;
use crate::pipeline::state::Current;
use crate::pipeline::{Decision, Event, Progress, RunReport, RunState};
use crate::tui::msg::Effect;
use std::path::PathBuf;

impl App {
    /// Opens a model (JSON text) without any LLM: checks it and shows the main screen.
    pub(super) fn open_model(&mut self, text: &str) -> Result<(), String> {
        let (json, diagnostics) = read_and_check(text);
        let json = json.ok_or_else(|| {
            diagnostics
                .first()
                .map(|d| d.message.clone())
                .unwrap_or_default()
        })?;
        let model = read_model(&json).model.ok_or("the model cannot be read")?;
        self.local = Some(Current {
            model,
            json,
            diagnostics,
        });
        self.screen = Screen::Main;
        Ok(())
    }

    pub(super) fn start_run(&mut self, goal: String, scenario: Option<String>) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.running = true;
        self.started = self.now;
        self.run = RunState::default();
        self.local = None;
        self.focus = Pane::Plan;
        vec![Effect::StartRun { goal, scenario }]
    }

    pub(super) fn resume(&mut self, dir: PathBuf) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.running = true;
        self.started = self.now;
        vec![Effect::Resume(dir)]
    }

    pub(super) fn start_correction(&mut self) -> Vec<Effect> {
        if self.running {
            self.notice = Some("a run is already in progress".into());
            return Vec::new();
        }
        if self.opts.demo {
            self.notice = Some("the demo provider only replays its scripted scenarios; configure a live model to correct your own".into());
            return Vec::new();
        }
        let Some(cur) = self.current() else {
            self.notice = Some("no model to correct".into());
            return Vec::new();
        };
        let json = cur.json.clone();
        self.running = true;
        self.started = self.now;
        self.run = RunState::default();
        vec![Effect::StartFromModel { json }]
    }

    /// The shell started the engine for the run: take its state so far and say where it journals.
    pub(super) fn on_session_started(&mut self, dir: PathBuf, state: RunState) {
        self.run = state;
        self.notice = Some(format!("session: {}", dir.display()));
    }

    pub(super) fn on_progress(&mut self, p: Progress) {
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
            Progress::Event(e) => {
                if let Event::PromptSent { step, .. } = &*e {
                    self.stream.clear();
                    self.stream_step = Some(*step);
                }
                if let Event::Planned { .. } = &*e {
                    self.step4 = None;
                    self.trace = None;
                    self.plan_step = 0;
                    self.scroll[Pane::Step4.index()] = 0;
                }
                if let Event::RunFinished { reason, .. } = &*e {
                    self.working = Some(format!("finished: {reason}"));
                }
                self.run.apply(&e);
            }
        }
    }

    pub(super) fn on_review_requested(&mut self) -> Vec<Effect> {
        self.review_waiting = true;
        if self.auto {
            self.review_waiting = false;
            return vec![Effect::Decide(Decision::Accept)];
        }
        if self.overlay.is_none() {
            self.overlay = Some(Overlay::Review { scroll: 0 });
        }
        Vec::new()
    }

    pub(super) fn on_run_ended(&mut self, r: Result<RunReport, String>) {
        self.running = false;
        self.working = None;
        self.review_waiting = false;
        self.local = self.run.current.clone();
        self.notice = Some(match r {
            Ok(rep) => format!("run finished: {}", rep.reason),
            Err(e) => format!("run stopped: {e}"),
        });
    }
}
