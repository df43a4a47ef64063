//! The result of a plan's validation ([`Validation`], the [`StepFailure`] of the first step that
//! cannot be applied, the goals left false) and what every simulation asks first of a step
//! ([`step_action`]): one report whichever simulation produced it.

use super::cost_terms::{CostTerms, Undefined};
use super::outcome::Status;
use super::plan_text::{steps, PlanCost, PlanStep, StatedCost};
use super::trace::Trace;
use crate::model::Model;
use serde::Serialize;

/// What kind of failure a plan step has, serialised as its word (`unknown-action`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepFailureKind {
    /// The domain has no action of the step's name.
    UnknownAction,
    /// The step gives another number of arguments than the action has parameters.
    WrongArity,
    /// An argument names no object or constant.
    UnknownObject,
    /// An argument's type does not fit its parameter.
    WrongType,
    /// A precondition does not hold in the state before the step.
    PreconditionFalse,
    /// The step's cost names a numeric value the initial state does not give.
    UndefinedCost,
    /// The plan's cost exceeds what a 64-bit count holds.
    Overflow,
}

impl StepFailureKind {
    /// The JSON word.
    pub fn as_str(self) -> &'static str {
        match self {
            StepFailureKind::UnknownAction => "unknown-action",
            StepFailureKind::WrongArity => "wrong-arity",
            StepFailureKind::UnknownObject => "unknown-object",
            StepFailureKind::WrongType => "wrong-type",
            StepFailureKind::PreconditionFalse => "precondition-false",
            StepFailureKind::UndefinedCost => "undefined-cost",
            StepFailureKind::Overflow => "overflow",
        }
    }
}

impl std::fmt::Display for StepFailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for StepFailureKind {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<str> for StepFailureKind {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

/// Why a step cannot be applied.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct StepFailure {
    /// 1-based step number.
    pub step: usize,
    /// The step as written, e.g. `(pick ball1 rooma left)`.
    pub text: String,
    /// unknown-action, wrong-arity, unknown-object, wrong-type, precondition-false or
    /// undefined-cost (the step's cost names a numeric value the initial state does not give).
    pub kind: StepFailureKind,
    /// The failing precondition, ground (for precondition-false).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub literal: Option<String>,
    /// JSON pointer of the failing precondition or of the action.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    pub message: String,
}

impl StepFailure {
    /// The failure of plan step `i` (0-based).
    pub(super) fn at(
        i: usize,
        step: &PlanStep,
        kind: StepFailureKind,
        literal: Option<String>,
        path: Option<String>,
        message: String,
    ) -> StepFailure {
        StepFailure {
            step: i + 1,
            text: step.to_string(),
            kind,
            literal,
            path,
            message,
        }
    }
}

/// The index of the model's action named `name` (plan files are case-insensitive).
pub(super) fn action_named(model: &Model, name: &str) -> Option<usize> {
    model
        .actions
        .iter()
        .position(|a| a.name.eq_ignore_ascii_case(name))
}

/// The action of plan step `i` (0-based) by name, its arguments counted, and the instance's cost
/// term given a value: the action's index, or the step's failure (`unknown-action`, naming the
/// domain's actions, `wrong-arity`, or `undefined-cost`: an instance whose cost has no value does
/// not exist, as grounding never builds it; `cost_terms.rs`). What the simulation asks first of a
/// step. Arguments that name no object are left to the simulation (`unknown-object`).
pub(super) fn step_action(
    model: &Model,
    costs: &CostTerms,
    i: usize,
    step: &PlanStep,
) -> Result<usize, Box<StepFailure>> {
    let fail = |kind: StepFailureKind, path: Option<String>, message: String| {
        StepFailure::at(i, step, kind, None, path, message)
    };
    let Some(ai) = action_named(model, &step.action) else {
        let names: Vec<&str> = model.actions.iter().map(|a| a.name.as_str()).collect();
        return Err(Box::new(fail(
            StepFailureKind::UnknownAction,
            None,
            format!(
                "the domain has no action '{}' (actions: {})",
                step.action,
                names.join(", ")
            ),
        )));
    };
    let a = &model.actions[ai];
    if step.args.len() != a.params.len() {
        return Err(Box::new(fail(
            StepFailureKind::WrongArity,
            Some(model.action_pointer(ai, "signature")),
            format!(
                "action {} takes {} arguments, the step gives {}",
                a.signature(),
                a.params.len(),
                step.args.len()
            ),
        )));
    }
    let binding: Option<Vec<u32>> = step.args.iter().map(|x| costs.object(x)).collect();
    if let Some(b) = binding {
        if let Err(u) = costs.cost(ai, &b) {
            return Err(Box::new(fail(
                StepFailureKind::UndefinedCost,
                Some(model.action_pointer(ai, "cost")),
                undefined_cost_message(model, ai, &u),
            )));
        }
    }
    Ok(ai)
}

/// "its cost road_length(a, c) has no value in the initial state (written road_length(from, to))".
pub(super) fn undefined_cost_message(model: &Model, ai: usize, u: &Undefined) -> String {
    let written = model.actions[ai]
        .cost
        .as_ref()
        .map_or(String::new(), |c| format!(" (written {c})"));
    format!(
        "its cost {} has no value in the initial state{written}, so this instance of the action \
         does not exist (as in Fast Downward)",
        u.ground
    )
}

/// A goal literal not satisfied at the end of the plan.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct UnsatisfiedGoal {
    pub index: usize,
    pub path: String,
    pub literal: String,
}

