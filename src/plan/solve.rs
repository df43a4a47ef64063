//! The built-in planner's run: compile, ground, search, and optionally validate the plan found.

use super::compile::{compile, Purpose};
use super::ground;
use super::grounded::Grounded;
use super::guard::{self, Guard};
use super::limits::Limits;
use super::outcome::{Outcome, PlanReport};
use super::search;
use super::task::{NotCompiled, Task};
use super::validate;
use super::validation::Validation;
use crate::model::{Features, Model};
use std::time::Instant;

/// Solves the model's problem with the built-in planner. Satisficing: action costs are ignored and the
/// plan is not guaranteed to be shortest.
pub fn solve(model: &Model, limits: &Limits) -> PlanReport {
    solve_then(model, limits, |_, _, _, _, _| ()).0
}

/// [`solve`], then a found plan validated on the model within what is left of the same limits (the
/// `plan` command's guard: a plan that does not validate is never reported solved). A STRIPS
/// model's plan is simulated over the task the planner compiled. `None` without a plan; `Err` is
/// the outcome when a limit stops the validation.
pub fn solve_validated(
    model: &Model,
    limits: &Limits,
) -> (PlanReport, Option<Result<Validation, Outcome>>) {
    solve_then(model, limits, |features, task, _, report, guard| {
        let Outcome::Solved(plan) = &report.outcome else {
            unreachable!("called with a plan")
        };
        validate::validate_on(model, features, Some(task), plan, guard, false)
            .map_err(validate::stopped_validating)
    })
}

/// The built-in planner's run, then `then` when it found a plan (with the model's features, the
/// task, its grounding, the report holding the plan, and the run's guard).
pub(super) fn solve_then<T>(
    model: &Model,
    limits: &Limits,
    then: impl FnOnce(&Features, &Task, &Grounded, &mut PlanReport, &mut Guard) -> T,
) -> (PlanReport, Option<T>) {
    let started = Instant::now();
    let mut guard = Guard::new(limits, started);
    let features = Features::of(model);
    // Freed on a thread of its own: millions of atoms take a while to free.
    let task = match compile(model, &features, Purpose::Search, &guard) {
        Ok(t) => guard::Later::new(t),
        Err(e) => {
            let outcome = match e {
                NotCompiled::Refused(e) => Outcome::Unsupported(e),
                NotCompiled::Stopped(stop) => stop.into_outcome(),
            };
            return (PlanReport::new("built-in", outcome, started), None);
        }
    };
    let grounded = match ground::ground(&task, &mut guard) {
        Ok(g) => g,
        Err(stop) => {
            return (
                PlanReport::new("built-in", stop.into_outcome(), started),
                None,
            )
        }
    };
    let mut report = search::search(&task, &grounded, &mut guard);
    report.seconds = started.elapsed().as_secs_f64();
    let after = matches!(report.outcome, Outcome::Solved(_))
        .then(|| then(&features, &task, &grounded, &mut report, &mut guard));
    guard::drop_later(grounded);
    (report, after)
}
