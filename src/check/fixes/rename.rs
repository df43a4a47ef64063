//! A name changed everywhere it is used (one patch, one operation per entry that names it): types,
//! predicates, objects and constants, actions, an action's parameters; and the fixes for names
//! that cannot stay (named like a type, a keyword, not a PDDL name).

use super::entries::{Entry, Place};
use super::Ctx;
use crate::check::names::{is_reserved, is_valid_name};
use crate::diagnostic::{Applicability, Code, Fix};
use crate::model::{Literal, Model};

/// Renames the type `from` to `to`: declarations, parents and every typed place.
pub(crate) fn rename_type(m: &mut Model, from: &str, to: &str) {
    let set = |t: &mut String| {
        if t == from {
            *t = to.to_string();
        }
    };
    for t in &mut m.types {
        set(&mut t.name);
        if let Some(p) = &mut t.parent {
            set(p);
        }
    }
    for o in m.constants.iter_mut().chain(&mut m.problem.objects) {
        if let Some(t) = &mut o.ty {
            set(t);
        }
    }
    for p in m.predicates.iter_mut().flat_map(|p| &mut p.params) {
        p.types.iter_mut().for_each(set);
    }
    for p in m.actions.iter_mut().flat_map(|a| &mut a.params) {
        p.types.iter_mut().for_each(set);
    }
    m.formula_params_mut(&mut |q| q.types.iter_mut().for_each(set));
}

/// Renames the predicate `from` to `to`: declarations and every literal.
pub(crate) fn rename_predicate(m: &mut Model, from: &str, to: &str) {
    for p in m.predicates.iter_mut().filter(|p| p.name == from) {
        p.name = to.to_string();
    }
    let mut lit = |l: &mut Literal| {
        if l.predicate == from {
            l.predicate = to.to_string();
        }
    };
    for a in &mut m.actions {
        a.preconditions
            .iter_mut()
            .chain(&mut a.effects)
            .for_each(&mut lit);
    }
    m.problem
        .init
        .iter_mut()
        .chain(&mut m.problem.goal)
        .for_each(&mut lit);
    m.formula_literals_mut(true, &mut lit);
}

/// Renames the object or constant `from` to `to`: declarations and every argument naming it (in an
/// action only where no parameter has that name).
pub(crate) fn rename_object(m: &mut Model, from: &str, to: &str) {
    for o in m.constants.iter_mut().chain(&mut m.problem.objects) {
        if o.name == from {
            o.name = to.to_string();
        }
    }
    let arg = |x: &mut String| {
        if x == from {
            *x = to.to_string();
        }
    };
    let constant = m.constants.iter().any(|c| c.name == to);
    for a in m
        .actions
        .iter_mut()
        .filter(|a| a.params.iter().all(|p| p.name != from))
    {
        if constant {
            for l in a.preconditions.iter_mut().chain(&mut a.effects) {
                l.args.iter_mut().for_each(arg);
            }
        }
    }
    for l in m.problem.init.iter_mut().chain(&mut m.problem.goal) {
        l.args.iter_mut().for_each(arg);
    }
    m.formula_args_mut(constant, &mut |args| args.iter_mut().for_each(arg));
}

/// Renames parameter `from` of action `ai` in its signature and its plain literals.
fn rename_param(m: &mut Model, ai: usize, from: &str, to: &str) {
    rename_in_action(&mut m.actions[ai], from, to);
}

/// Renames the parameter `from` of an action in its signature, its plain literals and its cost
/// term (formulas that name it are left to the re-check, which then keeps the fix `maybe`).
pub(crate) fn rename_in_action(a: &mut crate::model::Action, from: &str, to: &str) {
    for p in a.params.iter_mut().filter(|p| p.name == from) {
        p.name = to.to_string();
    }
    rename_args_in_action(a, from, to);
}

/// Replaces the argument `from` by `to` in an action's plain literals and cost term.
pub(crate) fn rename_args_in_action(a: &mut crate::model::Action, from: &str, to: &str) {
    let cost = match &mut a.cost {
        Some(crate::model::Cost::Term { args, .. }) => Some(args),
        _ => None,
    };
    for x in a
        .preconditions
        .iter_mut()
        .chain(&mut a.effects)
        .flat_map(|l| &mut l.args)
        .chain(cost.into_iter().flatten())
    {
        if x == from {
            *x = to.to_string();
        }
    }
}

/// A valid PDDL name close to `name`: invalid characters become `_`, a leading non-letter is
/// dropped (`x` when nothing is left).
fn valid_form(name: &str) -> String {
    let s: String = name
        .trim_start_matches(|c: char| !c.is_ascii_alphabetic())
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "x".into()
    } else {
        s
    }
}

/// wrong-object-name, reserved-name, invalid-name: the declared name renamed everywhere to a free
/// one (the name with an index; for an invalid name, its valid form).
pub(super) fn bad_name(ctx: &Ctx, e: &Entry, code: Code) -> Vec<Fix> {
    let m = ctx.m;
    let (old, kind) = match e.place {
        Place::Type(i) => (m.types[i].name.clone(), "type"),
        Place::Constant(i) => (m.constants[i].name.clone(), "constant"),
        Place::Object(i) => (m.problem.objects[i].name.clone(), "object"),
        Place::Predicate(i) => (m.predicates[i].name.clone(), "predicate"),
        Place::Signature(ai) => {
            let a = &m.actions[ai];
            match a.params.iter().find(|p| !is_valid_name(&p.name)) {
                Some(p) if code == Code::InvalidName && is_valid_name(&a.name) => {
                    let to = valid_form(&p.name);
                    let title = format!("Rename the parameter '{}' to '{to}'", p.name);
                    let from = p.name.clone();
                    return ctx
                        .edit(title, Applicability::Machine, |m| {
                            rename_param(m, ai, &from, &to)
                        })
                        .into_iter()
                        .collect();
                }
                _ => (a.name.clone(), "action"),
            }
        }
        _ => return Vec::new(),
    };
    let base = if is_valid_name(&old) {
        old.clone()
    } else {
        valid_form(&old)
    };
    let to = if is_valid_name(&base) && !is_reserved(&base, kind == "type") && base != old {
        if ctx.taken().contains(&base.to_lowercase()) {
            ctx.fresh(&base)
        } else {
            base
        }
    } else {
        ctx.fresh(&base)
    };
    let title = format!("Rename the {kind} '{old}' to '{to}' everywhere");
    let fix = ctx.edit(title, Applicability::Machine, |m| match kind {
        "type" => rename_type(m, &old, &to),
        "predicate" => rename_predicate(m, &old, &to),
        "action" => {
            for a in m.actions.iter_mut().filter(|a| a.name == old) {
                a.name = to.clone();
            }
        }
        _ => rename_object(m, &old, &to),
    });
    fix.into_iter().collect()
}
