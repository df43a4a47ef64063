//! Why a run of Fast Downward (the planner or only its translator) could not start or finish:
//! a file that cannot be opened, a driver that cannot be run, a limit, or the translator's failure;
//! said in the user's terms, naming the file.

use super::outcome::{Status, StopReason};
use super::plan_text::PlanParseError;
use std::io;
use std::path::PathBuf;

/// A Fast Downward run that did not give an answer.
#[derive(Debug, thiserror::Error)]
pub enum FastDownwardError {
    /// An input file cannot be opened (its absolute path cannot be found).
    #[error("cannot open {}: {source}", .path.display())]
    Open { path: PathBuf, source: io::Error },
    /// The driver cannot be opened.
    #[error("Fast Downward driver: cannot open {}: {source}", .path.display())]
    DriverMissing { path: PathBuf, source: io::Error },
    /// The driver's metadata cannot be read.
    #[error("Fast Downward driver {}: {source}", .path.display())]
    DriverUnreadable { path: PathBuf, source: io::Error },
    /// The driver is a directory or another non-file.
    #[error("Fast Downward driver {} is not a file", .0.display())]
    DriverNotAFile(PathBuf),
    /// The driver is neither executable nor a `.py` script.
    #[error(
        "Fast Downward driver {} is not executable and not a `.py` script (chmod +x it, or use the \
         driver's `fast-downward.py`)",
        .0.display()
    )]
    DriverNotRunnable(PathBuf),
    /// The driver could not be started; `interpreter` is its `#!` line when that names a program
    /// that is not there.
    #[error("{}", start_text(.driver, .interpreter.as_deref(), .source))]
    Start {
        driver: PathBuf,
        interpreter: Option<String>,
        source: io::Error,
    },
    /// Waiting for the driver failed.
    #[error("cannot wait for Fast Downward: {0}")]
    Wait(io::Error),
    /// The domain file cannot be read.
    #[error("cannot read {}: {source}", .path.display())]
    Read { path: PathBuf, source: io::Error },
    /// No temporary directory for the run.
    #[error("cannot create a temporary directory: {0}")]
    TempDir(io::Error),
    /// A limit (time, memory) or a cancel stopped the run: which, and its message.
    #[error("{message}")]
    Stopped { status: Status, message: String },
    /// The translator exited with an error; `why` is its exit code as a sentence.
    #[error("the translator failed: {why}; last output: {output}")]
    TranslatorFailed { why: String, output: String },
    /// The translator exited well but wrote no task.
    #[error("the translator wrote no output.sas: {0}")]
    NoTranslatorOutput(io::Error),
}

/// Why a plan file could not be read after the planner ended.
#[derive(Debug, thiserror::Error)]
pub(crate) enum PlanFileError {
    #[error("no plan file (sas_plan) was written")]
    Missing,
    #[error("cannot read the plan: {0}")]
    Read(io::Error),
    #[error("cannot parse the plan: {0}")]
    Parse(PlanParseError),
}

impl From<StopReason> for FastDownwardError {
    fn from(stop: StopReason) -> FastDownwardError {
        FastDownwardError::Stopped {
            status: stop.status(),
            message: stop.message(),
        }
    }
}

fn start_text(driver: &std::path::Path, interpreter: Option<&str>, e: &io::Error) -> String {
    match interpreter {
        Some(line) => format!(
            "cannot start Fast Downward ({}): its interpreter line `{line}` names a program that \
             cannot be run ({e})",
            driver.display()
        ),
        None => format!("cannot start Fast Downward ({}): {e}", driver.display()),
    }
}
