//! What a correction changes in behaviour: the model compared with the previous accepted
//! consistent model of the run (as `pddl-forge compare` with the earlier model as the reference),
//! bound to both models' fingerprints, run by the step-4 job under its limits.

use super::behaviour_check::{compare_into, ReferenceCheck};
use crate::digest::Fingerprint;
use crate::model::Model;
use crate::plan::Limits;
use serde::{Deserialize, Serialize};

/// The comparison of a model with the earlier accepted model (the "reference" of `check`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PreviousCheck {
    /// The earlier model's iteration (its place in the timeline) and fingerprint.
    pub at: usize,
    pub fingerprint: Fingerprint,
    /// The comparison, the earlier model as the reference (`domain` names its iteration); both
    /// run on this model's problem.
    pub check: ReferenceCheck,
}

/// Compares `model` with the earlier model `earlier` (iteration `at`, `fingerprint`) within
/// `limits`: both on `model`'s problem.
pub fn compare_previous(
    model: &Model,
    (at, fingerprint, earlier): (usize, Fingerprint, Model),
    limits: &Limits,
) -> PreviousCheck {
    let mut check = ReferenceCheck {
        domain: format!("iteration {at}"),
        ..ReferenceCheck::default()
    };
    compare_into(
        &mut check,
        model,
        &earlier,
        false,
        &crate::behaviour::Alignment::default(),
        limits,
    );
    PreviousCheck {
        at,
        fingerprint,
        check,
    }
}
