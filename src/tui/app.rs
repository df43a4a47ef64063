//! The TUI's state and its one `update`: messages in, effects out. No terminal, no I/O, no waiting —
//! tests drive it with synthetic keys and canned engine events.

use super::editor::{EditTarget, Editor};
use super::keymap::{lookup, Action, Context};
use super::msg::{Effect, ExportError, ExportFiles, Msg};
use super::theme::Theme;
use crate::diagnostic::{Diagnostic, Severity};
use crate::pipeline::engine::read_and_check;
use crate::pipeline::scenario::SCENARIOS;
use crate::pipeline::state::Current;
use crate::pipeline::{Decision, Event, Pending, PlanSummary, Progress, RunState, Step};
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, MouseEventKind};
use ratatui::layout::Rect;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screen {
    Start,
    Main,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Plan,
    Model,
    Diagnostics,
    Step4,
}

impl Pane {
    pub const ALL: [Pane; 4] = [Pane::Plan, Pane::Model, Pane::Diagnostics, Pane::Step4];
    pub fn index(self) -> usize {
        Pane::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }
}

/// Which diagnostics the pane lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    All,
    Errors,
    Warnings,
}

#[derive(Debug)]
pub enum Overlay {
    Help {
        scroll: u16,
    },
    Review {
        scroll: u16,
    },
    /// A one-line text input: a note for "ask again", a goal, or the export directory.
    Input {
        purpose: InputPurpose,
        text: String,
    },
    Editor(Box<Editor>),
    Export {
        dir: String,
        exists: Vec<String>,
    },
    ConfirmQuit,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputPurpose {
    Note,
    Goal,
}

/// Startup options the runtime passes in.
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    pub provider: String,
    pub model: String,
    pub demo: bool,
    pub demo_note: Option<String>,
    pub export_dir: PathBuf,
    pub mouse: bool,
    pub fast_downward: bool,
}

pub struct App {
    pub screen: Screen,
    pub focus: Pane,
    pub zoom: bool,
    pub overlay: Option<Overlay>,
    pub opts: AppOptions,
    pub theme: Theme,
    /// The run as the engine journaled it (the same fold the engine uses).
    pub run: RunState,
    pub running: bool,
    pub working: Option<String>,
    pub started: Option<Instant>,
    pub elapsed: Duration,
    /// Text streaming in from the LLM, and for which step.
    pub stream: String,
    pub stream_step: Option<Step>,
    pub review_waiting: bool,
    pub auto: bool,
    /// The model when no run owns it (opened, rolled back, finished and edited).
    pub local: Option<Current>,
    /// Index into the run's timeline being viewed (`None`: the latest).
    pub view_iter: Option<usize>,
    pub filter: Filter,
    pub diag_sel: usize,
    pub scroll: [u16; 4],
    pub step4: Option<PlanSummary>,
    pub step4_job: u64,
    pub step4_running: bool,
    pub trace: Option<Vec<Vec<String>>>,
    pub plan_step: usize,
    pub start_sel: usize,
    pub notice: Option<String>,
    pub quit: bool,
    pub tick: u64,
    pub size: (u16, u16),
    /// Line of the model text to highlight (the selected diagnostic's place).
    pub highlight_line: Option<usize>,
}

pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

impl App {
    pub fn new(opts: AppOptions, theme: Theme) -> App {
        App {
            screen: Screen::Start,
            focus: Pane::Model,
            zoom: false,
            overlay: None,
            auto: false,
            theme,
            run: RunState::default(),
            running: false,
            working: None,
            started: None,
            elapsed: Duration::ZERO,
            stream: String::new(),
            stream_step: None,
            review_waiting: false,
            local: None,
            view_iter: None,
            filter: Filter::All,
            diag_sel: 0,
            scroll: [0; 4],
            step4: None,
            step4_job: 0,
            step4_running: false,
            trace: None,
            plan_step: 0,
            start_sel: 0,
            notice: opts.demo_note.clone(),
            quit: false,
            tick: 0,
            size: (80, 24),
            highlight_line: None,
            opts,
        }
    }

