//! The one plan simulation: steps looked up and their arguments bound, the guard's time, memory and
//! cancel limits read before each step, the trace of states, the first step that cannot be applied
//! (with its literal and path), the goals left false and the plan's cost. How a step's precondition
//! is tested, its effects applied and the goal tested is the [`Semantics`] of the model: over the
//! ground task for STRIPS (the fast path, `ground_task`) or over the formulas (`formulas`).

use super::plan_cost::plan_cost;
use crate::model::{Model, Param};
use crate::plan::cost_terms::CostTerms;
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use crate::plan::plan_text::{Plan, PlanStep};
use crate::plan::trace::Trace;
use crate::plan::validation::{
    action_named, step_action, StepFailure, StepFailureKind, UnsatisfiedGoal, Validation,
};

/// How a model's states and steps are read: what differs between STRIPS and beyond.
pub(super) trait Semantics<'m> {
    /// An object as a step's argument names it.
    type Object: Copy;
    /// One entry of a step's binding.
    type Bound;

    /// The cost terms, for the step's lookup ([`step_action`]).
    fn costs(&self) -> &CostTerms;
    /// The object a step's argument names (case-insensitive, as in PDDL).
    fn object(&self, arg: &str) -> Option<Self::Object>;
    /// The object's type when it does not fit any of `types`.
    fn type_error(&self, o: Self::Object, types: &[String]) -> Option<String>;
    /// The binding's entry for parameter `p` given object `o`.
    fn bound(p: &'m Param, o: Self::Object) -> Self::Bound;
    /// The trace of the initial state and the bytes charged for it.
    fn start(&self) -> (Trace, usize);
    /// The first precondition of action `ai` under `binding` that is false in the current state
    /// (the state is read as the effects will read it).
    fn unmet(
        &mut self,
        ai: usize,
        step: &PlanStep,
        binding: &mut Vec<Self::Bound>,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<Option<Unmet>, StopReason>;
    /// Applies the effects of action `ai` under `binding` (deletes before adds).
    fn apply(
        &mut self,
        ai: usize,
        binding: &mut Vec<Self::Bound>,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<(), StopReason>;
    /// The goal entries false in the final state, in the goal's order.
    fn goals_false(
        &mut self,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<Vec<UnsatisfiedGoal>, StopReason>;
}

/// A precondition that does not hold: the ground text, its JSON pointer and the message.
pub(super) struct Unmet {
    pub(super) literal: String,
    pub(super) path: String,
    pub(super) message: String,
}

/// The trace of the states passed through, when kept, and the bytes it holds (for the memory
/// guard).
pub(super) struct Record {
    pub(super) keep: bool,
    pub(super) trace: Trace,
    pub(super) bytes: usize,
}

impl Record {
    /// Records a step's change (when the trace is kept).
    pub(super) fn step(&mut self, added: Vec<String>, removed: Vec<String>) {
        if self.keep {
            self.bytes += self.trace.push(added, removed);
        }
    }

    /// Records the derived atoms of the next state (when the trace is kept).
    pub(super) fn derived(&mut self, atoms: impl IntoIterator<Item = String>) {
        if self.keep {
            self.bytes += self.trace.push_derived(atoms);
        }
    }
}

/// Simulates `plan` from the initial state of `sim` under the guard; once every step applies, the
/// plan's cost is computed (a step whose cost is undefined fails the plan).
pub(super) fn simulate<'m, S: Semantics<'m>>(
    model: &'m Model,
    sim: &mut S,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut record = Record {
        keep: keep_trace,
        trace: Trace::default(),
        bytes: 0,
    };
    if keep_trace {
        (record.trace, record.bytes) = sim.start();
    }
    let mut v = Validation::default();
    let mut binding = Vec::new();
    for (i, step) in plan.steps.iter().enumerate() {
        if let Some(stop) = guard.check_now().or_else(|| guard.memory(record.bytes)) {
            return Err(stop);
        }
        binding.clear();
        let ai = match bind_step(model, &*sim, i, step, &mut binding) {
            Ok(ai) => ai,
            Err(f) => return Ok(v.ended(record, *f)),
        };
        if let Some(u) = sim.unmet(ai, step, &mut binding, &mut record, guard)? {
            let kind = StepFailureKind::PreconditionFalse;
            let (literal, path) = (Some(u.literal), Some(u.path));
            let f = StepFailure::at(i, step, kind, literal, path, u.message);
            return Ok(v.ended(record, f));
        }
        sim.apply(ai, &mut binding, &mut record, guard)?;
        v.steps_applied += 1;
    }
    v.unsatisfied_goals = sim.goals_false(&mut record, guard)?;
    v.valid = v.unsatisfied_goals.is_empty();
    v.trace = record.trace;
    match plan_cost(model, plan) {
        Ok(c) => v.cost = Some(c),
        Err(e) => {
            let ai = plan
                .steps
                .get(e.step - 1)
                .and_then(|s| action_named(model, &s.action));
            v.failure = Some(StepFailure {
                step: e.step,
                text: e.text,
                kind: e.kind,
                literal: None,
                path: ai.map(|i| model.action_pointer(i, "cost")),
                message: e.message,
            });
            v.valid = false;
        }
    }
    Ok(v)
}

impl Validation {
    /// The simulation ended at the failure `f`, with the trace so far.
    fn ended(mut self, record: Record, f: StepFailure) -> Validation {
        self.trace = record.trace;
        self.failed(f)
    }
}

/// What the simulation asks first of plan step `i`: its action ([`step_action`]), then its
/// arguments bound into `binding` (each names an object of a type that fits its parameter). The
/// action's index, or the step's failure (also `unknown-object`, `wrong-type`).
fn bind_step<'m, S: Semantics<'m>>(
    model: &'m Model,
    sim: &S,
    i: usize,
    step: &PlanStep,
    binding: &mut Vec<S::Bound>,
) -> Result<usize, Box<StepFailure>> {
    let ai = step_action(model, sim.costs(), i, step)?;
    let fail = |kind: StepFailureKind, message: String| {
        let path = Some(model.action_pointer(ai, "signature"));
        Box::new(StepFailure::at(i, step, kind, None, path, message))
    };
    for (arg, p) in step.args.iter().zip(&model.actions[ai].params) {
        let Some(o) = sim.object(arg) else {
            return Err(fail(
                StepFailureKind::UnknownObject,
                format!("'{arg}' is not an object of the problem nor a constant"),
            ));
        };
        if let Some(ty) = sim.type_error(o, &p.types) {
            return Err(fail(
                StepFailureKind::WrongType,
                format!(
                    "'{arg}' is of type {ty}, but parameter '{}' expects {}",
                    p.name,
                    p.types.join(" or ")
                ),
            ));
        }
        binding.push(S::bound(p, o));
    }
    Ok(ai)
}

#[cfg(test)]
mod tests;
