//! The messages the TUI's `App::update` consumes and the effects it asks the runtime to perform.
//! Results are past tense, intents imperative; background jobs carry an id so a stale result is dropped.

use crate::pipeline::{Decision, PlanSummary, Progress, RunReport, RunState};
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
    /// Open a model (JSON text) without any LLM (`--open`): check it and show the main screen.
    OpenModel(String),
    /// The engine for a run started: its session directory and its state so far.
    SessionStarted {
        dir: PathBuf,
        state: Box<RunState>,
    },
    /// A run could not start (no backend, the session directory could not be made, ...).
    StartFailed(String),
    /// Something the engine reported.
    Engine(Progress),
    /// The engine waits for a decision on its pending proposal.
    ReviewRequested,
    RunEnded(Result<RunReport, String>),
    Step4Finished {
        job: u64,
        summary: PlanSummary,
    },
    Exported(Result<String, ExportError>),
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ExportError {
    /// These files exist; nothing was written.
    Exists(Vec<String>),
    Failed(String),
}

/// A file set to write on export.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportFiles {
    pub dir: PathBuf,
    pub overwrite: bool,
    pub files: Vec<(String, String)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    StartRun {
        goal: String,
        scenario: Option<String>,
    },
    /// Start the correction loop on a model (opened, edited or rolled back).
    StartFromModel {
        json: String,
    },
    Decide(Decision),
    /// Run step 4 on a model in the background; at most one such job runs at a time.
    RunStep4 {
        job: u64,
        json: String,
        fast_downward: bool,
    },
    /// Stop the step-4 job with this id (its planner stops at its next limit check).
    CancelStep4 {
        job: u64,
    },
    /// Resume the engine of the session in this directory.
    Resume(PathBuf),
    Export(ExportFiles),
    CancelRun,
    Suspend,
    SetMouse(bool),
    Quit,
}
