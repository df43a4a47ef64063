//! The messages the TUI's `App::update` consumes and the effects it asks the runtime to perform.
//! Results are past tense, intents imperative. Everything that changes the session is a `Command` to
//! the engine, which journals it; the app's run state is the fold of what the engine reports.

use crate::behaviour::stepping::SideBySide;
use crate::model::Model;
use crate::pipeline::behaviour_steps::StageRequest;
use crate::pipeline::{Command, Progress, RunReport, RunState};
use crate::plan::Trace;
use crate::tui::{EngineEnded, StartError};
use crossterm::event::{KeyEvent, MouseEvent};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug)]
pub enum Msg {
    Key(KeyEvent),
    Mouse(MouseEvent),
    Resized(u16, u16),
    /// The clock: the shell's ticker sends the time now; the app keeps it and never reads a clock.
    Tick(Instant),
    /// Start a run for this goal (`--goal`, `--scenario`), as Enter on the start screen does.
    StartRun {
        goal: String,
        scenario: Option<String>,
    },
    /// Resume the session in this directory (`--resume`).
    Resume(PathBuf),
    /// Open a model (JSON text) without any LLM (`--open`): a session is started on it, and the
    /// main screen shows it checked (or why it cannot be read).
    OpenModel {
        text: String,
        label: String,
    },
    /// The engine of a session started: its directory, its state so far (the journal's fold) and
    /// how long its earlier processes worked (from the journal's stamps; zero for a new session).
    SessionStarted {
        dir: PathBuf,
        state: Box<RunState>,
        worked: std::time::Duration,
    },
    /// A session could not start (no backend, the directory could not be made, a refused resume).
    StartFailed(StartError),
    /// Something the engine reported: a journaled event, streamed text, a review request, idleness,
    /// a notice, an export's result.
    Engine(Progress),
    /// The engine task ended (the run and its session are closed).
    RunEnded(Box<Result<RunReport, EngineEnded>>),
    /// The answer to `Effect::TracePlan` request `id`: the states the plan passes through (`None`:
    /// the plan does not parse).
    PlanTraced {
        id: u64,
        trace: Option<Box<Trace>>,
    },
    /// The answer to `Effect::TraceStage` request `id`: both sides' states, or why there are none.
    StageTraced {
        id: u64,
        states: Result<Box<SideBySide>, String>,
    },
    /// The answer to `Effect::ReadAlignmentSources` request `id`: the reference model (and the
    /// alignment file read), or why they cannot be read (naming the file).
    AlignmentSourcesRead {
        id: u64,
        read: Result<Box<crate::pipeline::given_alignment::Sources>, String>,
    },
}

pub use crate::pipeline::ExportError;

#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    StartRun {
        goal: String,
        scenario: Option<String>,
    },
    /// Start a session on a model opened from a file (no LLM has run).
    OpenSession {
        text: String,
        label: String,
    },
    /// Resume the engine of the session in this directory.
    Resume(PathBuf),
    /// Send the session's engine a command (it journals what it does).
    Command(Command),
    /// Replay the current model's plan for its states, off the UI thread; answered with
    /// `Msg::PlanTraced` carrying the same `id`.
    TracePlan {
        id: u64,
        model: Box<Model>,
        plan: Vec<String>,
    },
    /// The states of a behaviour-stage entry (a case's plan, a witness on both sides) on `model`,
    /// off the UI thread; answered with `Msg::StageTraced` carrying the same `id`.
    TraceStage {
        id: u64,
        model: Box<Model>,
        request: Box<StageRequest>,
    },
    /// Read the reference (`domain`, `problem`) and, when `file` is given, an alignment file against
    /// `model` and it, off the UI thread, for the alignment editor; answered with
    /// `Msg::AlignmentSourcesRead` carrying the same `id`.
    ReadAlignmentSources {
        id: u64,
        model: Box<Model>,
        domain: PathBuf,
        problem: Option<PathBuf>,
        file: Option<PathBuf>,
    },
    /// Step 4 on the current model: the shell picks the planner (Fast Downward's driver).
    RunStep4 {
        fast_downward: bool,
    },
    /// Stop the engine (quit): a running step 4 is cancelled with it.
    CancelRun,
    Suspend,
    SetMouse(bool),
    Quit,
}