    /// Opens a model (JSON text) without any LLM: checks it and shows the main screen.
    pub fn open_model(&mut self, text: &str) -> Result<(), String> {
        let (json, diagnostics) = read_and_check(text);
        let json = json.ok_or_else(|| {
            diagnostics
                .first()
                .map(|d| d.message.clone())
                .unwrap_or_default()
        })?;
        let cur = Current::from_json(&json, &diagnostics, 0).ok_or("the model cannot be read")?;
        self.local = Some(cur);
        self.screen = Screen::Main;
        Ok(())
    }

    // ---------- what the views show ----------

    /// The model shown: the viewed iteration, else the run's current model, else the local one.
    pub fn shown_json(&self) -> Option<&str> {
        if let Some(i) = self.view_iter {
            return self
                .run
                .timeline
                .get(i)
                .and_then(|it| it.json.as_deref().or(it.raw.as_deref()));
        }
        if let Some(l) = &self.local {
            if !self.running {
                return Some(&l.json);
            }
        }
        if let Some(c) = &self.run.current {
            return Some(&c.json);
        }
        self.local.as_ref().map(|l| l.json.as_str())
    }

    pub fn shown_diagnostics(&self) -> &[Diagnostic] {
        if let Some(i) = self.view_iter {
            return self
                .run
                .timeline
                .get(i)
                .map(|it| it.diagnostics.as_slice())
                .unwrap_or(&[]);
        }
        if let (Some(l), false) = (&self.local, self.running) {
            return &l.diagnostics;
        }
        if let Some(c) = &self.run.current {
            return &c.diagnostics;
        }
        self.local
            .as_ref()
            .map(|l| l.diagnostics.as_slice())
            .unwrap_or(&[])
    }

    /// The current (latest accepted) model, for planning, editing and export.
    pub fn current(&self) -> Option<&Current> {
        match (&self.local, &self.run.current) {
            (Some(l), _) if !self.running => Some(l),
            (_, Some(c)) => Some(c),
            (l, None) => l.as_ref(),
        }
    }

    /// The diagnostics the pane lists, grouped by Table I kind (stable within a kind), as shown.
    pub fn filtered_diagnostics(&self) -> Vec<&Diagnostic> {
        let mut v: Vec<&Diagnostic> = self
            .shown_diagnostics()
            .iter()
            .filter(|d| match self.filter {
                Filter::All => true,
                Filter::Errors => d.severity == Severity::Error,
                Filter::Warnings => d.severity != Severity::Error,
            })
            .collect();
        v.sort_by(|a, b| a.kind.cmp(&b.kind));
        v
    }

    pub fn step4_summary(&self) -> Option<&PlanSummary> {
        self.step4.as_ref().or(self.run.step4.as_ref())
    }

    pub fn plan_text(&self) -> String {
        if let Some(t) = &self.run.plan_text {
            return t.clone();
        }
        if let Some(Pending::PlanText(t)) = &self.run.pending {
            return t.clone();
        }
        if self.stream_step == Some(Step::Plan) {
            return self.stream.clone();
        }
        String::new()
    }

    /// The pane rectangles for this screen size (shared by the view and the mouse handler).
    pub fn pane_rects(&self, area: Rect) -> [Rect; 4] {
        super::view::layout::panes(area, if self.zoom { Some(self.focus) } else { None })
    }

    // ---------- update ----------

