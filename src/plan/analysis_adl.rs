//! The paper's reachability analysis (step 4) on a model beyond STRIPS: run on the normalised task
//! (`Task::compile_for_search`: one variant per disjunct of a precondition, conditional effects kept,
//! a goal formula as a hidden goal action), with the delete relaxation of [`super::relaxed`], and
//! reported in the model's own terms — an action schema is unreachable when none of its variants
//! is, a goal formula is the goal (never the hidden action), each finding points at the entry of the
//! model that holds it. Derived predicates count as produced when a rule's body is reachable: each
//! rule is compiled as a relaxed action of its own (body as precondition, head as effect), so the
//! analysis needs no grounded axioms.

use super::analysis::{invalid_model, plan_findings, Analysis, Verdict};
use super::analysis_adl_reasons::{Explain, Producer};
use super::ground::Grounded;
use super::relaxed::{self, Eval};
use super::task::NotCompiled;
use super::task::Task;
use super::validate::Validation;
use super::{Guard, Plan, StopReason};
use crate::model::formula::Effect;
use crate::model::{Action, Literal, Model};
use std::collections::HashMap;
use std::time::Instant;

/// Where a variant of the normalised task comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Origin {
    /// A variant of the model's action `i`.
    Action(usize),
    /// The relaxed action of derived rule `k` (`Model::derived[k]`).
    Rule(usize),
    /// The hidden goal action.
    Goal,
}

/// The name of derived rule `k`'s relaxed action (never shown: messages go through
/// [`public_message`]).
fn rule_name(k: usize) -> String {
    format!("__rule {k}")
}

/// Whether the task the built-in planner's search compiled for `model` is the one the analysis
/// would compile: no derived predicates (their rules become actions here) and distinct action
/// names (variants are mapped back to their action by name).
pub(crate) fn search_task_fits(model: &Model) -> bool {
    model.derived.is_empty() && distinct_names(model)
}

fn distinct_names(model: &Model) -> bool {
    let mut seen = std::collections::HashSet::new();
    model.actions.iter().all(|a| seen.insert(a.name.as_str()))
}

/// The model the analysis compiles: action names made distinct, and each derived rule an action
/// whose precondition is its body and whose effect is its head (negation in a body then holds, as
/// negated conditions do in the relaxation).
fn relaxed_model(model: &Model) -> Model {
    let mut m = model.clone();
    if !distinct_names(model) {
        for i in 0..m.actions.len() {
            if m.actions[..i].iter().any(|a| a.name == m.actions[i].name) {
                m.actions[i].name = format!("{} (action {})", m.actions[i].name, i + 1);
            }
        }
    }
    for (k, d) in std::mem::take(&mut m.derived).into_iter().enumerate() {
        let names: Vec<&str> = d.params.iter().map(|p| p.name.as_str()).collect();
        m.actions.push(Action {
            name: rule_name(k),
            params: d.params.clone(),
            effects: vec![Literal::pos(d.name.clone(), &names)],
            precondition_formulas: vec![d.formula],
            ..Action::default()
        });
    }
    m
}

/// A message of the compiler or the grounding with the hidden names put in the user's terms.
pub(crate) fn public_message(model: &Model, msg: &str) -> String {
    let mut s = msg.to_string();
    for (k, d) in model.derived.iter().enumerate().rev() {
        s = s.replace(
            &format!("action '{}'", rule_name(k)),
            &format!("the rule of derived predicate '{}'", d.name),
        );
    }
    s.replace(
        "goal formula is not reachable even when delete effects are ignored",
        "the goal is not reachable even when delete effects are ignored",
    )
    .replace("'__goal'", "the goal")
}

/// Compiles the analysis's task for `model` (see [`relaxed_model`]).
pub(crate) fn compile(model: &Model, guard: &Guard) -> Result<Task, NotCompiled> {
    if let Some(why) = super::expansion::refusal(model) {
        return Err(NotCompiled::Refused(format!(
            "the reachability analysis cannot normalise this model: {why}"
        )));
    }
    Task::compile_for_analysis(&relaxed_model(model), guard).map_err(|e| match e {
        NotCompiled::Refused(e) => NotCompiled::Refused(super::task::said_of_the_analysis(
            &public_message(model, &e),
        )),
        stopped => stopped,
    })
}

