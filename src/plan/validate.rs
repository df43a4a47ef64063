//! Plan validation: simulates a plan step by step on the lifted model (closed world, deletes before
//! adds), reporting the first step that cannot be applied or the goal literals still false at the end,
//! with the trace of states for a UI to step through; and the plan's cost ([`plan_cost`]), checked
//! against the cost a plan file states.

use super::cost_terms::{object_names, CostTerms, Undefined};
use super::task::{NotCompiled, Task, Term};
use super::trace::Trace;
use super::{CostKind, Guard, Limits, Outcome, Plan, PlanCost, PlanStep, StatedCost, StopReason};
use crate::model::formula::Cost;
use crate::model::Model;
use rustc_hash::FxHashSet;
use serde::Serialize;

/// Why a step cannot be applied.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct StepFailure {
    /// 1-based step number.
    pub step: usize,
    /// The step as written, e.g. `(pick ball1 rooma left)`.
    pub text: String,
    /// unknown-action, wrong-arity, unknown-object, wrong-type, precondition-false or
    /// undefined-cost (the step's cost names a numeric value the initial state does not give).
    pub kind: String,
    /// The failing precondition, ground (for precondition-false).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub literal: Option<String>,
    /// JSON pointer of the failing precondition or of the action.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    pub message: String,
}

/// The index of the model's action named `name` (plan files are case-insensitive).
fn action_named(model: &Model, name: &str) -> Option<usize> {
    model
        .actions
        .iter()
        .position(|a| a.name.eq_ignore_ascii_case(name))
}

/// The action of plan step `i` (0-based) by name, its arguments counted, and the instance's cost
/// term given a value: the action's index, or the step's failure (`unknown-action`, naming the
/// domain's actions, `wrong-arity`, or `undefined-cost`: an instance whose cost has no value does
/// not exist, as grounding never builds it; `cost_terms.rs`). What both simulations ask first of a
/// step. Arguments that name no object are left to the simulation (`unknown-object`).
pub(super) fn step_action(
    model: &Model,
    costs: &CostTerms,
    i: usize,
    step: &PlanStep,
) -> Result<usize, Box<StepFailure>> {
    let fail = |kind: &str, path: Option<String>, message: String| StepFailure {
        step: i + 1,
        text: step.to_string(),
        kind: kind.to_string(),
        literal: None,
        path,
        message,
    };
    let Some(ai) = action_named(model, &step.action) else {
        let names: Vec<&str> = model.actions.iter().map(|a| a.name.as_str()).collect();
        return Err(Box::new(fail(
            "unknown-action",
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
            "wrong-arity",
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
                "undefined-cost",
                Some(model.action_pointer(ai, "cost")),
                undefined_cost_message(model, ai, &u),
            )));
        }
    }
    Ok(ai)
}

/// "its cost road_length(a, c) has no value in the initial state (written road_length(from, to))".
fn undefined_cost_message(model: &Model, ai: usize, u: &Undefined) -> String {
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
    pub stopped: Option<super::Status>,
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
            super::steps(self.steps_applied)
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
    pub fn accept(&mut self, planner: &str, stated: Option<StatedCost>) -> Result<(), String> {
        self.check_stated_cost(stated);
        if self.valid {
            return Ok(());
        }
        let who = if planner == "fast-downward" {
            "Fast Downward"
        } else {
            "the built-in planner"
        };
        Err(match (self.cost_mismatch, self.stated_cost, self.cost) {
            (true, Some(s), Some(c)) => format!(
                "{who}'s plan file states cost {} (sas_plan line {}) but the plan costs {c} on \
                 the model, so it does not count as solved: {}",
                s.value,
                s.line,
                self.summary()
            ),
            _ => format!(
                "{who} returned a plan that does not solve the task: {}",
                self.summary()
            ),
        })
    }
}

/// Why a plan's cost cannot be computed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, Serialize)]
#[error("step {step} {text}: {message}")]
pub struct CostError {
    /// 1-based step number.
    pub step: usize,
    pub text: String,
    /// undefined-cost, unknown-action, wrong-arity or overflow.
    pub kind: String,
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
        let err = |kind: &str, message: String| CostError {
            step: i + 1,
            text: step.to_string(),
            kind: kind.to_string(),
            message,
        };
        let Some(ai) = action_named(model, &step.action) else {
            return Err(err(
                "unknown-action",
                format!("the domain has no action '{}'", step.action),
            ));
        };
        let action = &model.actions[ai];
        if step.args.len() != action.params.len() {
            return Err(err(
                "wrong-arity",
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
        let cost = costs
            .cost(ai, &binding)
            .map_err(|u| err("undefined-cost", undefined_cost_message(model, ai, &u)))?;
        total = total.checked_add(cost).ok_or_else(|| {
            err(
                "overflow",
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
    match validate_guarded(model, plan, &mut guard, true) {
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
    match validate_guarded(model, plan, &mut guard, true) {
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
    validate_guarded(model, plan, &mut guard, false).map_err(stopped_validating)
}

/// The outcome of a run whose plan validation a limit stopped: "… while validating the plan".
pub(crate) fn stopped_validating(stop: StopReason) -> Outcome {
    match stop.into_outcome() {
        Outcome::TimeLimit(m) => Outcome::TimeLimit(format!("{m} while validating the plan")),
        Outcome::MemoryLimit(m) => Outcome::MemoryLimit(format!("{m} while validating the plan")),
        o => o,
    }
}

/// [`validate`] under the guard's time, memory (of the state trace, when kept) and cancel limits; once every
/// step applies, the plan's cost is computed (a step whose cost is undefined fails the plan).
pub(crate) fn validate_guarded(
    model: &Model,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    validate_guarded_on(model, None, plan, guard, keep_trace)
}

/// [`validate_guarded`] over `task` when it is the model's STRIPS task (`Task::compile`, which the
/// built-in planner also searches: compiled once, not twice); otherwise the model is compiled here.
pub(crate) fn validate_guarded_on(
    model: &Model,
    task: Option<&Task>,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut v = if super::beyond::unsupported_features(model).is_empty() {
        simulate(
            model,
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

/// The STRIPS simulation of [`validate_guarded`].
fn simulate(
    model: &Model,
    compiled: Option<&Task>,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut v = Validation::default();
    let own;
    let task = match compiled {
        Some(t) => t,
        None => match Task::compile(model, guard) {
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
        let ai = match step_action(model, &task.costs, i, step) {
            Ok(ai) => ai,
            Err(f) => {
                v.failure = Some(*f);
                return Ok(v);
            }
        };
        let action = &model.actions[ai];
        let la = &task.actions[ai];
        let apath = || Some(model.action_pointer(ai, "signature"));
        let mut binding = Vec::with_capacity(step.args.len());
        for (arg, p) in step.args.iter().zip(&action.params) {
            let Some(o) = object(arg) else {
                v.failure = Some(fail(
                    "unknown-object",
                    None,
                    apath(),
                    format!("'{arg}' is not an object of the problem nor a constant"),
                ));
                return Ok(v);
            };
            if !task.fits(task.type_of(o), &p.types) {
                v.failure = Some(fail(
                    "wrong-type",
                    None,
                    apath(),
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
            v.failure = Some(fail(
                "precondition-false",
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

#[cfg(test)]
mod tests {
    use super::*;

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
