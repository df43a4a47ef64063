//! `solve_improving`: the built-in planner's first plan, then cheaper ones within the same limits
//! ([`super::improve`]), each validated on the model before it replaces the last; what each
//! iteration gave and how the improvement ended, for the report.

use super::grounded::Grounded;
use super::guard::Guard;
use super::improve::{improve, Ended, Rejection};
use super::limits::Limits;
use super::outcome::{Outcome, PlanReport};
use super::plan_text::{Plan, PlanCost};
use super::solve::solve_then;
use super::task::Task;
use super::validate;
use super::validation::Validation;
use crate::model::{Features, Model};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One plan of the improvement, as the report lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImprovedPlan {
    /// 0 for the first plan (the greedy search's), then 1, 2, ...
    pub iteration: usize,
    /// The weight of the weighted A* that found it; `null` for the first plan.
    pub weight: Option<u64>,
    pub length: usize,
    pub cost: PlanCost,
    /// Seconds from the start of the run to this plan.
    pub seconds: f64,
}

/// How the improvement ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImprovementEnd {
    /// No cheaper plan exists: the reported plan is optimal for the model's costs.
    ProvedOptimal,
    /// The time limit, the memory bound or a cancel came first: the reported plan is the best
    /// found, not proved optimal.
    Timeout,
    MemoryLimit,
    Cancelled,
    /// Not tried (derived predicates), or stopped on a plan that did not improve on the model.
    NotImproved,
}

/// The anytime part of a run: every plan in the order found (each one validated on the model and
/// cheaper than the one before), the one reported, and how it ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Improvement {
    pub plans: Vec<ImprovedPlan>,
    /// The iteration whose plan is reported (the cheapest: the last).
    pub chosen: usize,
    pub ended: ImprovementEnd,
    /// The ending in words.
    pub ended_message: String,
}

/// [`super::solve_validated`], then cheaper plans until the limits stop it or none exists: the
/// report holds the cheapest validated plan (and its validation); `on_plan` hears of each as it is
/// accepted (a UI shows the improvement as it goes).
pub fn solve_improving(
    model: &Model,
    limits: &Limits,
    mut on_plan: impl FnMut(&Plan, &ImprovedPlan),
) -> (
    PlanReport,
    Option<Result<Validation, Outcome>>,
    Option<Improvement>,
) {
    let started = Instant::now();
    let (mut report, after) =
        solve_then(model, limits, |features, task, grounded, report, guard| {
            let Outcome::Solved(first) = &report.outcome else {
                unreachable!("called with a plan")
            };
            let first = first.clone();
            let v = validate::validate_on(model, features, Some(task), &first, guard, false)
                .map_err(validate::stopped_validating);
            let v = match v {
                Ok(v) if v.valid => v,
                v => return (v, None),
            };
            let run = Run {
                model,
                features,
                task,
                grounded,
                started,
            };
            let (best, v, improvement) = improve_validated(&run, guard, first, v, &mut on_plan);
            report.outcome = Outcome::Solved(best);
            (Ok(v), Some(improvement))
        });
    report.seconds = started.elapsed().as_secs_f64();
    match after {
        Some((v, improvement)) => (report, Some(v), improvement),
        None => (report, None, None),
    }
}

/// What an improvement reads of the run it continues: the model, the task and grounding its first
/// plan was found on, and when the run started (each plan's `seconds` count from there).
pub(crate) struct Run<'a> {
    pub model: &'a Model,
    pub features: &'a Features,
    pub task: &'a Task,
    pub grounded: &'a Grounded,
    pub started: Instant,
}

/// Cheaper plans than `first` (which validated on the model as `v`) under `guard`, each validated
/// before it replaces the last and told to `on_plan` (the first one too): the cheapest plan, its
/// validation, and what each iteration gave.
pub(crate) fn improve_validated(
    run: &Run,
    guard: &mut Guard,
    first: Plan,
    v: Validation,
    on_plan: &mut impl FnMut(&Plan, &ImprovedPlan),
) -> (Plan, Validation, Improvement) {
    let Run {
        model,
        features,
        task,
        grounded,
        started,
    } = *run;
    let unit = !model.problem.minimize_total_cost;
    let cost = v.cost.unwrap_or(PlanCost::unit(first.steps.len()));
    let entry = |iteration, weight, plan: &Plan, cost| ImprovedPlan {
        iteration,
        weight,
        length: plan.steps.len(),
        cost,
        seconds: started.elapsed().as_secs_f64(),
    };
    let mut plans = vec![entry(0, None, &first, cost)];
    on_plan(&first, &plans[0]);
    let mut best = (first, v);
    let ended = improve(task, grounded, guard, unit, cost.value, |found, guard| {
        let v = validate::validate_on(model, features, Some(task), &found.plan, guard, false)
            .map_err(Rejection::ValidationStopped)?;
        if !v.valid {
            return Err(Rejection::Refused(v.summary()));
        }
        let cost = v.cost.unwrap_or(PlanCost::unit(found.plan.steps.len()));
        let e = entry(plans.len(), Some(found.weight), &found.plan, cost);
        on_plan(&found.plan, &e);
        plans.push(e);
        best = (found.plan, v);
        Ok(cost.value)
    });
    let (end, message) = match ended {
        Ended::Exhausted => (
            ImprovementEnd::ProvedOptimal,
            "no cheaper plan exists: the search under the best cost was exhausted".to_string(),
        ),
        Ended::Stopped(stop) => (
            match stop.status() {
                super::Status::MemoryLimit => ImprovementEnd::MemoryLimit,
                super::Status::Cancelled => ImprovementEnd::Cancelled,
                _ => ImprovementEnd::Timeout,
            },
            format!(
                "stopped: {}; the best plan found is not proved optimal",
                stop.message()
            ),
        ),
        Ended::NotTried(why) => (ImprovementEnd::NotImproved, format!("not tried: {why}")),
        Ended::Rejected(why) => (ImprovementEnd::NotImproved, format!("stopped: {why}")),
    };
    let chosen = plans.len() - 1;
    let improvement = Improvement {
        plans,
        chosen,
        ended: end,
        ended_message: message,
    };
    (best.0, best.1, improvement)
}
