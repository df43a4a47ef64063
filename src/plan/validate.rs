//! Plan validation: simulates a plan step by step on the lifted model (closed world, deletes before
//! adds), reporting the first step that cannot be applied or the goal literals still false at the end,
//! with the trace of states for a UI to step through.

use super::task::{bind, Task, Term};
use super::{Guard, Limits, Plan, StopReason};
use crate::model::Model;
use serde::Serialize;
use std::collections::{BTreeSet, HashMap, HashSet};

/// Why a step cannot be applied.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct StepFailure {
    /// 1-based step number.
    pub step: usize,
    /// The step as written, e.g. `(pick ball1 rooma left)`.
    pub text: String,
    /// unknown-action, wrong-arity, unknown-object, wrong-type or precondition-false.
    pub kind: String,
    /// The failing precondition, ground (for precondition-false).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub literal: Option<String>,
    /// JSON pointer of the failing precondition or of the action.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    pub message: String,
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
    /// The states (sorted ground atoms): `trace[0]` is the initial state, `trace[i]` the state after step i.
    pub trace: Vec<Vec<String>>,
    /// Set when the model itself cannot be simulated (an unknown name in it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_error: Option<String>,
}

impl Validation {
    /// One-paragraph summary for humans and LLMs.
    pub fn summary(&self) -> String {
        if let Some(e) = &self.model_error {
            return format!("The plan cannot be checked: {e}");
        }
        if let Some(f) = &self.failure {
            return format!("Step {} {} fails: {}", f.step, f.text, f.message);
        }
        if !self.unsatisfied_goals.is_empty() {
            let g: Vec<&str> = self
                .unsatisfied_goals
                .iter()
                .map(|g| g.literal.as_str())
                .collect();
            return format!(
                "All {} steps apply, but these goal literals are false at the end: {}",
                self.steps_applied,
                g.join(", ")
            );
        }
        format!(
            "The plan is valid: {} steps, every goal literal holds at the end.",
            self.steps_applied
        )
    }
}

type Fact = (u32, Vec<u32>);

/// Simulates `plan` from the model's initial state (unlimited; see [`super::step4`] for a bounded run).
pub fn validate(model: &Model, plan: &Plan) -> Validation {
    let limits = Limits::default();
    let mut guard = Guard::new(&limits, std::time::Instant::now());
    match validate_guarded(model, plan, &mut guard) {
        Ok(v) => v,
        // Unreachable without limits; an empty, invalid validation keeps it panic-free.
        Err(stop) => Validation {
            model_error: Some(stop.message()),
            ..Validation::default()
        },
    }
}

/// [`validate`] under the guard's time, memory (of the state trace) and cancel limits.
pub(crate) fn validate_guarded(
    model: &Model,
    plan: &Plan,
    guard: &mut Guard,
) -> Result<Validation, StopReason> {
    if !super::beyond::unsupported_features(model).is_empty() {
        return super::validate_adl::validate_adl(model, plan, guard);
    }
    let mut v = Validation::default();
    let task = match Task::compile(model) {
        Ok(t) => t,
        Err(e) => {
            v.model_error = Some(e);
            return Ok(v);
        }
    };
    let lower_objects: HashMap<String, u32> = task
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| (o.to_ascii_lowercase(), i as u32))
        .collect();
    let mut state: HashSet<Fact> = task.init.iter().cloned().collect();
    let snapshot = |s: &HashSet<Fact>| -> Vec<String> {
        s.iter()
            .map(|(p, a)| task.atom_text(*p, a))
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect()
    };
    let trace_bytes = |t: &[String]| t.iter().map(|a| a.len() + 24).sum::<usize>() + 24;
    v.trace.push(snapshot(&state));
    let mut bytes = trace_bytes(&v.trace[0]);
    for (i, step) in plan.steps.iter().enumerate() {
        if let Some(stop) = guard.check_now().or_else(|| guard.memory(bytes)) {
            return Err(stop);
        }
        let fail = |kind: &str, literal: Option<String>, path: Option<String>, message: String| {
            StepFailure {
                step: i + 1,
                text: step.to_string(),
                kind: kind.to_string(),
                literal,
                path,
                message,
            }
        };
        let Some(ai) = model
            .actions
            .iter()
            .position(|a| a.name.eq_ignore_ascii_case(&step.action))
        else {
            let names: Vec<&str> = model.actions.iter().map(|a| a.name.as_str()).collect();
            v.failure = Some(fail(
                "unknown-action",
                None,
                None,
                format!(
                    "the domain has no action '{}' (actions: {})",
                    step.action,
                    names.join(", ")
                ),
            ));
            return Ok(v);
        };
        let action = &model.actions[ai];
        let la = &task.actions[ai];
        let apath = Some(model.action_pointer(ai, "signature"));
        if step.args.len() != action.params.len() {
            v.failure = Some(fail(
                "wrong-arity",
                None,
                apath,
                format!(
                    "action {} takes {} arguments, the step gives {}",
                    action.signature(),
                    action.params.len(),
                    step.args.len()
                ),
            ));
            return Ok(v);
        }
        let mut binding = Vec::with_capacity(step.args.len());
        for (arg, p) in step.args.iter().zip(&action.params) {
            let Some(&o) = lower_objects.get(&arg.to_ascii_lowercase()) else {
                v.failure = Some(fail(
                    "unknown-object",
                    None,
                    apath,
                    format!("'{arg}' is not an object of the problem nor a constant"),
                ));
                return Ok(v);
            };
            if !task.fits(task.type_of(o), &p.types) {
                v.failure = Some(fail(
                    "wrong-type",
                    None,
                    apath,
                    format!(
                        "'{arg}' is of type {}, but parameter '{}' expects {}",
                        task.type_of(o),
                        p.name,
                        p.types.join(" or ")
                    ),
                ));
                return Ok(v);
            }
            binding.push(o);
        }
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
                if !state.contains(&(a.pred, bind(&a.args, &binding))) {
                    failed = Some((a.src, false));
                    break;
                }
            }
        }
        if failed.is_none() {
            for a in &la.neg {
                if state.contains(&(a.pred, bind(&a.args, &binding))) {
                    failed = Some((a.src, true));
                    break;
                }
            }
        }
        if let Some((src, _)) = failed {
            let lit = &action.preconditions[src];
            let ground = ground_text(lit, action, &step.args);
            v.failure = Some(fail(
                "precondition-false",
                Some(ground.clone()),
                Some(model.literal_pointer(ai, "preconditions", src)),
                format!("precondition {ground} (written {lit}) does not hold in the state before this step"),
            ));
            return Ok(v);
        }
        for d in &la.del {
            state.remove(&(d.pred, bind(&d.args, &binding)));
        }
        for a in &la.add {
            state.insert((a.pred, bind(&a.args, &binding)));
        }
        v.steps_applied += 1;
        let snap = snapshot(&state);
        bytes += trace_bytes(&snap);
        v.trace.push(snap);
    }
    for g in &task.goal {
        let holds = state.contains(&(g.pred, g.args.clone()));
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
