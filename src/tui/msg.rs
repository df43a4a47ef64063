//! The messages the TUI's `App::update` consumes and the effects it asks the runtime to perform.
//! Results are past tense, intents imperative; background jobs carry an id so a stale result is dropped.

use crate::pipeline::{Decision, PlanSummary, Progress, RunReport};
use crossterm::event::{KeyEvent, MouseEvent};
use std::path::PathBuf;

#[derive(Debug)]
pub enum Msg {
    Key(KeyEvent),
    Mouse(MouseEvent),
    Resized(u16, u16),
    Tick,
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

pub use crate::pipeline::ExportError;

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
    RunStep4 {
        job: u64,
        json: String,
        fast_downward: bool,
    },
    Export(ExportFiles),
    CancelRun,
    Suspend,
    SetMouse(bool),
    Quit,
}
