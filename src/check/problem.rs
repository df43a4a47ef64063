//! Checks of the problem: its objects, the initial state and the goal.

use super::domain::{object_name, type_hint};
use super::index::Index;
use super::literals::{ground_args, predicate_of};
use super::messages;
use super::names::check_name;
use crate::diagnostic::Diagnostic;
use crate::model::{Literal, Model};
use rustc_hash::FxHashSet as HashSet;

pub(crate) fn check_problem(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    if !model.problem.name.is_empty() {
        check_name(
            out,
            || "/problem/name".into(),
            "problem",
            &model.problem.name,
            false,
        );
    }
    objects(model, ix, out);
    init(model, ix, out);
    super::costs::check_numeric_init(model, ix, out);
    goal(model, ix, out);
    super::formulas::check_goal(model, ix, out);
    super::goal_reach::check_goal_formulas(model, ix, out);
}

fn objects(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    for (i, o) in model.problem.objects.iter().enumerate() {
        let path = || model.pointer("/problem/objects", i);
        let ty = o.ty_or_object();
        match ix.objects.get(o.name.as_str()) {
            Some(&(first, fo)) if first != i => {
                if fo.ty_or_object() == ty {
                    out.push(messages::duplicated_object(path(), "object", &o.name, ty));
                } else {
                    out.push(messages::object_multiple_types(
                        path(),
                        &o.name,
                        fo.ty_or_object(),
                        ty,
                    ));
                }
            }
            _ => match ix.constants.get(o.name.as_str()) {
                Some(&(_, c)) if c.ty_or_object() == ty => {
                    out.push(messages::duplicated_object(path(), "object", &o.name, ty));
                }
                Some(&(_, c)) => out.push(messages::object_clashes_with_constant(
                    path(),
                    &o.name,
                    c.ty_or_object(),
                    ty,
                )),
                None => object_name(ix, out, &path, "object", &o.name),
            },
        }
        if let Some(t) = o.ty.as_deref() {
            if !ix.types.contains(t) {
                out.push(messages::undefined_type(path(), t, &type_hint(ix, t)));
            }
        }
    }
    let seeds = model.constants.len();
    super::case::clashes(super::domain::object_decls(model, true), seeds, out);
}

/// Checks a literal of the initial state or goal: declared predicate, arity, declared objects of
/// the right types. Returns whether its predicate is known with the right arity (or it is an
/// equality of two terms), so that its truth in the initial state can be judged.
fn ground_literal(
    ix: &Index,
    l: &Literal,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) -> bool {
    let decl = predicate_of(ix, l, path, out);
    let detail = ground_args(ix, &l.args, decl.map(|d| d.params.as_slice()), path, out);
    if !detail.is_empty() {
        out.push(messages::predicate_mismatch(path(), &l.predicate, &detail));
    }
    decl.is_some() || (l.is_equality() && l.args.len() == 2)
}

fn init(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let mut unusable_reported: HashSet<&str> = HashSet::default();
    for (j, l) in model.problem.init.iter().enumerate() {
        let path = || model.pointer("/problem/init", j);
        if l.negated {
            out.push(messages::negative_init(path(), &l.to_string()));
        }
        let known = ground_literal(ix, l, &path, out);
        if known
            && !l.negated
            && !l.is_equality()
            && !ix
                .usage
                .get(l.predicate.as_str())
                .is_some_and(|u| u.in_precondition)
            && unusable_reported.insert(&l.predicate)
        {
            out.push(messages::unusable_init_predicate(path(), &l.predicate));
        }
    }
}

fn goal(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    if model.problem.goal.is_empty() && model.problem.goal_formulas.is_empty() {
        out.push(messages::empty_goal("/problem/goal".into()));
    }
    for (j, l) in model.problem.goal.iter().enumerate() {
        let path = || model.pointer("/problem/goal", j);
        if !ground_literal(ix, l, &path, out) {
            continue;
        }
        if ix.holds_in_init(l) {
            out.push(messages::goal_true_in_init(path(), &l.to_string()));
        } else if !l.is_equality() {
            let usage = ix.usage.get(l.predicate.as_str());
            let reachable = usage.is_some_and(|u| {
                if l.negated {
                    u.in_del_effect
                } else {
                    u.in_add_effect
                }
            });
            if !reachable {
                out.push(messages::unreachable_goal_predicate(
                    path(),
                    &l.predicate,
                    l.negated,
                ));
            }
        }
    }
}
