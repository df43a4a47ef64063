//! Behaviour checks before deployment: what a domain must and must not allow, as test suites a
//! human writes (the VS Code PDDL extension's `*.ptest.json` manifests, extended with expectations).
//!
//! - [`suite`]: reads a manifest strictly (an unknown field is an error naming it) and resolves
//!   each case to the task it runs on.
//! - [`cases`]: runs a case under a time limit: pass, fail or unknown (a limit), with its evidence.

pub mod cases;
pub mod suite;
mod suite_error;

pub use cases::{run_case, CaseResult, CaseStatus, Evidence};
pub use suite::{read_suite, CaseTask, Expect, Suite, SuiteCase, SuiteError, UnderTest};
pub use suite_error::{CaseError, ManifestError, ReadError};
