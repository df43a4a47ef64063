//! What step 4's reachability analysis reports: the verdict, unreachable action schemas with their
//! reasons, unreachable goals, conditional effects that never fire, and the whole [`Analysis`] with
//! its `Diagnostic`s. Data only: `analysis` (STRIPS) and `analysis_adl` (beyond) fill it in.

use crate::diagnostic::Diagnostic;
use serde::{Deserialize, Serialize};

/// The overall judgement of the analysis; serialised as its [`Verdict::word`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// A valid plan uses every action of the domain: the domain is valid for this problem.
    Valid,
    /// A valid plan exists but does not use every action.
    UnusedActions,
    /// The given plan does not solve the problem.
    InvalidPlan,
    /// Some goal literal is unreachable even in the relaxation.
    GoalUnreachable,
    /// No plan was given; every goal (literal or formula) is reachable in the relaxation (not a proof of solvability).
    RelaxedReachable,
    /// The model has names that cannot be resolved; nothing could be analysed.
    InvalidModel,
}

impl Verdict {
    /// The verdict's word in JSON and journals: `valid`, `unused-actions`, `invalid-plan`,
    /// `goal-unreachable`, `relaxed-reachable`, `invalid-model`.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Valid => "valid",
            Verdict::UnusedActions => "unused-actions",
            Verdict::InvalidPlan => "invalid-plan",
            Verdict::GoalUnreachable => "goal-unreachable",
            Verdict::RelaxedReachable => "relaxed-reachable",
            Verdict::InvalidModel => "invalid-model",
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            Verdict::Valid => "valid for this problem: the plan uses every action",
            Verdict::UnusedActions => "the plan solves the problem but does not use every action",
            Verdict::InvalidPlan => "the given plan does not solve the problem",
            Verdict::GoalUnreachable => "the goal is unreachable",
            Verdict::RelaxedReachable => {
                "every goal is reachable when delete effects are ignored (no plan given)"
            }
            Verdict::InvalidModel => "the model cannot be analysed",
        }
    }
}

/// What blocks an action schema: the kind of a [`Reason`], serialised as its word
/// (`never-produced`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReasonKind {
    /// Nothing produces the predicate and the initial state does not hold it.
    NeverProduced,
    /// Nothing produces the predicate and the initial state holds it only with objects of other
    /// types.
    WrongTypesInInit,
    /// Only unreachable actions produce the predicate.
    ProducedOnlyByUnreachable,
    /// No reachable fact of the predicate fits.
    NoMatchingFact,
    /// A parameter's type has no object.
    NoObjects,
    /// The preconditions contradict each other (or an equality can never be true).
    Contradiction,
    /// Each precondition can hold, but not all together for the same arguments.
    NoJointBinding,
    /// Beyond STRIPS: a static fact the entry needs is not in the initial state.
    NotInInit,
    /// Beyond STRIPS: a negated atom is in the initial state and nothing deletes it.
    NeverDeleted,
    /// The cost term has no value for any binding whose preconditions can hold.
    UndefinedCost,
}

impl ReasonKind {
    /// The JSON word.
    pub fn as_str(self) -> &'static str {
        match self {
            ReasonKind::NeverProduced => "never-produced",
            ReasonKind::WrongTypesInInit => "wrong-types-in-init",
            ReasonKind::ProducedOnlyByUnreachable => "produced-only-by-unreachable",
            ReasonKind::NoMatchingFact => "no-matching-fact",
            ReasonKind::NoObjects => "no-objects",
            ReasonKind::Contradiction => "contradiction",
            ReasonKind::NoJointBinding => "no-joint-binding",
            ReasonKind::NotInInit => "not-in-init",
            ReasonKind::NeverDeleted => "never-deleted",
            ReasonKind::UndefinedCost => "undefined-cost",
        }
    }
}

impl std::fmt::Display for ReasonKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for ReasonKind {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<str> for ReasonKind {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

/// One reason why an action schema has no reachable instance.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Reason {
    pub kind: ReasonKind,
    /// JSON pointer of the precondition entry (or the signature, for no-objects).
    pub path: String,
    /// The precondition entry and the predicate it blocks on; `null` when the reason has none.
    pub precondition: Option<String>,
    pub predicate: Option<String>,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct UnreachableAction {
    pub action: String,
    pub index: usize,
    pub path: String,
    pub reasons: Vec<Reason>,
}

/// A goal literal that can never hold.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct GoalFinding {
    pub goal: String,
    pub index: usize,
    pub path: String,
    /// The predicate that blocks it.
    pub predicate: String,
    pub reason: String,
}

/// A conditional effect (`when`) of an applicable action whose condition never holds when the
/// action can be applied, even when delete effects are ignored.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct DeadEffect {
    pub action: String,
    pub index: usize,
    /// JSON pointer of the effect entry that holds it.
    pub path: String,
    /// The `when` effect, and its condition (with those of the `when`s around it).
    pub effect: String,
    pub condition: String,
    pub reason: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    pub verdict: Verdict,
    pub verdict_text: String,
    pub unreachable_actions: Vec<UnreachableAction>,
    pub unreachable_goals: Vec<GoalFinding>,
    pub never_produced: Vec<String>,
    pub never_required: Vec<String>,
    /// Conditional effects that can never fire (models beyond STRIPS).
    pub dead_conditional_effects: Vec<DeadEffect>,
    /// Actions the plan does not use (only with a plan).
    pub unused_actions: Vec<String>,
    /// Involved action schemas / all action schemas (only with a plan).
    pub involved_actions_rate: Option<f64>,
    /// The plan's validation summary (only with a plan).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<String>,
    /// Relaxed-reachable ground facts and actions.
    pub reachable_facts: usize,
    pub reachable_ground_actions: usize,
    pub diagnostics: Vec<Diagnostic>,
    pub seconds: f64,
}

#[cfg(test)]
mod tests {
    use super::ReasonKind;

    #[test]
    fn a_reason_kind_serialises_as_its_word() {
        use ReasonKind::*;
        for k in [
            NeverProduced,
            ProducedOnlyByUnreachable,
            NotInInit,
            UndefinedCost,
        ] {
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.as_str()));
            assert_eq!(k, k.as_str());
        }
        assert_eq!(ReasonKind::WrongTypesInInit, "wrong-types-in-init");
    }
}
