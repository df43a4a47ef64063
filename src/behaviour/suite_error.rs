//! Why a test suite cannot be run: the manifest or a case, naming the file, the case and the
//! field, in the words the suite's author reads.

use std::io;
use std::path::PathBuf;

/// Why a suite cannot be run (exit 2): the file and, where known, the case.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("{file}: {error}")]
    Manifest { file: String, error: ManifestError },
    #[error("{file}: case {number} ({label}): {error}")]
    Case {
        file: String,
        number: usize,
        label: String,
        error: CaseError,
    },
}

/// A file the suite names that cannot be read, or is larger than a suite reads.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("{}: {size} bytes, more than the {max} this reads", .path.display())]
    TooLarge { path: PathBuf, size: u64, max: u64 },
}

/// What is wrong with the manifest as a whole.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Not JSON of the manifest's shape; `message` is the parser's, sanitised.
    #[error("line {line} column {column}: {message}")]
    Json {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("the manifest has no cases")]
    NoCases,
    #[error("{count} cases, more than the {max} a suite may hold")]
    TooManyCases { count: usize, max: usize },
}

/// What is wrong with one case: a field, a file it names, or the task those make.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error(
        "`preProcess` (problem templates) is not supported: name the generated problem \
                    file in `problem`"
    )]
    PreProcess,
    #[error("`expect: reference` needs a `reference` domain to compare with")]
    ReferenceMissing,
    #[error("`reference`, `referenceProblem` and `align` are read only with `expect: reference`")]
    ReferenceNotRead,
    /// The reference's PDDL import failed (its message, sanitised).
    #[error("the reference: {0}")]
    ReferenceImport(String),
    /// The case's `align` file cannot be used against the case's model and its reference.
    #[error("{}: {message}", .path.display())]
    Align { path: PathBuf, message: String },
    /// An `expect` word that is none of the known ones (sanitised).
    #[error("`expect` is `{0}`; it is one of solvable, unsolvable, valid, invalid, reference")]
    UnknownExpect(String),
    /// An `expect` (its word) that checks a plan, without a `plan` file.
    #[error("`expect: {0}` needs a `plan` file")]
    PlanMissing(&'static str),
    #[error("`plan` is read only with `expect: valid` or `expect: invalid`")]
    PlanNotRead,
    #[error("`failsAt` is read only with `expect: invalid`")]
    FailsAtNotRead,
    #[error("`failsAt` counts steps from 1")]
    FailsAtZero,
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A plan file that does not parse: its line and the parser's words (sanitised).
    #[error("{}:{line}: {message}", .path.display())]
    Plan {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// A model or task with consistency errors: the first few, each as `path message`.
    #[error("{what} has consistency errors: {}", .errors.join("; "))]
    Inconsistent { what: String, errors: Vec<String> },
    /// Neither the case nor the manifest names this part (`domain` or `problem`).
    #[error("no {0}: the case and the manifest name none, and no model under test was given")]
    NoPart(&'static str),
    /// The PDDL import failed (its message, sanitised).
    #[error("{0}")]
    Import(String),
}
