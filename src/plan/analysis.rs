//! The paper's reachability analysis (step 4): which action schemas and goal literals are unreachable
//! even when delete effects are ignored, and why (a precondition predicate nobody produces, present in
//! the initial state only with objects of other types, ...); predicates never produced or never
//! required; with a plan, the actions it does not involve. Every finding is also a `Diagnostic`
//! phrased for an LLM, with a JSON pointer into the model. A model beyond STRIPS is analysed by
//! [`super::analysis_adl`] into the same [`Analysis`].

use super::analysis_adl::analyze_adl;
use super::compile::{compile, Purpose};
use super::findings::{
    conclude, invalid_model, never_produced, never_required, no_objects_reason, suggestion,
    undefined_cost_reason, unreachable_action, Validated,
};
use super::ground;
use super::grounded::Grounded;
use super::guard::Guard;
use super::limits::Limits;
use super::outcome::StopReason;
use super::plan_text::Plan;
use super::task::{Atom, LAction, Task, Term};
use super::validate::validate_on;
use crate::diagnostic::{Code, Diagnostic};
use crate::model::{Features, Model};
use std::collections::BTreeSet;
use std::time::Instant;

pub use super::analysis_report::{
    Analysis, DeadEffect, GoalFinding, Reason, ReasonKind, UnreachableAction, Verdict,
};

struct Ctx<'a> {
    model: &'a Model,
    task: &'a Task,
    g: &'a Grounded,
    /// For each predicate, the actions adding it.
    producers: Vec<Vec<usize>>,
}

