//! Behaviour checks before deployment: what a domain must and must not allow, as test suites a
//! human writes (the VS Code PDDL extension's `*.ptest.json` manifests, extended with expectations),
//! and a behavioural diff of a model against a reference domain.
//!
//! - [`suite`]: reads a manifest strictly (an unknown field is an error naming it) and resolves
//!   each case to the task it runs on.
//! - [`cases`]: runs the cases within one time budget ([`budget`]): pass, fail or unknown (a
//!   limit), with their evidence; [`reference_case`] the cases that expect no difference from a
//!   reference.
//! - [`align`]: the alignment of a candidate's names with a reference's, proposed and fixed;
//!   [`order`] the order of the arguments where the reference writes them in another.
//! - [`settle`]: what the proposal leaves: the `--align` file, names without a counterpart.
//! - [`translate`]: both sides on one problem, each in its own vocabulary; [`derived_sides`] its
//!   initial state for a predicate derived on one side and plain on the other.
//! - [`explore`]: both state spaces side by side, breadth-first over the states reached by the
//!   same steps.
//! - [`agreement`]: random walks on each side checked on the other (the Exploration Walk metric).
//! - [`witness`]: a difference as steps in both vocabularies, confirmed by the plan validator.
//! - [`compare`]: the whole comparison and its verdict.
//! - [`stepping`]: a witness's (or a case's) states on each side, to step through side by side.

pub mod agreement;
pub mod align;
pub mod budget;
pub mod cases;
pub mod compare;
mod derived_sides;
mod evidence;
pub mod explore;
mod goal_formula;
pub mod order;
mod reference_case;
pub mod settle;
pub mod stepping;
pub mod suite;
mod suite_error;
pub mod translate;
pub mod witness;

pub use align::{Alignment, Side, Unaligned};
pub use budget::Budget;
pub use cases::{run_case, run_cases, CaseResult, CaseStatus, Evidence};
pub use compare::{compare, Agreement, Comparison, Explored, Options, Verdict};
pub use order::Parameters;
pub use settle::{read_alignment, AlignmentError, Unmatched};
pub use suite::{
    check_manifest, read_suite, CaseReference, CaseTask, Expect, Suite, SuiteCase, SuiteError,
    UnderTest,
};
pub use suite_error::{CaseError, ManifestError, ReadError};
pub use witness::{Kind, Witness, WitnessRecord};
