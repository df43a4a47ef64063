//! What a human chose to send as feedback, as the journal names it: items of one model's step-4
//! behaviour by their place in the result (what they say and whether they can be sent is
//! `behaviour_feedback`'s).

use crate::digest::Fingerprint;
use serde::{Deserialize, Serialize};

/// One item of a step-4 result's behaviour, by its place in the result (as the stage lists them).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ChosenItem {
    /// A case of the suite (its index in the suite's verdicts, and its label, which must match).
    Case { index: usize, label: String },
    /// A witness of the comparison with the reference domain.
    Witness { index: usize },
    /// A witness of what the model changes from the previous accepted model: a change the human
    /// marks as unwanted.
    Change { index: usize },
}

/// The items a human chose, of the step-4 result computed for the model of `fingerprint`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChosenFeedback {
    pub fingerprint: Fingerprint,
    pub items: Vec<ChosenItem>,
}