    pub fn update(&mut self, msg: Msg) -> Vec<Effect> {
        match msg {
            Msg::Tick => {
                self.tick = self.tick.wrapping_add(1);
                if let (Some(s), true) = (self.started, self.running) {
                    self.elapsed = s.elapsed();
                }
                Vec::new()
            }
            Msg::Resized(w, h) => {
                self.size = (w, h);
                self.follow_plan_step();
                Vec::new()
            }
            Msg::Key(k) if k.kind != KeyEventKind::Release => self.on_key(k),
            Msg::Key(_) => Vec::new(),
            Msg::Mouse(m) => self.on_mouse(m),
            Msg::Engine(p) => self.on_progress(p),
            Msg::ReviewRequested => {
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
            Msg::RunEnded(r) => {
                self.running = false;
                self.working = None;
                self.review_waiting = false;
                self.local = self.run.current.clone();
                self.notice = Some(match r {
                    Ok(rep) => format!("run finished: {}", rep.reason),
                    Err(e) => format!("run stopped: {e}"),
                });
                Vec::new()
            }
            Msg::Step4Finished { job, summary } => {
                if job == self.step4_job {
                    self.step4_running = false;
                    self.notice = Some(format!(
                        "step 4: {} — {}",
                        summary.status, summary.verdict_text
                    ));
                    self.step4 = Some(summary);
                    self.trace = None;
                    self.plan_step = 0;
                    self.scroll[Pane::Step4.index()] = 0;
                }
                Vec::new()
            }
            Msg::Exported(r) => {
                match r {
                    Ok(dir) => {
                        self.overlay = None;
                        self.notice = Some(format!("exported to {dir}"));
                    }
                    Err(ExportError::Exists(files)) => {
                        if let Some(Overlay::Export { exists, .. }) = &mut self.overlay {
                            *exists = files;
                        }
                    }
                    Err(ExportError::Failed(e)) => {
                        self.notice = Some(format!("export failed: {e}"))
                    }
                }
                Vec::new()
            }
        }
    }

    fn on_progress(&mut self, p: Progress) -> Vec<Effect> {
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
            Progress::ReviewRequested => return self.update(Msg::ReviewRequested),
            Progress::Idle => {}
            Progress::Exported(r) => return self.update(Msg::Exported(r)),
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
        Vec::new()
    }

    fn contexts(&self) -> Vec<Context> {
        let mut c = Vec::new();
        match self.screen {
            Screen::Start => c.push(Context::Start),
            Screen::Main => {
                match self.focus {
                    Pane::Diagnostics => c.push(Context::Diagnostics),
                    Pane::Step4 => c.push(Context::Step4),
                    _ => {}
                }
                c.push(Context::Global);
            }
        }
        if self.screen == Screen::Start {
            c.push(Context::Global);
        }
        c
    }

    fn on_key(&mut self, k: KeyEvent) -> Vec<Effect> {
        let ctrl_c = k.code == KeyCode::Char('c')
            && k.modifiers
                .contains(crossterm::event::KeyModifiers::CONTROL);
        // Ctrl-C leaves any dialog (but the editor, whose text would be lost) for the quit question.
        if ctrl_c
            && matches!(
                self.overlay,
                Some(Overlay::Review { .. } | Overlay::Export { .. } | Overlay::Input { .. })
            )
        {
            self.overlay = None;
            return self.ask_quit();
        }
        match self.overlay.take() {
            Some(Overlay::Editor(ed)) => return self.on_editor_key(ed, k),
            Some(Overlay::Input { purpose, text }) => return self.on_input_key(purpose, text, k),
            Some(Overlay::Review { scroll }) => return self.on_review_key(scroll, k),
            Some(Overlay::Export { dir, exists }) => return self.on_export_key(dir, exists, k),
            Some(Overlay::ConfirmQuit) => {
                return match k.code {
                    KeyCode::Char('y') | KeyCode::Char('q') => {
                        self.quit = true;
                        vec![Effect::CancelRun, Effect::Quit]
                    }
                    _ => Vec::new(),
                }
            }
            Some(Overlay::Help { scroll }) => {
                match lookup(&[Context::Global], &k) {
                    Some(Action::Down) => {
                        self.overlay = Some(Overlay::Help {
                            scroll: scroll.saturating_add(1),
                        })
                    }
                    Some(Action::Up) => {
                        self.overlay = Some(Overlay::Help {
                            scroll: scroll.saturating_sub(1),
                        })
                    }
                    Some(Action::Quit)
                        if k.modifiers
                            .contains(crossterm::event::KeyModifiers::CONTROL) =>
                    {
                        return self.ask_quit()
                    }
                    _ => {}
                }
                return Vec::new();
            }
            None => {}
        }
        let Some(action) = lookup(&self.contexts(), &k) else {
            return Vec::new();
        };
        self.on_action(action)
    }

    fn ask_quit(&mut self) -> Vec<Effect> {
        if self.running {
            self.overlay = Some(Overlay::ConfirmQuit);
            Vec::new()
        } else {
            self.quit = true;
            vec![Effect::Quit]
        }
    }

    fn scroll_focus(&mut self, delta: i32) {
        if self.focus == Pane::Diagnostics {
            let n = self.filtered_diagnostics().len();
            let sel =
                (self.diag_sel as i64 + delta as i64).clamp(0, n.saturating_sub(1) as i64) as usize;
            self.diag_sel = sel;
            self.highlight_line = None;
            return;
        }
        let max = self.max_scroll(self.focus) as i32;
        let s = &mut self.scroll[self.focus.index()];
        *s = (*s as i32 + delta).clamp(0, max) as u16;
    }

    /// A pane's inner size (inside its border) at the current terminal size.
    fn pane_inner(&self, pane: Pane) -> (u16, u16) {
        let area = Rect::new(0, 0, self.size.0, self.size.1.saturating_sub(1));
        let r = self.pane_rects(area)[pane.index()];
        (r.width.saturating_sub(2).max(1), r.height.saturating_sub(2))
    }

    /// Keeps the selected plan step on screen: the step-4 scroll becomes what the pane shows (the
    /// view derives the same offset at render time, so this only lets ↑ ↓ go on from there).
    fn follow_plan_step(&mut self) {
        let (w, h) = self.pane_inner(Pane::Step4);
        if h == 0 {
            return; // hidden (another pane is zoomed): nothing is shown to follow
        }
        self.scroll[Pane::Step4.index()] = super::view::step4::offset(self, w, h);
    }

    /// The furthest a text pane scrolls: its content (rows, after wrapping) minus the rows it shows.
    fn max_scroll(&self, pane: Pane) -> usize {
        let (w, h) = self.pane_inner(pane);
        let (w, h) = (w as usize, h as usize);
        let rows = |text: &str| {
            text.lines()
                .map(|l| l.chars().count().max(1).div_ceil(w))
                .sum::<usize>()
        };
        let content = match pane {
            Pane::Model => self.shown_json().map_or(0, |j| j.lines().count()),
            Pane::Plan => rows(&self.plan_text()),
            Pane::Step4 => super::view::step4::rows(self, w as u16).0.len(),
            Pane::Diagnostics => 0,
        };
        content.saturating_sub(h)
    }

    pub fn on_action(&mut self, action: Action) -> Vec<Effect> {
        self.notice = None;
        match (self.screen, action) {
            (_, Action::Quit) => return self.ask_quit(),
            (_, Action::Help) => self.overlay = Some(Overlay::Help { scroll: 0 }),
            (_, Action::Suspend) => return vec![Effect::Suspend],
            (_, Action::ToggleMouse) => {
                self.opts.mouse = !self.opts.mouse;
                self.notice = Some(if self.opts.mouse {
                    "mouse on".into()
                } else {
                    "mouse off: the terminal can select text".into()
                });
                return vec![Effect::SetMouse(self.opts.mouse)];
            }
            (Screen::Start, Action::Up) => self.start_sel = self.start_sel.saturating_sub(1),
            (Screen::Start, Action::Down) => {
                self.start_sel = (self.start_sel + 1).min(SCENARIOS.len())
            }
            (Screen::Start, Action::TypeGoal) => {
                self.overlay = Some(Overlay::Input {
                    purpose: InputPurpose::Goal,
                    text: String::new(),
                })
            }
            (Screen::Start, Action::Select) => {
                if self.start_sel >= SCENARIOS.len() {
                    self.overlay = Some(Overlay::Input {
                        purpose: InputPurpose::Goal,
                        text: String::new(),
                    });
                    return Vec::new();
                }
                let s = &SCENARIOS[self.start_sel];
                return self.start_run(s.goal.to_string(), Some(s.name.to_string()));
            }
            (Screen::Start, _) => {}
            (Screen::Main, a) => return self.on_main_action(a),
        }
        Vec::new()
    }

    fn start_run(&mut self, goal: String, scenario: Option<String>) -> Vec<Effect> {
        self.screen = Screen::Main;
        self.running = true;
        self.started = Some(Instant::now());
        self.run = RunState::default();
        self.local = None;
        self.focus = Pane::Plan;
        vec![Effect::StartRun { goal, scenario }]
    }

    fn on_main_action(&mut self, a: Action) -> Vec<Effect> {
        let page = (self.size.1 / 3).max(3) as i32;
        match a {
            Action::FocusNext => self.focus = Pane::ALL[(self.focus.index() + 1) % 4],
            Action::FocusPrev => self.focus = Pane::ALL[(self.focus.index() + 3) % 4],
            Action::FocusPane(i) => self.focus = Pane::ALL[(i as usize).min(3)],
            Action::Zoom => {
                self.zoom = !self.zoom;
                self.follow_plan_step();
            }
            Action::Up => self.scroll_focus(-1),
            Action::Down => self.scroll_focus(1),
            Action::PageUp => self.scroll_focus(-page),
            Action::PageDown => self.scroll_focus(page),
            Action::Top => self.scroll_focus(-100_000),
            Action::Bottom => self.scroll_focus(100_000),
            Action::ToggleAuto => {
                self.auto = !self.auto;
                self.notice = Some(if self.auto {
                    "automatic mode: every proposal is accepted".into()
                } else {
                    "automatic mode paused: you review each proposal".into()
                });
                if self.auto && self.review_waiting {
                    self.review_waiting = false;
                    self.overlay = None;
                    return vec![Effect::Decide(Decision::Accept)];
                }
            }
            Action::ShowReview => {
                if self.review_waiting {
                    self.overlay = Some(Overlay::Review { scroll: 0 });
                } else {
                    self.notice = Some("nothing is waiting for review".into());
                }
            }
            Action::IterPrev | Action::IterNext | Action::IterLatest => self.step_iteration(a),
            Action::RollBack => return self.roll_back(),
            Action::StartCorrection => return self.start_correction(),
            Action::RunBuiltin | Action::RunFastDownward => {
                return self.run_step4(a == Action::RunFastDownward)
            }
            Action::StepPrev => {
                self.plan_step = self.plan_step.saturating_sub(1);
                self.follow_plan_step();
            }
            Action::StepNext => {
                self.step_plan();
                self.follow_plan_step();
            }
            Action::FilterSeverity => {
                self.filter = match self.filter {
                    Filter::All => Filter::Errors,
                    Filter::Errors => Filter::Warnings,
                    Filter::Warnings => Filter::All,
                };
                self.diag_sel = 0;
            }
            Action::JumpToLocation => self.jump_to_location(),
            Action::ApplyRepairs => self.apply_repairs(),
            Action::Export => self.open_export(),
            Action::EditModel => self.open_editor(EditTarget::Model),
            Action::EditPlan => self.open_editor(EditTarget::PlanText),
            _ => {}
        }
        Vec::new()
    }

    fn step_iteration(&mut self, a: Action) {
        let n = self.run.timeline.len();
        if n == 0 {
            self.notice = Some("no iterations yet".into());
            return;
        }
        let cur = self.view_iter.unwrap_or(n - 1);
        self.view_iter = match a {
            Action::IterPrev => Some(cur.saturating_sub(1)),
            Action::IterNext if cur + 1 >= n - 1 => None,
            Action::IterNext => Some(cur + 1),
            _ => None,
        };
        self.diag_sel = 0;
        self.highlight_line = None;
    }

    fn roll_back(&mut self) -> Vec<Effect> {
        let Some(i) = self.view_iter else {
            self.notice = Some("step back with [ to the iteration to roll back to".into());
            return Vec::new();
        };
        let Some(json) = self.run.timeline.get(i).and_then(|it| it.json.clone()) else {
            self.notice = Some("that iteration has no readable model".into());
            return Vec::new();
        };
        self.view_iter = None;
        if self.review_waiting {
            self.review_waiting = false;
            self.overlay = None;
            self.notice = Some(format!("rolled back to iteration {i}"));
            return vec![Effect::Decide(Decision::Replace(json))];
        }
        if self.running {
            self.notice =
                Some("the engine is working; roll back when it waits for a review".into());
            return Vec::new();
        }
        if self.open_model(&json).is_ok() {
            self.step4 = None;
            self.notice = Some(format!("rolled back to iteration {i}"));
        }
        Vec::new()
    }

    fn start_correction(&mut self) -> Vec<Effect> {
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
        self.started = Some(Instant::now());
        self.run = RunState::default();
        vec![Effect::StartFromModel { json }]
    }

    fn run_step4(&mut self, fast_downward: bool) -> Vec<Effect> {
        let Some(cur) = self.current() else {
            self.notice = Some("no model to plan with".into());
            return Vec::new();
        };
        if cur.errors() > 0 {
            self.notice = Some(format!(
                "the model has {} error(s); step 4 needs a consistent model",
                cur.errors()
            ));
            return Vec::new();
        }
        if fast_downward && !self.opts.fast_downward {
            self.notice =
                Some("Fast Downward not found: set FAST_DOWNWARD=/path/to/fast-downward.py".into());
            return Vec::new();
        }
        let json = cur.json.clone();
        self.step4_job += 1;
        self.step4_running = true;
        self.focus = Pane::Step4;
        vec![Effect::RunStep4 {
            job: self.step4_job,
            json,
            fast_downward,
        }]
    }

    fn step_plan(&mut self) {
        let Some(summary) = self.step4_summary() else {
            return;
        };
        if summary.plan.is_empty() {
            return;
        }
        let n = summary.plan.len();
        if self.trace.is_none() {
            let text = summary.plan.join("\n");
            let trace = self
                .current()
                .zip(crate::plan::parse_plan(&text).ok())
                .map(|(c, p)| crate::plan::validate(&c.model, &p).trace);
            self.trace = trace;
        }
        self.plan_step = (self.plan_step + 1).min(n);
    }

    fn jump_to_location(&mut self) {
        let path = self
            .filtered_diagnostics()
            .get(self.diag_sel)
            .map(|d| d.path.clone());
        let (Some(path), Some(json)) = (path, self.shown_json()) else {
            return;
        };
        let line = super::view::json::pointer_line(json, &path);
        self.highlight_line = line;
        if let Some(l) = line {
            self.scroll[Pane::Model.index()] = l.saturating_sub(3) as u16;
            self.focus = Pane::Model;
        }
    }

    fn apply_repairs(&mut self) {
        if self.running {
            self.notice = Some("repairs apply to a model you own: wait for the run to finish (or enable --repairs)".into());
            return;
        }
        let Some(cur) = self.current().cloned() else {
            return;
        };
        let r = crate::check::repair(&cur.model);
        if r.edits.is_empty() {
            self.notice = Some("no deterministic repair applies".into());
            return;
        }
        let json = crate::model::to_json_string(&r.model);
        let n = r.edits.len();
        if self.open_model(&json).is_ok() {
            self.step4 = None;
            self.notice = Some(format!(
                "applied {n} repair(s): {}",
                r.edits
                    .iter()
                    .map(|e| e.description.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
    }

    fn open_editor(&mut self, target: EditTarget) {
        let text = match target {
            EditTarget::PlanText => {
                match &self.run.pending {
                    Some(Pending::PlanText(t)) if self.review_waiting => t.clone(),
                    _ => {
                        self.notice = Some("the textual plan can be edited while it waits for review, before step 2".into());
                        return;
                    }
                }
            }
            EditTarget::Model => match self.current() {
                Some(c) if !self.running || self.review_waiting => c.json.clone(),
                Some(_) => {
                    self.notice =
                        Some("the engine is working; edit when it waits for a review".into());
                    return;
                }
                None => return,
            },
            EditTarget::Proposal => match &self.run.pending {
                Some(Pending::Model { current, .. }) => current.json.clone(),
                _ => return,
            },
        };
        self.overlay = Some(Overlay::Editor(Box::new(Editor::new(target, &text))));
    }

    fn on_review_key(&mut self, scroll: u16, k: KeyEvent) -> Vec<Effect> {
        let Some(a) = lookup(&[Context::Review], &k) else {
            self.overlay = Some(Overlay::Review { scroll });
            return Vec::new();
        };
        let decide = |app: &mut App, d: Decision| {
            app.review_waiting = false;
            vec![Effect::Decide(d)]
        };
        match a {
            Action::Accept => decide(self, Decision::Accept),
            Action::Reject => decide(
                self,
                Decision::Reject {
                    note: None,
                    ask_again: false,
                },
            ),
            Action::AskAgain => {
                self.overlay = Some(Overlay::Input {
                    purpose: InputPurpose::Note,
                    text: String::new(),
                });
                Vec::new()
            }
            Action::EditProposal => {
                let target = if matches!(self.run.pending, Some(Pending::PlanText(_))) {
                    EditTarget::PlanText
                } else {
                    EditTarget::Proposal
                };
                self.open_editor(target);
                Vec::new()
            }
            Action::Up => {
                self.overlay = Some(Overlay::Review {
                    scroll: scroll.saturating_sub(1),
                });
                Vec::new()
            }
            Action::Down => {
                self.overlay = Some(Overlay::Review {
                    scroll: scroll.saturating_add(1),
                });
                Vec::new()
            }
            Action::ToggleAuto => self.on_main_action(Action::ToggleAuto),
            _ => Vec::new(), // Close: the overlay stays hidden; `v` brings it back
        }
    }

    fn on_input_key(
        &mut self,
        purpose: InputPurpose,
        mut text: String,
        k: KeyEvent,
    ) -> Vec<Effect> {
        match k.code {
            KeyCode::Esc => {
                if purpose == InputPurpose::Note {
                    self.overlay = Some(Overlay::Review { scroll: 0 });
                }
                Vec::new()
            }
            KeyCode::Enter => match purpose {
                InputPurpose::Note => {
                    self.review_waiting = false;
                    let note = (!text.trim().is_empty()).then(|| text.trim().to_string());
                    vec![Effect::Decide(Decision::Reject {
                        note,
                        ask_again: true,
                    })]
                }
                InputPurpose::Goal if text.trim().is_empty() => {
                    self.overlay = Some(Overlay::Input { purpose, text });
                    Vec::new()
                }
                InputPurpose::Goal => self.start_run(text.trim().to_string(), None),
            },
            KeyCode::Backspace => {
                text.pop();
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
            KeyCode::Char(c)
                if !k
                    .modifiers
                    .contains(crossterm::event::KeyModifiers::CONTROL) =>
            {
                if text.len() < 4000 {
                    text.push(c);
                }
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
            _ => {
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
        }
    }

    fn on_editor_key(&mut self, mut ed: Box<Editor>, k: KeyEvent) -> Vec<Effect> {
        match lookup(&[Context::Editor], &k) {
            Some(Action::Close) => {
                if ed.target != EditTarget::Model && self.review_waiting {
                    self.overlay = Some(Overlay::Review { scroll: 0 });
                }
                Vec::new()
            }
            Some(Action::Recheck) => {
                ed.recheck();
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(Action::Submit) => {
                ed.recheck();
                let text = ed.text();
                match ed.target {
                    EditTarget::PlanText => {
                        self.review_waiting = false;
                        vec![Effect::Decide(Decision::Replace(text))]
                    }
                    _ if !ed.parses => {
                        ed.message = Some(
                            "the model does not parse yet; fix the errors marked below".into(),
                        );
                        self.overlay = Some(Overlay::Editor(ed));
                        Vec::new()
                    }
                    EditTarget::Proposal => {
                        self.review_waiting = false;
                        vec![Effect::Decide(Decision::Replace(text))]
                    }
                    EditTarget::Model if self.review_waiting => {
                        self.review_waiting = false;
                        vec![Effect::Decide(Decision::Replace(text))]
                    }
                    EditTarget::Model => {
                        if let Err(e) = self.open_model(&text) {
                            self.notice = Some(e);
                        } else {
                            self.step4 = None;
                            self.notice = Some("edited model checked and kept".into());
                        }
                        Vec::new()
                    }
                }
            }
            _ => {
                ed.input(k);
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
        }
    }

    fn open_export(&mut self) {
        if self.current().is_none() {
            self.notice = Some("nothing to export yet".into());
            return;
        }
        self.overlay = Some(Overlay::Export {
            dir: self.opts.export_dir.display().to_string(),
            exists: Vec::new(),
        });
    }

    fn on_export_key(&mut self, mut dir: String, exists: Vec<String>, k: KeyEvent) -> Vec<Effect> {
        match k.code {
            KeyCode::Esc => Vec::new(),
            KeyCode::Char('y') if !exists.is_empty() => self.export(dir, true),
            KeyCode::Enter if exists.is_empty() => self.export(dir, false),
            KeyCode::Backspace if exists.is_empty() => {
                dir.pop();
                self.overlay = Some(Overlay::Export { dir, exists });
                Vec::new()
            }
            KeyCode::Char(c)
                if exists.is_empty()
                    && !k
                        .modifiers
                        .contains(crossterm::event::KeyModifiers::CONTROL) =>
            {
                dir.push(c);
                self.overlay = Some(Overlay::Export { dir, exists });
                Vec::new()
            }
            _ => {
                // Any other key on the overwrite question means no.
                self.overlay = Some(Overlay::Export {
                    dir,
                    exists: Vec::new(),
                });
                Vec::new()
            }
        }
    }

    fn export(&mut self, dir: String, overwrite: bool) -> Vec<Effect> {
        let files = super::export::files(self);
        self.overlay = Some(Overlay::Export {
            dir: dir.clone(),
            exists: Vec::new(),
        });
        vec![Effect::Export(ExportFiles {
            dir: PathBuf::from(dir),
            overwrite,
            files,
        })]
    }

    fn on_mouse(&mut self, m: crossterm::event::MouseEvent) -> Vec<Effect> {
        if !self.opts.mouse || self.screen != Screen::Main || self.overlay.is_some() {
            return Vec::new();
        }
        let area = Rect::new(0, 0, self.size.0, self.size.1.saturating_sub(1));
        let rects = self.pane_rects(area);
        let hit = Pane::ALL.into_iter().zip(rects).find(|(_, r)| {
            r.width > 0 && r.contains(ratatui::layout::Position::new(m.column, m.row))
        });
        let Some((pane, _)) = hit else {
            return Vec::new();
        };
        match m.kind {
            MouseEventKind::Down(_) => self.focus = pane,
            MouseEventKind::ScrollDown => {
                self.focus = pane;
                self.scroll_focus(3);
            }
            MouseEventKind::ScrollUp => {
                self.focus = pane;
                self.scroll_focus(-3);
            }
            _ => {}
        }
        Vec::new()
    }
}
