//! The TUI's state and its one `update`: messages in, effects out. No terminal, no I/O, no clock,
//! no waiting — tests drive it with synthetic keys, canned engine events and explicit instants.
//! This file holds the state and the types it is made of, and dispatches each message to the file
//! that owns it. Nothing under `app/` imports the view.

mod align_editor;
mod behaviour;
mod diagnostics;
mod editor_keys;
mod input;
mod keys;
mod mouse;
mod notices;
mod review;
mod run;
mod scroll;
mod session;
mod shown;
mod stage_dialog;
mod stage_feedback;
mod step4;
mod timeline;

pub use super::geometry::Pane;
pub use crate::tui::plan_trace::PlanTrace;
pub use align_editor::AlignEditor;
pub use behaviour::{StageState, StageTrace, Stepping};
pub use notices::{Notice, HISTORY};
pub use run::DEMO_GOAL;
pub use session::{Activity, Session};
pub use stage_dialog::{ChooseDialog, Choosing};

use super::editor::Editor;
use super::msg::{Effect, Msg};
use super::review_rows::ReviewDiff;
use super::theme::Theme;
use crate::pipeline::{RunState, Step};
use crossterm::event::KeyEventKind;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screen {
    Start,
    Main,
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
    /// A proposal under review: the scroll of each column (diff, diagnostics) and whether the
    /// diagnostics column has the focus.
    Review {
        scroll: [u16; 2],
        right: bool,
    },
    /// The messages said so far, newest last.
    Messages {
        scroll: u16,
    },
    /// A one-line text input: a note for "ask again", a goal, or the export directory.
    Input {
        purpose: InputPurpose,
        text: String,
    },
    Editor(Box<Editor>),
    /// The final check and export: the destination typed so far, the files an export would
    /// overwrite (asked about), and how far the final check's findings are scrolled.
    Export {
        dir: String,
        exists: Vec<String>,
        scroll: u16,
    },
    ConfirmQuit,
    /// The behaviour stage's suite or reference being chosen (`app/stage_dialog.rs`).
    Choose(ChooseDialog),
    /// The alignment of the model's names with the reference's being given
    /// (`app/align_editor.rs`).
    Align(Box<AlignEditor>),
    /// A roll back that would remove files of the session directory (a `run --out` directory's
    /// `domain.pddl`, `plan.txt`): asked before, naming them.
    ConfirmRollBack {
        to: usize,
        removes: Vec<String>,
    },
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
    /// Said on the message line at start, after the demo note (a broken theme, PDDL import
    /// warnings, ...).
    pub start_notes: Vec<Notice>,
    pub export_dir: PathBuf,
    /// The home directory, for `~` in the export dialog (`None`: `~` is refused, not created).
    pub home: Option<PathBuf>,
    pub mouse: bool,
    pub fast_downward: bool,
    /// Sessions of the sessions directory the start screen offers to resume, newest first.
    pub recent: Vec<crate::pipeline::recent::RecentSession>,
}

pub struct App {
    pub screen: Screen,
    pub focus: Pane,
    pub zoom: bool,
    pub overlay: Option<Overlay>,
    /// The overlay the help or the messages were opened over (a review, say): shown again when
    /// they close, so closing them never hides what was under them.
    pub overlay_under: Option<Box<Overlay>>,
    pub opts: AppOptions,
    pub theme: Theme,
    /// The session as the engine journaled it (the same fold the engine uses): the only source of
    /// the model, the timeline, step 4 and exports the screens show.
    pub run: RunState,
    /// The review of the run's pending model proposal, computed when it arrived.
    pub review_diff: Option<ReviewDiff>,
    /// Where the session stands: no engine, one being started, or one working, waiting for a
    /// review or idle.
    pub session: Session,
    /// The latest session's directory, once its engine started (kept after it closed, for its
    /// resume command).
    pub session_dir: Option<PathBuf>,
    pub working: Option<String>,
    /// The time of the last tick (`None` before the first): the app's only clock.
    pub now: Option<Instant>,
    /// When the current run started, by that clock (`None` until a tick has been seen).
    pub started: Option<Instant>,
    /// How long the session worked before `started`: what a resumed session's journal stamps show
    /// (its earlier processes), or the run's time before a `c` continued it.
    pub worked_before: Duration,
    /// `worked_before + (now - started)` while a run goes on, as of the last tick: the session's
    /// working time, not only this process's.
    pub elapsed: Duration,
    /// When the running step 4 was reported started, by the app's clock.
    pub step4_since: Option<Instant>,
    /// The plans the running step 4 found so far, as it improves (progress, not journaled).
    pub step4_plans: Vec<crate::plan::ImprovedPlan>,
    /// Text streaming in from the LLM, and for which step.
    pub stream: String,
    pub stream_step: Option<Step>,
    pub auto: bool,
    /// Index into the run's timeline being viewed (`None`: the latest).
    pub view_iter: Option<usize>,
    pub filter: Filter,
    pub diag_sel: usize,
    /// The alternative fix chosen with `n` (the finding it was chosen for, and its index).
    pub shown_fix: Option<(String, usize)>,
    pub scroll: [u16; super::geometry::PANES],
    /// The behaviour stage's selected case or witness, and its stepping (`app/behaviour.rs`).
    pub stage: StageState,
    /// The states of the current model's plan (asked for when first stepped).
    pub trace: PlanTrace,
    /// Plan traces asked for so far (the id of the latest request).
    trace_requests: u64,
    pub plan_step: usize,
    pub start_sel: usize,
    /// The message line (cleared by the next key; the history keeps it).
    pub notice: Option<Notice>,
    /// Every message said, oldest first (at most `HISTORY`).
    pub messages: Vec<Notice>,
    pub quit: bool,
    /// What failed (a start, an LLM call, the engine), shown until it is retried.
    pub failure: Option<String>,
    /// How the session was started: `r` does it again after a failure.
    retry: Option<Effect>,
    pub tick: u64,
    pub size: (u16, u16),
    /// Line of the model text to highlight (the selected diagnostic's place).
    pub highlight_line: Option<usize>,
    /// Why the last export failed, shown in the export dialog until it is closed.
    pub export_error: Option<String>,
    /// The current model's step-4 findings as diagnostics that say what to do (each with its
    /// chain to the root, placed at the root's entry), kept in step with the run.
    pub step4_findings: Vec<crate::diagnostic::Diagnostic>,
}

pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

impl App {
    pub fn new(opts: AppOptions, theme: Theme) -> App {
        let mut app = App {
            screen: Screen::Start,
            focus: Pane::Model,
            zoom: false,
            overlay: None,
            overlay_under: None,
            auto: false,
            theme,
            run: RunState::default(),
            review_diff: None,
            session: Session::Closed,
            session_dir: None,
            working: None,
            now: None,
            started: None,
            worked_before: Duration::ZERO,
            elapsed: Duration::ZERO,
            step4_since: None,
            step4_plans: Vec::new(),
            stream: String::new(),
            stream_step: None,
            view_iter: None,
            filter: Filter::All,
            diag_sel: 0,
            shown_fix: None,
            scroll: [0; super::geometry::PANES],
            stage: StageState::default(),
            trace: PlanTrace::NotAsked,
            trace_requests: 0,
            plan_step: 0,
            start_sel: 0,
            notice: None,
            messages: Vec::new(),
            quit: false,
            failure: None,
            retry: None,
            tick: 0,
            size: (80, 24),
            highlight_line: None,
            export_error: None,
            step4_findings: Vec::new(),
            opts,
        };
        if let Some(n) = app.opts.demo_note.clone() {
            app.info(n);
        }
        for n in app.opts.start_notes.clone() {
            app.say(n.severity, n.text);
        }
        app
    }

    /// The one place state changes: a message in, the effects the shell is to perform out.
    pub fn update(&mut self, msg: Msg) -> Vec<Effect> {
        match msg {
            Msg::Tick(now) => {
                self.on_tick(now);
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
            Msg::StartRun { goal, scenario } => self.start_run(goal, scenario),
            Msg::Resume(dir) => self.resume(dir),
            Msg::OpenModel { text, label } => self.open_model(text, label),
            Msg::SessionStarted { dir, state, worked } => {
                self.on_session_started(dir, *state, worked);
                Vec::new()
            }
            Msg::StartFailed(err) => {
                self.on_start_failed(err);
                Vec::new()
            }
            Msg::Engine(p) => self.on_progress(p),
            Msg::RunEnded(r) => self.on_run_ended(*r),
            Msg::PlanTraced { id, trace } => {
                self.on_plan_traced(id, trace);
                Vec::new()
            }
            Msg::StageTraced { id, states } => {
                self.on_stage_traced(id, states);
                Vec::new()
            }
            Msg::AlignmentSourcesRead { id, read } => {
                self.on_alignment_sources(id, read);
                Vec::new()
            }
        }
    }

    /// How long the running step 4 has run, by the app's clock.
    pub fn step4_elapsed(&self) -> Duration {
        match (self.step4_since, self.now) {
            (Some(s), Some(n)) => n.saturating_duration_since(s),
            _ => Duration::ZERO,
        }
    }

    /// The clock moved: the spinner turns and a running run's elapsed time is `now - started`. A run
    /// started before any tick is timed from the first tick after it.
    fn on_tick(&mut self, now: Instant) {
        self.now = Some(now);
        self.tick = self.tick.wrapping_add(1);
        if self.session.running() {
            let started = *self.started.get_or_insert(now);
            self.elapsed = self.worked_before + now.saturating_duration_since(started);
        }
    }
}
