//! Plan validation: simulates a plan step by step on the model (closed world, deletes before
//! adds), reporting the first step that cannot be applied or the goal literals still false at the
//! end, with the trace of states for a UI to step through; and the plan's cost ([`plan_cost`]),
//! checked against the cost a plan file states. One simulation (`simulation`) over the ground task
//! for a STRIPS model (`ground_task`, the fast path) or over the formulas (`formulas`, `world`,
//! with derived predicates by `derive` over `atom_store`).

mod atom_store;
mod derive;
mod formulas;
mod ground_task;
mod plan_cost;
mod simulation;
mod world;

pub use plan_cost::{plan_cost, CostError};

use super::compile::{compile, Purpose};
use super::guard::Guard;
use super::limits::Limits;
use super::outcome::{Outcome, StopReason};
use super::plan_text::Plan;
use super::task::{NotCompiled, Task};
use super::validation::Validation;
use crate::model::{Features, Model};
use formulas::Formulas;
use ground_task::GroundTask;
use simulation::simulate;

/// Simulates `plan` from the model's initial state (unlimited; see [`super::step4`] for a bounded run).
pub fn validate(model: &Model, plan: &Plan) -> Validation {
    let limits = Limits::default();
    let mut guard = Guard::new(&limits, std::time::Instant::now());
    match validate_on(model, &Features::of(model), None, plan, &mut guard, true) {
        Ok(v) => v,
        // Unreachable without limits; an empty, invalid validation keeps it panic-free.
        Err(stop) => Validation {
            model_error: Some(stop.message()),
            ..Validation::default()
        },
    }
}

/// [`validate`] with its trace, under `limits` (what `pddl-forge validate` runs, with the default
/// memory bound): a limit that stops the simulation is said in `stopped` and `stop_message`, never
/// as a verdict on the plan.
pub fn validate_limited(model: &Model, plan: &Plan, limits: &Limits) -> Validation {
    let mut guard = Guard::new(limits, std::time::Instant::now());
    match validate_on(model, &Features::of(model), None, plan, &mut guard, true) {
        Ok(v) => v,
        Err(stop) => Validation {
            stopped: Some(stop.status()),
            stop_message: stop.message(),
            ..Validation::default()
        },
    }
}

/// [`validate`] without the trace, under `limits` (time, memory, cancel); a limit that stops it is
/// the outcome of the run, "… while validating the plan".
pub fn validate_within(model: &Model, plan: &Plan, limits: &Limits) -> Result<Validation, Outcome> {
    let mut guard = Guard::new(limits, std::time::Instant::now());
    validate_on(model, &Features::of(model), None, plan, &mut guard, false)
        .map_err(stopped_validating)
}

/// The outcome of a run whose plan validation a limit stopped: "… while validating the plan".
pub(crate) fn stopped_validating(stop: StopReason) -> Outcome {
    match stop.into_outcome() {
        Outcome::TimeLimit(m) => Outcome::TimeLimit(format!("{m} while validating the plan")),
        Outcome::MemoryLimit(m) => Outcome::MemoryLimit(format!("{m} while validating the plan")),
        o => o,
    }
}

/// The one validator: simulates `plan` on the model (classified as `features`) under the guard's
/// time, memory (of the state trace, when kept) and cancel limits; once every step applies, the
/// plan's cost is computed (a step whose cost is undefined fails the plan). A STRIPS model takes
/// the fast path over its task (`task` when the caller compiled it already, as the built-in
/// planner does: compiled once, not twice); a model beyond STRIPS is simulated on its formulas.
pub(crate) fn validate_on(
    model: &Model,
    features: &Features,
    task: Option<&Task>,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let unusable = |e: String| Validation {
        model_error: Some(e),
        ..Validation::default()
    };
    if features.formulas {
        return match Formulas::new(model, guard) {
            Ok(mut f) => simulate(model, &mut f, plan, guard, keep_trace),
            Err(e) => Ok(unusable(e.to_string())),
        };
    }
    if let Some(t) = task.filter(|t| !t.beyond_strips) {
        return simulate(
            model,
            &mut GroundTask::new(model, t),
            plan,
            guard,
            keep_trace,
        );
    }
    match compile(model, features, Purpose::Validation, guard) {
        Ok(t) => simulate(
            model,
            &mut GroundTask::new(model, &t),
            plan,
            guard,
            keep_trace,
        ),
        Err(NotCompiled::Refused(e)) => Ok(unusable(e)),
        Err(NotCompiled::Stopped(stop)) => Err(stop),
    }
}