/// The origin of each action of `task`, compiled from `model` by [`compile`] (or by
/// `Task::compile_for_search` when [`search_task_fits`]); `None` when they do not line up.
pub(crate) fn origins(model: &Model, task: &Task) -> Option<Vec<Origin>> {
    let m = relaxed_model(model);
    let n = model.actions.len();
    let mut cur = 0;
    let mut out = Vec::with_capacity(task.actions.len());
    for a in &task.actions {
        if a.aux {
            out.push(Origin::Goal);
            continue;
        }
        cur += m.actions[cur..].iter().position(|x| x.name == a.name)?;
        out.push(if cur < n {
            Origin::Action(cur)
        } else {
            Origin::Rule(cur - n)
        });
    }
    Some(out)
}

/// The whole analysis of a model beyond STRIPS without limits (for [`super::analyze`]).
pub(crate) fn analyze_unlimited(
    model: &Model,
    plan: Option<(&Plan, &Validation)>,
    started: Instant,
) -> Analysis {
    let limits = super::Limits::default();
    let mut guard = Guard::new(&limits, started);
    let task = match compile(model, &guard) {
        Ok(t) => t,
        Err(NotCompiled::Refused(e)) => return invalid_model(&e, started),
        Err(NotCompiled::Stopped(stop)) => return invalid_model(&stop.message(), started),
    };
    super::ground::ground(&task, &mut guard)
        .and_then(|g| analyze_adl(model, &task, &g, plan, &mut guard, started))
        .unwrap_or_else(|stop| invalid_model(&public_message(model, &stop.message()), started))
}

/// The analysis over the grounding `g` of `task` (compiled by [`compile`], or the search's task when
/// [`search_task_fits`]), with the plan and its validation when there is one.
pub(crate) fn analyze_adl(
    model: &Model,
    task: &Task,
    g: &Grounded,
    plan: Option<(&Plan, &Validation)>,
    guard: &mut Guard,
    started: Instant,
) -> Result<Analysis, StopReason> {
    let Some(origin) = origins(model, task) else {
        return Ok(invalid_model(
            "the normalised task does not match the model's actions",
            started,
        ));
    };
    let reach = relaxed::reach(task, g, guard)?;
    let n = model.actions.len();
    let mut action_on = vec![false; n];
    let mut rule_on = vec![false; model.derived.len()];
    let mut goal_on = false;
    let mut bindings: Vec<Vec<&[u32]>> = vec![Vec::new(); n];
    let mut ground_actions = 0;
    for oi in 0..g.ops.len() {
        if !reach.op[oi] {
            continue;
        }
        let (ai, args) = reach.op_binding(oi);
        match origin[ai] {
            Origin::Action(i) => {
                action_on[i] = true;
                bindings[i].push(args);
                ground_actions += 1;
            }
            Origin::Rule(k) => rule_on[k] = true,
            Origin::Goal => goal_on = true,
        }
    }
    for b in &mut bindings {
        b.sort_unstable();
        b.dedup();
    }
    let mut cost_undefined = vec![false; n];
    for (ai, &dropped) in g.undefined_cost.iter().enumerate() {
        if let (true, Some(Origin::Action(i))) = (dropped > 0, origin.get(ai)) {
            cost_undefined[*i] = true;
        }
    }
    let mut out = invalid_model("", started);
    out.reachable_facts = reach.fact.iter().filter(|&&f| f).count();
    out.reachable_ground_actions = ground_actions;
    let mut x = Explain {
        model,
        ev: Eval::new(&reach),
        producers: producers(model),
        action_on,
        cost_undefined,
        rule_on,
        guard,
    };
    x.dead_effects(&bindings, &mut out)?;
    x.unreachable_actions(&mut out)?;
    let goal_reached = if model.problem.goal_formulas.is_empty() {
        x.literal_goals_hold()?
    } else {
        goal_on
    };
    if !goal_reached {
        x.goal_findings(&mut out)?;
    }
    predicate_findings(model, &x.producers, &mut out);
    match plan {
        _ if !out.unreachable_goals.is_empty() => out.verdict = Verdict::GoalUnreachable,
        None => out.verdict = Verdict::RelaxedReachable,
        Some((plan, v)) => plan_findings(model, plan, v, &mut out),
    }
    out.verdict_text = out.verdict.text().to_string();
    out.seconds = started.elapsed().as_secs_f64();
    Ok(out)
}