/// The result of simulating a plan.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Validation {
    /// Every step applied and every goal literal holds at the end.
    pub valid: bool,
    /// Steps applied before stopping.
    pub steps_applied: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<StepFailure>,
    pub unsatisfied_goals: Vec<UnsatisfiedGoal>,
    /// The states the plan passes through: `trace.state(0)` is the initial state, `state(i)` the
    /// state after step i. Only [`validate`] keeps it (for a UI to step through); the checks under
    /// limits ([`validate_within`], step 4) need the verdict only.
    pub trace: Trace,
    /// Set when the model itself cannot be simulated (an unknown name in it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_error: Option<String>,
    /// The plan's cost on the model, once every step applied ([`plan_cost`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost: Option<PlanCost>,
    /// The cost the plan file states, when it states one ([`Validation::check_stated_cost`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stated_cost: Option<StatedCost>,
    /// The stated cost is not the computed one (the plan is then invalid).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub cost_mismatch: bool,
    /// A limit stopped the simulation before its verdict (`timeout`, `memory-limit`, `cancelled`):
    /// `valid` is false and nothing is said of the plan ([`validate_limited`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Status>,
    /// The limit's message when `stopped`, else empty.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub stop_message: String,
}

/// "All 3 steps apply", "The 1 step applies", "The empty plan applies".
fn all_apply(n: usize) -> String {
    match n {
        0 => "The empty plan applies".to_string(),
        1 => "The 1 step applies".to_string(),
        n => format!("All {n} steps apply"),
    }
}

impl Validation {
    /// The validation failed at `f`.
    pub(super) fn failed(mut self, f: StepFailure) -> Validation {
        self.failure = Some(f);
        self
    }
    /// One-paragraph summary for humans and LLMs.
    pub fn summary(&self) -> String {
        if let Some(st) = self.stopped {
            return format!(
                "The plan was not checked to the end ({st}): {} while validating the plan.",
                self.stop_message
            );
        }
        if let Some(e) = &self.model_error {
            return format!("The plan cannot be checked: {e}");
        }
        if let Some(f) = &self.failure {
            return format!("Step {} {} fails: {}", f.step, f.text, f.message);
        }
        if let (true, Some(stated), Some(cost)) = (self.cost_mismatch, self.stated_cost, self.cost)
        {
            return format!(
                "{}, but the plan file states cost {} (line {}) and the plan costs {cost}.",
                all_apply(self.steps_applied),
                stated.value,
                stated.line
            );
        }
        if !self.unsatisfied_goals.is_empty() {
            let g: Vec<&str> = self
                .unsatisfied_goals
                .iter()
                .map(|g| g.literal.as_str())
                .collect();
            return format!(
                "{}, but these goal literals are false at the end: {}",
                all_apply(self.steps_applied),
                g.join(", ")
            );
        }
        let stated = match self.stated_cost {
            Some(s) => format!(" as the plan file states (line {})", s.line),
            None => String::new(),
        };
        let cost = self
            .cost
            .map_or(String::new(), |c| format!(", cost {c}{stated}"));
        format!(
            "The plan is valid: {}{cost}, every goal literal holds at the end.",
            steps(self.steps_applied)
        )
    }

