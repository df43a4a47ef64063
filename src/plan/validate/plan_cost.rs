//! A plan's cost on the model as Fast Downward counts it ([`plan_cost`]), and why it cannot be
//! computed ([`CostError`]): what the validator adds once every step applies, and what a plan
//! file's stated cost is checked against.

use crate::model::formula::Cost;
use crate::model::Model;
use crate::plan::cost_terms::{object_names, CostTerms};
use crate::plan::plan_text::{CostKind, Plan, PlanCost};
use crate::plan::validation::{action_named, undefined_cost_message, StepFailureKind};
use serde::Serialize;

/// Why a plan's cost cannot be computed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, Serialize)]
#[error("step {step} {text}: {message}")]
pub struct CostError {
    /// 1-based step number.
    pub step: usize,
    pub text: String,
    /// undefined-cost, unknown-action, wrong-arity or overflow.
    pub kind: StepFailureKind,
    pub message: String,
}

/// The plan's cost on the model, as Fast Downward counts it: with `(:metric minimize (total-cost))`
/// the sum of each step's action cost (a number, or the static numeric value the initial state gives
/// for the cost term with the step's arguments; 0 for an action without a cost), labelled `general`
/// unless every action costs 1; without the metric one per step (`unit`), action costs ignored.
/// A cost term without a value in the initial state is an error naming the step.
pub fn plan_cost(model: &Model, plan: &Plan) -> Result<PlanCost, CostError> {
    let kind = cost_kind(model);
    if !model.problem.minimize_total_cost {
        return Ok(PlanCost::unit(plan.steps.len()));
    }
    let costs = CostTerms::new(model, &object_names(model));
    let mut total: u64 = 0;
    for (i, step) in plan.steps.iter().enumerate() {
        let err = |kind: StepFailureKind, message: String| CostError {
            step: i + 1,
            text: step.to_string(),
            kind,
            message,
        };
        let Some(ai) = action_named(model, &step.action) else {
            return Err(err(
                StepFailureKind::UnknownAction,
                format!("the domain has no action '{}'", step.action),
            ));
        };
        let action = &model.actions[ai];
        if step.args.len() != action.params.len() {
            return Err(err(
                StepFailureKind::WrongArity,
                format!(
                    "action {} takes {} arguments, the step gives {}",
                    action.signature(),
                    action.params.len(),
                    step.args.len()
                ),
            ));
        }
        // A name that is no object gives no value (`u32::MAX` is never a key).
        let binding: Vec<u32> = step
            .args
            .iter()
            .map(|x| costs.object(x).unwrap_or(u32::MAX))
            .collect();
        let cost = costs.cost(ai, &binding).map_err(|u| {
            err(
                StepFailureKind::UndefinedCost,
                undefined_cost_message(model, ai, &u),
            )
        })?;
        total = total.checked_add(cost).ok_or_else(|| {
            err(
                StepFailureKind::Overflow,
                "the plan's cost exceeds 18446744073709551615".into(),
            )
        })?;
    }
    Ok(PlanCost { value: total, kind })
}

/// Fast Downward's label: `general` when the metric counts action costs and some action may cost
/// other than 1 (no cost counts 0; a cost term unless every value given for its function is 1).
fn cost_kind(model: &Model) -> CostKind {
    if !model.problem.minimize_total_cost {
        return CostKind::Unit;
    }
    let all_one = |f: &str| {
        let mut vals = model
            .problem
            .numeric_init
            .iter()
            .filter(|n| n.function.eq_ignore_ascii_case(f))
            .peekable();
        vals.peek().is_some() && vals.all(|n| n.value == 1)
    };
    let unit = (0..model.actions.len()).all(|i| match &model.actions[i].cost {
        None => false,
        Some(Cost::Number(n)) => *n == 1,
        Some(Cost::Term { function, .. }) => all_one(function),
    });
    if unit {
        CostKind::Unit
    } else {
        CostKind::General
    }
}