/// What produces each predicate: effect literals of actions (inside `when` or not) and derived
/// rules, by predicate name.
fn producers(model: &Model) -> HashMap<String, Vec<Producer>> {
    fn effect(e: &Effect, i: usize, when: bool, out: &mut HashMap<String, Vec<Producer>>) {
        match e {
            Effect::Lit(l) => {
                if !l.negated {
                    let p = Producer::Action {
                        index: i,
                        conditional: when,
                    };
                    let v = out.entry(l.predicate.clone()).or_default();
                    if !v.contains(&p) {
                        v.push(p);
                    }
                }
            }
            Effect::And(v) => v.iter().for_each(|x| effect(x, i, when, out)),
            Effect::Forall(_, x) => effect(x, i, when, out),
            Effect::When(_, x) => effect(x, i, true, out),
        }
    }
    let mut out: HashMap<String, Vec<Producer>> = HashMap::new();
    for (i, a) in model.actions.iter().enumerate() {
        for l in a.effects.iter().filter(|l| !l.negated) {
            effect(&Effect::Lit(l.clone()), i, false, &mut out);
        }
        for e in &model.actions[i].compound_effects {
            effect(e, i, false, &mut out);
        }
    }
    for (k, d) in model.derived.iter().enumerate() {
        out.entry(d.name.clone())
            .or_default()
            .push(Producer::Rule(k));
    }
    out
}

/// Never produced and never required predicates, read from the model itself: a predicate is
/// required by a precondition, a goal, a `when` condition or a derived rule's body.
fn predicate_findings(
    model: &Model,
    producers: &HashMap<String, Vec<Producer>>,
    out: &mut Analysis,
) {
    let mut required: HashMap<String, String> = HashMap::new();
    let mut need = |p: &str, path: String| {
        required.entry(p.to_string()).or_insert(path);
    };
    for (i, a) in model.actions.iter().enumerate() {
        for (j, l) in a.preconditions.iter().enumerate() {
            need(&l.predicate, model.literal_pointer(i, "preconditions", j));
        }
        let list = model.action_pointer(i, "preconditions");
        for (j, f) in a.precondition_formulas.iter().enumerate() {
            let path = model.adl_pointer(&list, a.preconditions.len(), j);
            f.walk(&mut Vec::new(), &mut |l, _| {
                need(&l.predicate, path.clone())
            });
        }
        let list = model.action_pointer(i, "effects");
        for (j, e) in a.compound_effects.iter().enumerate() {
            let path = model.adl_pointer(&list, a.effects.len(), j);
            e.walk(&mut Vec::new(), &mut |l, is_effect, _| {
                if !is_effect {
                    need(&l.predicate, path.clone());
                }
            });
        }
    }
    for (k, d) in model.derived.iter().enumerate() {
        let path = format!("{}/formula", model.pointer("/derived", k));
        d.formula.walk(&mut Vec::new(), &mut |l, _| {
            need(&l.predicate, path.clone())
        });
    }
    for (j, l) in model.problem.goal.iter().enumerate() {
        need(&l.predicate, model.pointer("/problem/goal", j));
    }
    for (j, f) in model.problem.goal_formulas.iter().enumerate() {
        let path = model.adl_pointer("/problem/goal", model.problem.goal.len(), j);
        f.walk(&mut Vec::new(), &mut |l, _| {
            need(&l.predicate, path.clone())
        });
    }
    let in_init = |p: &str| {
        model
            .problem
            .init
            .iter()
            .any(|l| !l.negated && l.predicate == p)
    };
    let mut names: Vec<&str> = model.predicates.iter().map(|p| p.name.as_str()).collect();
    for p in required.keys() {
        if !names.contains(&p.as_str()) && p != crate::model::EQUALITY {
            names.push(p);
        }
    }
    for name in names {
        let path = model
            .predicates
            .iter()
            .position(|d| d.name == name)
            .map(|i| model.pointer("/predicates", i))
            .or_else(|| required.get(name).cloned())
            .unwrap_or_default();
        let produced = producers.get(name).is_some_and(|v| !v.is_empty());
        if !produced && !in_init(name) {
            let d = super::analysis::never_produced(name, path, required.contains_key(name), true);
            out.diagnostics.push(d);
            out.never_produced.push(name.to_string());
        } else if produced && !required.contains_key(name) {
            let d = super::analysis::never_required(name, path, true);
            out.diagnostics.push(d);
            out.never_required.push(name.to_string());
        }
    }
}
