//! The paper's reachability analysis (step 4) on a model beyond STRIPS: run on the normalised task
//! (`compile` for the analysis: one variant per disjunct of a precondition, conditional effects kept,
//! a goal formula as a hidden goal action), with the delete relaxation of [`super::relaxed`], and
//! reported in the model's own terms — an action schema is unreachable when none of its variants
//! is, a goal formula is the goal (never the hidden action), each finding points at the entry of the
//! model that holds it. Derived predicates count as produced when a rule's body is reachable: each
//! rule is compiled as a relaxed action of its own (body as precondition, head as effect), so the
//! analysis needs no grounded axioms.

use super::analysis_adl_reasons::{Explain, Producer};
use super::analysis_report::Analysis;
use super::findings::{conclude, invalid_model, Validated};
use super::grounded::Grounded;
use super::guard::Guard;
use super::outcome::StopReason;
use super::relaxed::{self, Eval};
use super::relaxed_model::relaxed_model;
use super::task::Task;
use crate::model::formula::Effect;
use crate::model::Model;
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

/// The origin of each action of `task`, compiled from `model` for the analysis (or for the search
/// when [`super::relaxed_model::search_task_fits`]); `None` when they do not line up.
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

/// The analysis over the grounding `g` of `task` (compiled for the analysis, or the search's task
/// when [`super::relaxed_model::search_task_fits`]), with the plan and its validation when there is one.
pub(crate) fn analyze_adl(
    model: &Model,
    task: &Task,
    g: &Grounded,
    plan: Validated,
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
    conclude(model, plan, &mut out, started);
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
            let d = super::findings::never_produced(name, path, required.contains_key(name), true);
            out.diagnostics.push(d);
            out.never_produced.push(name.to_string());
        } else if produced && !required.contains_key(name) {
            let d = super::findings::never_required(name, path, true);
            out.diagnostics.push(d);
            out.never_required.push(name.to_string());
        }
    }
}
