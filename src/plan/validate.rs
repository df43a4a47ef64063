//! Plan validation: simulates a plan step by step on the lifted model (closed world, deletes before
//! adds), reporting the first step that cannot be applied or the goal literals still false at the end,
//! with the trace of states for a UI to step through; and the plan's cost ([`plan_cost`]), checked
//! against the cost a plan file states.

use super::compile::{compile, Purpose};
use super::cost_terms::{object_names, CostTerms};
use super::guard::Guard;
use super::limits::Limits;
use super::outcome::{Outcome, StopReason};
use super::plan_text::{CostKind, Plan, PlanCost};
use super::task::{NotCompiled, Task, Term};
use super::trace::Trace;
use super::validation::StepFailureKind;
use super::validation::{
    action_named, step_prologue, undefined_cost_message, StepFailure, UnsatisfiedGoal, Validation,
};
use crate::model::formula::Cost;
use crate::model::{Features, Model};
use rustc_hash::FxHashSet;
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
/// planner does: compiled once, not twice); a model beyond STRIPS is simulated on its formulas
/// (`validate_adl.rs`).
pub(crate) fn validate_on(
    model: &Model,
    features: &Features,
    task: Option<&Task>,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut v = if !features.formulas {
        simulate(
            model,
            features,
            task.filter(|t| !t.beyond_strips),
            plan,
            guard,
            keep_trace,
        )?
    } else {
        super::validate_adl::validate_adl(model, plan, guard, keep_trace)?
    };
    if v.failure.is_none() && v.model_error.is_none() {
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
    }
    Ok(v)
}

/// The STRIPS fast path of [`validate_on`].
fn simulate(
    model: &Model,
    features: &Features,
    compiled: Option<&Task>,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut v = Validation::default();
    let own;
    let task = match compiled {
        Some(t) => t,
        None => match compile(model, features, Purpose::Validation, guard) {
            Ok(t) => {
                own = t;
                &own
            }
            Err(NotCompiled::Refused(e)) => {
                v.model_error = Some(e);
                return Ok(v);
            }
            Err(NotCompiled::Stopped(stop)) => return Err(stop),
        },
    };
    // Names are case-insensitive, as in PDDL: an exact match first, then any case.
    let object = |arg: &str| {
        task.object_index.get(arg).copied().or_else(|| {
            (0..task.objects.len() as u32)
                .find(|&o| task.objects[o as usize].eq_ignore_ascii_case(arg))
        })
    };
    // The state's atoms as keys `[pred, args...]`, looked up through one scratch buffer (no
    // allocation per precondition).
    let mut state: FxHashSet<Vec<u32>> = task.init.iter().map(|(p, a)| key(*p, a)).collect();
    let mut buf: Vec<u32> = Vec::new();
    let text = |k: &[u32]| task.atom_text(k[0], &k[1..]);
    let mut bytes = 0;
    if keep_trace {
        v.trace = Trace::start(state.iter().map(|k| text(k)));
        bytes = v.trace.initial_bytes();
    }
    for (i, step) in plan.steps.iter().enumerate() {
        if let Some(stop) = guard.check_now().or_else(|| guard.memory(bytes)) {
            return Err(stop);
        }
        let mut binding = Vec::with_capacity(step.args.len());
        let type_error = |o: u32, types: &[String]| {
            let ty = task.type_of(o);
            (!task.fits(ty, types)).then(|| ty.to_string())
        };
        let costs = &task.costs;
        let ai = match step_prologue(
            model,
            costs,
            i,
            step,
            object,
            type_error,
            |_, o| o,
            &mut binding,
        ) {
            Ok(ai) => ai,
            Err(f) => return Ok(v.failed(*f)),
        };
        let action = &model.actions[ai];
        let la = &task.actions[ai];
        let term = |t: &Term| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        };
        let mut failed: Option<(usize, bool)> = None;
        for e in &la.eq {
            if (term(&e.a) == term(&e.b)) == e.negated {
                failed = Some((e.src, false));
                break;
            }
        }
        if failed.is_none() {
            for a in &la.pre {
                if !state.contains(ground_key(&mut buf, a.pred, &a.args, &binding)) {
                    failed = Some((a.src, false));
                    break;
                }
            }
        }
        if failed.is_none() {
            for a in &la.neg {
                if state.contains(ground_key(&mut buf, a.pred, &a.args, &binding)) {
                    failed = Some((a.src, true));
                    break;
                }
            }
        }
        if let Some((src, _)) = failed {
            let lit = &action.preconditions[src];
            let ground = ground_text(lit, action, &step.args);
            v.failure = Some(StepFailure::at(
                i,
                step,
                StepFailureKind::PreconditionFalse,
                Some(ground.clone()),
                Some(model.literal_pointer(ai, "preconditions", src)),
                format!("precondition {ground} (written {lit}) does not hold in the state before this step"),
            ));
            return Ok(v);
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for d in &la.del {
            let k = ground_key(&mut buf, d.pred, &d.args, &binding);
            if state.remove(k) && keep_trace {
                removed.push(text(k));
            }
        }
        for a in &la.add {
            let k = ground_key(&mut buf, a.pred, &a.args, &binding);
            if !state.contains(k) {
                if keep_trace {
                    added.push(text(k));
                }
                state.insert(k.to_vec());
            }
        }
        v.steps_applied += 1;
        if keep_trace {
            bytes += v.trace.push(added, removed);
        }
    }
    for g in &task.goal {
        let holds = state.contains(key(g.pred, &g.args).as_slice());
        if holds == g.negated {
            v.unsatisfied_goals.push(UnsatisfiedGoal {
                index: g.src,
                path: model.pointer("/problem/goal", g.src),
                literal: model.problem.goal[g.src].to_string(),
            });
        }
    }
    for &i in &task.false_goals {
        v.unsatisfied_goals.push(UnsatisfiedGoal {
            index: i,
            path: model.pointer("/problem/goal", i),
            literal: model.problem.goal[i].to_string(),
        });
    }
    v.unsatisfied_goals.sort_by_key(|g| g.index);
    v.valid = v.unsatisfied_goals.is_empty();
    Ok(v)
}

/// The state key `[pred, args...]` of a ground atom.
fn key(pred: u32, args: &[u32]) -> Vec<u32> {
    let mut k = Vec::with_capacity(args.len() + 1);
    k.push(pred);
    k.extend_from_slice(args);
    k
}

/// The state key of `pred(args)` under `binding`, written into `buf`.
fn ground_key<'b>(buf: &'b mut Vec<u32>, pred: u32, args: &[Term], binding: &[u32]) -> &'b [u32] {
    buf.clear();
    buf.push(pred);
    buf.extend(args.iter().map(|t| match *t {
        Term::Param(i) => binding[i],
        Term::Obj(o) => o,
    }));
    buf
}

/// The literal with parameters replaced by the step's arguments, e.g. `at(ball1, rooma)`.
fn ground_text(
    lit: &crate::model::Literal,
    action: &crate::model::Action,
    args: &[String],
) -> String {
    let mut l = lit.clone();
    for a in &mut l.args {
        if let Some(i) = action.params.iter().position(|p| &p.name == a) {
            *a = args[i].clone();
        }
    }
    l.to_string()
}
