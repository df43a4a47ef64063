//! Fixes for the initial state, the goal and unused declarations: what to remove, the effect an
//! unreachable goal needs, the value a cost term lacks.

use super::ctx::removals;
use super::entries::Entry;
use super::nearest::nearest;
use super::Ctx;
use crate::diagnostic::{Applicability, Fix};
use crate::model::{Literal, Param};
use crate::patch::Op;

use Applicability::{Machine, Maybe};

pub(super) fn negative_init(_ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    vec![Fix::new(
        "Remove the negated fact from the initial state".to_string(),
        Machine,
        vec![Op::remove(e.pointer.clone())],
    )]
}

pub(super) fn goal_true_in_init(_ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    vec![Fix::new(
        "Remove the goal that already holds".to_string(),
        Maybe,
        vec![Op::remove(e.pointer.clone())],
    )]
}

pub(super) fn empty_goal() -> Vec<Fix> {
    vec![Fix::new(
        "Add a goal".to_string(),
        Applicability::Placeholder,
        vec![Op::add("/problem/goal/-", "GOAL(OBJECTS)")
            .placeholder("a literal that must hold once the task is done")],
    )]
}

/// unusable-init-predicate: the facts of a predicate no precondition reads, removed.
pub(super) fn unusable_init(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((None, lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let m = ctx.m;
    let facts: Vec<String> = (0..m.problem.init.len())
        .filter(|&i| m.problem.init[i].predicate == lit.predicate)
        .map(|i| m.pointer("/problem/init", i))
        .collect();
    let n = facts.len();
    // Used nowhere else, the declaration goes with its facts (else it would be unused).
    let elsewhere = m.problem.goal.iter().any(|l| l.predicate == lit.predicate)
        || ctx
            .ix
            .usage
            .get(lit.predicate.as_str())
            .is_some_and(|u| u.first_action.is_some())
        || !m.derived.is_empty()
        || !m.problem.goal_formulas.is_empty();
    let decl = m.predicates.iter().position(|p| p.name == lit.predicate);
    let mut pointers = facts.clone();
    let mut out = Vec::new();
    if let (false, Some(d)) = (elsewhere, decl) {
        pointers.push(m.pointer("/predicates", d));
        out.push(Fix::new(
            format!(
                "Remove the predicate '{}' and its {n} initial fact(s)",
                lit.predicate
            ),
            Maybe,
            removals(pointers),
        ));
    }
    out.push(Fix::new(
        format!("Remove the {n} initial fact(s) of '{}'", lit.predicate),
        Maybe,
        removals(facts),
    ));
    out
}

pub(super) fn unused_predicate(_ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    vec![Fix::new(
        "Remove the unused predicate".to_string(),
        Maybe,
        vec![Op::remove(e.pointer.clone())],
    )]
}

pub(super) fn equality_effect(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((Some(ai), lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let pre = ctx.m.action_pointer(ai, "preconditions");
    vec![
        Fix::new(
            format!("Move '{lit}' to the preconditions"),
            Maybe,
            vec![Op::move_to(e.pointer.clone(), format!("{pre}/-"))],
        ),
        Fix::new(
            format!("Remove the effect '{lit}'"),
            Maybe,
            vec![Op::remove(e.pointer.clone())],
        ),
    ]
}

/// unreachable-goal-predicate: the predicate meant (near in name, produced with that polarity and
/// fitting the arguments), or the effect an action would need to reach it.
pub(super) fn unreachable_goal(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((None, lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let m = ctx.m;
    let produced = |name: &str| {
        m.actions.iter().any(|a| {
            a.effects
                .iter()
                .any(|l| l.predicate == name && l.negated == lit.negated)
        })
    };
    let mut out = Vec::new();
    let near = nearest(
        &lit.predicate,
        m.predicates.iter().map(|p| p.name.as_str()),
        6,
    );
    for name in near.into_iter().filter(|n| produced(n)) {
        if m.predicate(name)
            .is_some_and(|d| ctx.fits(None, &lit.args, d))
        {
            let l = Literal {
                predicate: name.to_string(),
                ..lit.clone()
            };
            out.push(ctx.replace_literal(e, &l, format!("Use '{name}' in the goal"), Maybe));
        }
    }
    if let Some(decl) = m.predicate(&lit.predicate) {
        for (ai, a) in m.actions.iter().enumerate() {
            if let Some(args) = params_for(ctx, &a.params, &decl.params) {
                let l = Literal {
                    negated: lit.negated,
                    predicate: decl.name.clone(),
                    args,
                };
                out.push(Fix::new(
                    format!("Add the effect '{l}' to action '{}'", a.name),
                    Maybe,
                    vec![Op::add(
                        format!("{}/-", m.action_pointer(ai, "effects")),
                        l.to_string(),
                    )],
                ));
                if out.len() >= 3 {
                    break;
                }
            }
        }
    }
    out
}

/// Distinct parameters of an action for each slot, in order (the first that fits each).
fn params_for(ctx: &Ctx, params: &[Param], slots: &[Param]) -> Option<Vec<String>> {
    let mut used: Vec<String> = Vec::new();
    for s in slots {
        let p = params.iter().find(|p| {
            !used.contains(&p.name)
                && !p.types.is_empty()
                && (s.types.is_empty() || ctx.ix.types.fits(&p.types, &s.types))
        })?;
        used.push(p.name.clone());
    }
    Some(used)
}

/// missing-function-value: the value the message names, added with a placeholder number.
pub(super) fn missing_function_value(_ctx: &Ctx, _e: &Entry, q: &[&str]) -> Vec<Fix> {
    let Some(example) = q.get(2).filter(|x| x.contains('(')) else {
        return Vec::new();
    };
    vec![Fix::new(
        format!("Give '{example}' a value in the initial state"),
        Applicability::Placeholder,
        vec![Op::add("/problem/init/-", format!("{example} = 1"))
            .placeholder(format!("the value of '{example}'"))],
    )]
}