    /// Compares the cost a plan file states with the computed one: a different value makes the
    /// plan invalid (the kind, `unit` or `general`, is not compared: it only labels the number).
    /// Without a computed cost (a step failed) there is nothing to compare.
    pub fn check_stated_cost(&mut self, stated: Option<StatedCost>) {
        self.stated_cost = stated;
        if let (Some(s), Some(c)) = (stated, self.cost) {
            if s.value != c.value {
                self.cost_mismatch = true;
                self.valid = false;
            }
        }
    }

    /// Whether a planner's plan counts as solved: valid on the model and, when its plan file
    /// states a cost, of that cost ([`Validation::check_stated_cost`]). Otherwise the error that
    /// replaces "solved", naming `planner` (`built-in` or `fast-downward`). What step 4 and `plan`
    /// both ask of a plan.
    pub fn accept(&mut self, planner: &str, stated: Option<StatedCost>) -> Result<(), Rejected> {
        self.check_stated_cost(stated);
        if self.valid {
            return Ok(());
        }
        let by_fast_downward = planner == "fast-downward";
        let summary = self.summary();
        Err(match (self.cost_mismatch, self.stated_cost, self.cost) {
            (true, Some(s), Some(cost)) => Rejected::CostMismatch {
                by_fast_downward,
                stated: s,
                cost,
                summary,
            },
            _ => Rejected::Invalid {
                by_fast_downward,
                summary,
            },
        })
    }
}

/// Why a planner's plan does not count as solved ([`Validation::accept`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    /// The plan file states a cost other than the plan's cost on the model.
    #[error(
        "{}'s plan file states cost {} (sas_plan line {}) but the plan costs {cost} on the model, \
         so it does not count as solved: {summary}",
        who(*.by_fast_downward),
        .stated.value,
        .stated.line
    )]
    CostMismatch {
        by_fast_downward: bool,
        stated: StatedCost,
        cost: PlanCost,
        summary: String,
    },
    /// The plan does not solve the task on the model.
    #[error(
        "{} returned a plan that does not solve the task: {summary}",
        who(*.by_fast_downward)
    )]
    Invalid {
        by_fast_downward: bool,
        summary: String,
    },
}

/// The planner as the rejection names it.
fn who(by_fast_downward: bool) -> &'static str {
    if by_fast_downward {
        "Fast Downward"
    } else {
        "the built-in planner"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_failure_kind_serialises_as_its_word() {
        use StepFailureKind::*;
        for k in [UnknownAction, WrongType, PreconditionFalse, UndefinedCost] {
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{k}\""));
        }
        assert_eq!(WrongArity, "wrong-arity");
        assert_eq!(Overflow.as_str(), "overflow");
    }

    #[test]
    fn the_summary_counts_steps_in_words_that_agree() {
        assert_eq!(all_apply(0), "The empty plan applies");
        assert_eq!(all_apply(1), "The 1 step applies");
        assert_eq!(all_apply(3), "All 3 steps apply");
        let one = Validation {
            valid: true,
            steps_applied: 1,
            ..Validation::default()
        };
        assert!(
            one.summary().starts_with("The plan is valid: 1 step,"),
            "{}",
            one.summary()
        );
    }
}