impl Ctx<'_> {
    fn pattern_text(&self, atom: &Atom, ai: usize) -> String {
        let action = &self.model.actions[ai];
        let parts: Vec<String> = atom
            .args
            .iter()
            .map(|t| match *t {
                Term::Param(p) => {
                    let ty = &action.params[p].types;
                    if ty.is_empty() {
                        crate::model::OBJECT.to_string()
                    } else {
                        ty.join("|")
                    }
                }
                Term::Obj(o) => self.task.objects[o as usize].clone(),
            })
            .collect();
        format!(
            "{}({})",
            self.task.predicates[atom.pred as usize],
            parts.join(", ")
        )
    }

    /// Whether the ground fact `[pred, args..]` fits the atom's constants and parameter types.
    fn fits(&self, a: &LAction, atom: &Atom, fact: &[u32]) -> bool {
        fact[0] == atom.pred
            && fact.len() == atom.args.len() + 1
            && atom.args.iter().zip(&fact[1..]).all(|(t, &o)| match *t {
                Term::Obj(c) => c == o,
                Term::Param(p) => a.candidates[p].binary_search(&o).is_ok(),
            })
    }

    fn init_facts(&self, pred: u32) -> impl Iterator<Item = &Vec<u32>> {
        self.task
            .init
            .iter()
            .filter(move |(p, _)| *p == pred)
            .map(|(_, a)| a)
    }

    fn action_reasons(&self, ai: usize, guard: &mut Guard) -> Result<Vec<Reason>, StopReason> {
        let a = &self.task.actions[ai];
        let action = &self.model.actions[ai];
        let mut reasons = Vec::new();
        for (p, c) in a.candidates.iter().enumerate() {
            if c.is_empty() {
                reasons.push(no_objects_reason(self.model, ai, &action.params[p]));
            }
        }
        for atom in &a.pre {
            if let Some(stop) = guard.check_now() {
                return Err(stop);
            }
            let lit = action.preconditions[atom.src].to_string();
            let pred = self.task.predicates[atom.pred as usize].clone();
            let path = self.model.literal_pointer(ai, "preconditions", atom.src);
            let reason = |kind: ReasonKind, message: String| Reason {
                kind,
                path: path.clone(),
                precondition: Some(lit.clone()),
                predicate: Some(pred.clone()),
                message,
            };
            let producers = &self.producers[atom.pred as usize];
            let init: Vec<&Vec<u32>> = self.init_facts(atom.pred).collect();
            let init_fits = init.iter().any(|args| {
                let mut f = vec![atom.pred];
                f.extend_from_slice(args);
                self.fits(a, atom, &f)
            });
            let expected = self.pattern_text(atom, ai);
            if producers.is_empty() && init.is_empty() {
                reasons.push(reason(ReasonKind::NeverProduced, format!(
                    "the precondition '{lit}' needs the predicate '{pred}', which no action produces (it is in no effect) and which is missing from the initial state"
                )));
            } else if producers.is_empty() && !init_fits {
                let found: BTreeSet<String> = init
                    .iter()
                    .map(|args| {
                        let t: Vec<&str> = args.iter().map(|&o| self.task.type_of(o)).collect();
                        format!("{pred}({})", t.join(", "))
                    })
                    .collect();
                let found: Vec<String> = found.into_iter().take(4).collect();
                reasons.push(reason(ReasonKind::WrongTypesInInit, format!(
                    "the precondition '{lit}' needs '{pred}' with objects as in {expected}; no action produces '{pred}' and the initial state has it only with objects of other types: {}",
                    found.join(", ")
                )));
            } else if !init_fits && producers.iter().all(|&p| self.g.instances[p] == 0) {
                let names: Vec<&str> = producers
                    .iter()
                    .map(|&p| self.task.actions[p].name.as_str())
                    .collect();
                reasons.push(reason(ReasonKind::ProducedOnlyByUnreachable, format!(
                    "the precondition '{lit}' needs '{pred}', which {} and only the unreachable action(s) {} produce",
                    if init.is_empty() { "is not in the initial state" } else { "the initial state has only with other objects or types" },
                    names.join(", ")
                )));
            } else if !self.any_fact_fits(a, atom, guard)? {
                reasons.push(reason(ReasonKind::NoMatchingFact, format!(
                    "the precondition '{lit}' needs a fact {expected}, but no reachable fact of '{pred}' has objects of these types"
                )));
            }
        }
        for e in &a.eq {
            let lit = action.preconditions[e.src].to_string();
            let contradiction = match (e.a, e.b) {
                (Term::Param(x), Term::Param(y)) if x == y => e.negated,
                (Term::Param(x), Term::Param(y)) => {
                    !e.negated
                        && !a.candidates[x]
                            .iter()
                            .any(|o| a.candidates[y].binary_search(o).is_ok())
                }
                (Term::Obj(x), Term::Obj(y)) => (x == y) == e.negated,
                (Term::Param(x), Term::Obj(o)) | (Term::Obj(o), Term::Param(x)) => {
                    !e.negated && a.candidates[x].binary_search(&o).is_err()
                }
            };
            if contradiction {
                reasons.push(Reason {
                    kind: ReasonKind::Contradiction,
                    path: self.model.literal_pointer(ai, "preconditions", e.src),
                    precondition: Some(lit.clone()),
                    predicate: None,
                    message: format!("the equality precondition '{lit}' can never be true"),
                });
            }
        }
        for n in &a.neg {
            if a.pre.iter().any(|p| p.pred == n.pred && p.args == n.args) {
                let lit = action.preconditions[n.src].to_string();
                reasons.push(Reason {
                    kind: ReasonKind::Contradiction,
                    path: self.model.literal_pointer(ai, "preconditions", n.src),
                    precondition: Some(lit.clone()),
                    predicate: Some(self.task.predicates[n.pred as usize].clone()),
                    message: format!(
                        "the preconditions require both '{lit}' and its opposite, which is impossible"
                    ),
                });
            }
        }
        if reasons.is_empty() && self.g.undefined_cost.get(ai).is_some_and(|&n| n > 0) {
            reasons.push(undefined_cost_reason(self.model, ai));
        }
        if reasons.is_empty() {
            reasons.push(Reason {
                kind: ReasonKind::NoJointBinding,
                path: self.model.action_pointer(ai, "preconditions"),
                precondition: None,
                predicate: None,
                message: "each precondition can hold on its own, but no reachable facts satisfy all of them together for the same arguments (check that the parameters are shared correctly and that negative or equality preconditions do not exclude every combination)".into(),
            });
        }
        Ok(reasons)
    }

    /// Whether some reachable fact fits the atom; the scan over every fact is guarded.
    fn any_fact_fits(
        &self,
        a: &LAction,
        atom: &Atom,
        guard: &mut Guard,
    ) -> Result<bool, StopReason> {
        for f in &self.g.facts {
            if let Some(stop) = guard.check() {
                return Err(stop);
            }
            if self.fits(a, atom, f) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    fn goal_reason(&self, gi: usize) -> Option<GoalFinding> {
        let gl = &self.task.goal[gi];
        let text = self.model.problem.goal[gl.src].to_string();
        let pred = self.task.predicates[gl.pred as usize].clone();
        let mut key = vec![gl.pred];
        key.extend_from_slice(&gl.args);
        let reached = self.g.fact_ids.contains_key(key.as_slice());
        let producers = &self.producers[gl.pred as usize];
        let reason = if gl.negated {
            let deleters = self
                .task
                .actions
                .iter()
                .any(|a| a.del.iter().any(|d| d.pred == gl.pred));
            if !reached || deleters {
                return None;
            }
            format!(
                "the goal '{text}' can never hold: the initial state contains {} and no action deletes '{pred}'",
                self.task.atom_text(gl.pred, &gl.args)
            )
        } else if reached {
            return None;
        } else if producers.is_empty() {
            format!("the goal predicate '{pred}' is not present in the effect of any action, and the initial state does not contain '{text}'")
        } else if producers.iter().all(|&p| self.g.instances[p] == 0) {
            let names: Vec<&str> = producers
                .iter()
                .map(|&p| self.task.actions[p].name.as_str())
                .collect();
            format!(
                "the goal '{text}' needs '{pred}', which only the unreachable action(s) {} produce",
                names.join(", ")
            )
        } else {
            let types: Vec<&str> = gl.args.iter().map(|&o| self.task.type_of(o)).collect();
            let fitting: Vec<&str> = producers
                .iter()
                .filter(|&&p| {
                    let a = &self.task.actions[p];
                    a.add.iter().any(|e| self.fits(a, e, &key))
                })
                .map(|&p| self.task.actions[p].name.as_str())
                .collect();
            if fitting.is_empty() {
                format!(
                    "no action has an effect '{pred}' that accepts objects of types ({}) as in '{text}'",
                    types.join(", ")
                )
            } else {
                format!(
                    "the actions that could produce '{text}' ({}) never become applicable with these objects",
                    fitting.join(", ")
                )
            }
        };
        Some(GoalFinding {
            goal: text,
            index: gl.src,
            path: self.model.pointer("/problem/goal", gl.src),
            predicate: pred,
            reason,
        })
    }
}

/// Runs the reachability analysis; with a plan, also validates it and reports unused actions.
///
/// Unlimited (no time, memory or cancel limit): for tests and small models. The front ends use
/// [`super::step4`], which plans and analyses over one bounded grounding.
pub fn analyze(model: &Model, plan: Option<&Plan>) -> Analysis {
    let started = Instant::now();
    let limits = Limits::default();
    let mut guard = Guard::new(&limits, started);
    let features = Features::of(model);
    let task = match compile(model, &features, Purpose::Analysis, &guard) {
        Ok(t) => t,
        Err(e) => return invalid_model(&e.message(), started),
    };
    let result = ground::ground(&task, &mut guard).and_then(|g| {
        let validation = match plan {
            Some(p) => Some((
                p,
                validate_on(model, &features, Some(&task), p, &mut guard, false)?,
            )),
            None => None,
        };
        let plan = validation.as_ref().map(|(p, v)| (*p, v));
        analyze_task(model, &features, &task, &g, plan, &mut guard, started)
    });
    // Without limits nothing stops the analysis; should something, say so rather than panic.
    result.unwrap_or_else(|stop| invalid_model(&stop.message(), started))
}

/// The analysis over the grounding `g` of `task` (compiled for the analysis, or the search's task
/// when it is the same): a STRIPS model's over its task, a model beyond STRIPS's in the model's own
/// terms (`analysis_adl`). With the plan and its validation when there is one; every loop that
/// can be long (per-action reasons, goal findings) is under the guard.
pub(crate) fn analyze_task(
    model: &Model,
    features: &Features,
    task: &Task,
    g: &Grounded,
    plan: Validated,
    guard: &mut Guard,
    started: Instant,
) -> Result<Analysis, StopReason> {
    if features.formulas {
        return analyze_adl(model, task, g, plan, guard, started);
    }
    let mut out = invalid_model("", started);
    out.reachable_facts = g.facts.len();
    out.reachable_ground_actions = g.bindings.len();
    let mut producers = vec![Vec::new(); task.predicates.len()];
    for (ai, a) in task.actions.iter().enumerate() {
        for e in &a.add {
            let l = &mut producers[e.pred as usize];
            if !l.contains(&ai) {
                l.push(ai);
            }
        }
    }
    let ctx = Ctx {
        model,
        task,
        g,
        producers,
    };
    let diags = &mut out.diagnostics;
    for (ai, action) in model.actions.iter().enumerate() {
        if g.instances[ai] > 0 {
            continue;
        }
        let reasons = ctx.action_reasons(ai, guard)?;
        let path = model.pointer("/actions", ai);
        let suggestion = suggestion(&reasons[0], &action.name, false);
        let (d, u) = unreachable_action(&action.name, ai, path, reasons, suggestion);
        diags.push(d);
        out.unreachable_actions.push(u);
    }
    for gi in 0..task.goal.len() {
        if let Some(stop) = guard.check_now() {
            return Err(stop);
        }
        if let Some(f) = ctx.goal_reason(gi) {
            diags.push(Diagnostic::new(
                Code::UnreachableGoal,
                f.path.clone(),
                format!("The goal '{}' is unreachable: {}.", f.goal, f.reason),
                format!(
                    "Either remove '{}' from the goal if it is not necessary, or add '{}' to the effect of an action that can be applied, or create a new action that has '{}' as an effect; check the initial state provides what that action needs.",
                    f.goal, f.predicate, f.predicate
                ),
            ));
            out.unreachable_goals.push(f);
        }
    }
    for &i in &task.false_goals {
        let goal = model.problem.goal[i].to_string();
        let path = model.pointer("/problem/goal", i);
        diags.push(Diagnostic::new(
            Code::UnreachableGoal,
            path.clone(),
            format!("The goal '{goal}' compares two objects and is always false."),
            "Remove this equality from the goal.",
        ));
        out.unreachable_goals.push(GoalFinding {
            goal,
            index: i,
            path,
            predicate: crate::model::EQUALITY.to_string(),
            reason: "the equality is false".into(),
        });
    }
    out.unreachable_goals.sort_by_key(|g| g.index);
    predicate_findings(model, &ctx, &mut out);
    conclude(model, plan, &mut out, started);
    Ok(out)
}

fn predicate_findings(model: &Model, ctx: &Ctx, out: &mut Analysis) {
    let task = ctx.task;
    let n = task.predicates.len();
    let mut required = vec![false; n];
    let mut first_use: Vec<Option<String>> = vec![None; n];
    for (ai, a) in task.actions.iter().enumerate() {
        for at in a.pre.iter().chain(&a.neg) {
            required[at.pred as usize] = true;
            first_use[at.pred as usize]
                .get_or_insert_with(|| model.literal_pointer(ai, "preconditions", at.src));
        }
    }
    for g in &task.goal {
        required[g.pred as usize] = true;
        first_use[g.pred as usize].get_or_insert_with(|| model.pointer("/problem/goal", g.src));
    }
    let mut in_init = vec![false; n];
    for (p, _) in &task.init {
        in_init[*p as usize] = true;
    }
    let decl_path = |p: usize| -> Option<String> {
        model
            .predicates
            .iter()
            .position(|d| d.name == task.predicates[p])
            .map(|i| model.pointer("/predicates", i))
    };
    for p in 0..n {
        let name = &task.predicates[p];
        let declared = decl_path(p);
        if declared.is_none() && !required[p] {
            continue;
        }
        let path = declared
            .or_else(|| first_use[p].clone())
            .unwrap_or_default();
        if ctx.producers[p].is_empty() && !in_init[p] {
            out.diagnostics
                .push(never_produced(name, path, required[p], false));
            out.never_produced.push(name.clone());
        } else if !ctx.producers[p].is_empty() && !required[p] {
            out.diagnostics.push(never_required(name, path, false));
            out.never_required.push(name.clone());
        }
    }
}
