//! What a case's verdict is and rests on: pass, fail or unknown, and its evidence (the plan
//! found, the failing step and literal, the goals left false, a witness, the limit that stopped
//! it), as `pddl-forge test` prints them and a journal keeps them.

use super::witness::WitnessRecord;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseStatus {
    Pass,
    Fail,
    Unknown,
}

impl CaseStatus {
    pub fn word(self) -> &'static str {
        match self {
            CaseStatus::Pass => "pass",
            CaseStatus::Fail => "fail",
            CaseStatus::Unknown => "unknown",
        }
    }
}

/// What a case's verdict rests on. Every field is present in JSON; `null` (or `[]`) where the
/// case has nothing to say.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Evidence {
    /// One sentence: what was found.
    pub summary: String,
    /// The plan the planner found (`solvable`, or a failed `unsolvable`), one step per entry.
    pub plan: Option<Vec<String>>,
    /// The plan file the verdict is about (`valid`, `invalid`, an expected plan).
    pub plan_file: Option<String>,
    /// The 1-based step that fails, and the step as written.
    pub failing_step: Option<usize>,
    pub failing_action: Option<String>,
    /// The precondition that is false at the failing step, ground.
    pub failing_literal: Option<String>,
    /// The goal literals still false after every step applied.
    pub goals_left_false: Vec<String>,
    /// The limit or planner message when the case is unknown.
    pub stopped: Option<String>,
    /// `reference`: the first witness of a difference, in both vocabularies.
    pub witness: Option<WitnessRecord>,
    /// `reference`: the names that could not be aligned with the reference's
    /// (`kind name (side): why`).
    pub unaligned: Vec<String>,
}

/// An unknown verdict: `message` says what stopped it.
pub(super) fn unknown(message: String) -> (CaseStatus, Evidence) {
    (
        CaseStatus::Unknown,
        Evidence {
            summary: format!("Not decided: {message}"),
            stopped: Some(message),
            ..Evidence::default()
        },
    )
}

/// `s` ending as a sentence (a full stop added when it has none), so a sentence can follow it.
pub(super) fn sentence(s: &str) -> String {
    let s = s.trim_end();
    if s.is_empty() || s.ends_with(['.', '!', '?']) {
        s.to_string()
    } else {
        format!("{s}.")
    }
}

#[cfg(test)]
mod tests {
    use super::sentence;

    #[test]
    fn a_summary_without_a_full_stop_gets_one_before_the_next_sentence() {
        assert_eq!(
            sentence("goal literals are false at the end: at(b1, roomb)"),
            "goal literals are false at the end: at(b1, roomb)."
        );
        assert_eq!(sentence("Step 1 fails. "), "Step 1 fails.");
    }
}
