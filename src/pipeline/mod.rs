//! The pipeline engine: steps 1–4 as a state machine over a crash-safe session journal.
//!
//! - `event`: journal events; `state`: the run state as a pure fold over them, and the pure decision of
//!   what to do next; `engine`: performs those decisions (LLM calls, reviews, repairs, planning).
//! - `backend`: live providers or the offline scripted `demo`; `prompts`: each step's prompt text.
//! - `metrics`: the paper's Table II per run (`report.json`); `outputs`: a run's files (run and TUI
//!   export), written as one set by `export_set`; `journal`: the append-only session file.
//! - `step4_findings`: step 4's findings grouped for the final check; `behaviour_check`: a test
//!   suite's verdicts on an iteration's model, as journaled; `behaviour_feedback` (and
//!   `chosen_item`, as journaled): the failing behaviour a human chose to send to the LLM.
//! - `verify`: what a resume checks before it trusts a journal.
//! - `scenario`: the paper's five ready goals.

pub mod backend;
pub mod behaviour_change;
pub mod behaviour_check;
pub mod behaviour_feedback;
pub mod behaviour_steps;
pub mod chosen_item;
pub mod engine;
pub mod event;
pub mod export_set;
pub mod given_alignment;
pub mod journal;
pub mod metrics;
pub mod outputs;
pub mod prompts;
pub mod recent;
pub mod scenario;
pub mod state;
pub mod step4_findings;
pub mod verify;

pub use backend::{Backend, Demo, Script};
pub use engine::{Command, Decision, Engine, EngineError, EngineOptions, Planner, Progress};
pub use event::{Actor, Event, ExportedFile, Origin, PlanSummary, Step, Verdict};
pub use metrics::RunReport;
pub use outputs::ExportError;
pub use state::{Next, Pending, RunConfig, RunState};
