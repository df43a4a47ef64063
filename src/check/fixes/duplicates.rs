//! Fixes for copies and clashes: the later copy removed (the uses stay with the kept one, which has
//! the same name), or renamed when it is a different thing under a taken name.

use super::ctx::removals;
use super::entries::{Entry, Place};
use super::Ctx;
use crate::diagnostic::{Applicability, Fix};
use crate::model::Literal;
use crate::patch::Op;

use Applicability::{Machine, Maybe};

/// Removes the entry at the finding.
pub(super) fn remove_entry(_ctx: &Ctx, e: &Entry, what: &str) -> Vec<Fix> {
    vec![Fix::new(
        format!("Remove {what} at {}", e.pointer),
        Machine,
        vec![Op::remove(e.pointer.clone())],
    )]
}

pub(super) fn duplicated_predicate(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Place::Predicate(i) = e.place else {
        return Vec::new();
    };
    let m = ctx.m;
    let p = &m.predicates[i];
    let Some(first) = m.predicates.iter().position(|q| q.name == p.name) else {
        return Vec::new();
    };
    let identical = m.predicates[first] == *p;
    let mut out = vec![Fix::new(
        format!(
            "Remove the second declaration '{p}' (keep '{}')",
            m.predicates[first]
        ),
        if identical { Machine } else { Maybe },
        vec![Op::remove(e.pointer.clone())],
    )];
    if !identical {
        // The uses the later declaration fits and the first does not are meant for it: a new name.
        let to = ctx.fresh(&p.name);
        let fits_later = |a: Option<usize>, l: &Literal| {
            l.predicate == p.name
                && ctx.fits(a, &l.args, p)
                && !ctx.fits(a, &l.args, &m.predicates[first])
        };
        let mut copy = m.clone();
        copy.predicates[i].name = to.clone();
        for (ai, a) in copy.actions.iter_mut().enumerate() {
            for l in a.preconditions.iter_mut().chain(&mut a.effects) {
                if fits_later(Some(ai), l) {
                    l.predicate = to.clone();
                }
            }
        }
        for l in copy.problem.init.iter_mut().chain(&mut copy.problem.goal) {
            if fits_later(None, l) {
                l.predicate = to.clone();
            }
        }
        if let Some(ops) = super::entries::replacements(m, &copy) {
            out.push(Fix::new(
                format!(
                    "Rename the second '{}' to '{to}' and the uses that fit it",
                    p.name
                ),
                Maybe,
                ops,
            ));
        }
    }
    out
}

pub(super) fn duplicated_action(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Place::Signature(ai) = e.place else {
        return Vec::new();
    };
    let m = ctx.m;
    let a = &m.actions[ai];
    let Some(first) = m.actions.iter().position(|b| b.name == a.name) else {
        return Vec::new();
    };
    let b = &m.actions[first];
    let identical = b.params == a.params
        && b.preconditions == a.preconditions
        && b.effects == a.effects
        && b.precondition_formulas == a.precondition_formulas
        && b.compound_effects == a.compound_effects
        && b.cost == a.cost;
    let to = ctx.fresh(&a.name);
    let mut out = vec![Fix::new(
        format!("Remove the second action '{}'", a.signature()),
        if identical { Machine } else { Maybe },
        vec![Op::remove(m.pointer("/actions", ai))],
    )];
    if !identical {
        out.extend(ctx.edit(
            format!("Rename the second action '{}' to '{to}'", a.name),
            Maybe,
            |m| m.actions[ai].name = to.clone(),
        ));
    }
    out
}

pub(super) fn duplicated_parameter(ctx: &Ctx, e: &Entry, param: Option<&str>) -> Vec<Fix> {
    let (Place::Signature(ai), Some(param)) = (e.place, param) else {
        return Vec::new();
    };
    let a = &ctx.m.actions[ai];
    let at: Vec<usize> = (0..a.params.len())
        .filter(|&k| a.params[k].name == param)
        .collect();
    let [first, second, ..] = at[..] else {
        return Vec::new();
    };
    let same = a.params[first] == a.params[second];
    let mut b = a.clone();
    b.params.remove(second);
    let mut out = vec![Fix::new(
        format!("Remove the second parameter '{}'", a.params[second]),
        if same { Machine } else { Maybe },
        vec![Op::replace(e.pointer.clone(), b.signature())],
    )];
    let to = ctx.fresh(param);
    let mut c = a.clone();
    c.params[second].name = to.clone();
    out.push(Fix::new(
        format!("Rename the second parameter '{param}' to '{to}'"),
        Maybe,
        vec![Op::replace(e.pointer.clone(), c.signature())],
    ));
    out
}

/// object-multiple-types, case-clash: the later declaration removed, or renamed.
pub(super) fn clashing_declaration(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let pointer = match e.place {
        Place::Signature(ai) => ctx.m.pointer("/actions", ai),
        Place::Type(_)
        | Place::Constant(_)
        | Place::Object(_)
        | Place::Predicate(_)
        | Place::Function(_) => e.pointer.clone(),
        _ => return Vec::new(),
    };
    vec![Fix::new(
        format!("Remove the later declaration at {pointer}"),
        Maybe,
        removals(vec![pointer]),
    )]
}

/// name-clash: an object redeclaring a constant (remove it: the constant is meant), or a parameter
/// named like a constant (rename the parameter in the action).
pub(super) fn name_clash(ctx: &Ctx, e: &Entry, name: Option<&str>) -> Vec<Fix> {
    match (e.place, name) {
        (Place::Object(_), _) => vec![Fix::new(
            "Remove the object; the constant of that name is meant".to_string(),
            Maybe,
            vec![Op::remove(e.pointer.clone())],
        )],
        (Place::Signature(_), Some(param)) => {
            // Every action with a parameter of that name has the clash: one rename for all.
            let to = ctx.fresh(param);
            ctx.edit(
                format!("Rename the parameter '{param}' to '{to}' in every action that has it"),
                Machine,
                |m| {
                    for a in m
                        .actions
                        .iter_mut()
                        .filter(|a| a.params.iter().any(|p| p.name == param))
                    {
                        for p in a.params.iter_mut().filter(|p| p.name == param) {
                            p.name = to.clone();
                        }
                        for x in a
                            .preconditions
                            .iter_mut()
                            .chain(&mut a.effects)
                            .flat_map(|l| &mut l.args)
                        {
                            if x == param {
                                *x = to.clone();
                            }
                        }
                    }
                },
            )
            .into_iter()
            .collect()
        }
        _ => Vec::new(),
    }
}
