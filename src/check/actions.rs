//! Checks of each action: its signature, and every literal of its preconditions and effects.
//!
//! Inside an action an argument is resolved in this order: a parameter of the action (exact name),
//! a constant of the domain (exact name), a type name (ignoring case, so `at(Ball, r)` with the type
//! `BALL` is read as the type), else it is undeclared. (The reader has already given a parameter or
//! constant written in another case its declared spelling, `model::resolve`.)

use super::case::{clashes, variable_clash, Decl};
use super::domain::type_hint;
use super::index::Index;
use super::messages;
use super::names::{check_name, check_param_name};
use crate::diagnostic::Diagnostic;
use crate::model::{Action, Literal, Model, PredicateDecl, EQUALITY};

pub(crate) fn check_actions(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let decls = model.actions.iter().enumerate().map(|(ai, a)| Decl {
        name: &a.name,
        kind: "action",
        path: model.action_pointer(ai, "signature"),
    });
    clashes(decls, 0, out);
    for (ai, a) in model.actions.iter().enumerate() {
        signature(model, ix, ai, a, out);
        for (field, lits) in [("preconditions", &a.preconditions), ("effects", &a.effects)] {
            for (j, l) in lits.iter().enumerate() {
                let path = || model.literal_pointer(ai, field, j);
                if field == "effects" && l.is_equality() {
                    let place = format!("action '{}'", a.name);
                    out.push(messages::equality_effect(path(), &l.to_string(), &place));
                }
                literal(ix, a, l, &path, out);
            }
        }
        super::formulas::check_action(model, ix, ai, a, out);
        super::costs::check_action_cost(model, ix, ai, a, out);
    }
}

fn same_action(a: &Action, b: &Action) -> bool {
    a.name == b.name
        && a.params == b.params
        && a.preconditions == b.preconditions
        && a.effects == b.effects
}

fn signature(model: &Model, ix: &Index, ai: usize, a: &Action, out: &mut Vec<Diagnostic>) {
    let sig = || model.action_pointer(ai, "signature");
    match ix.actions.get(a.name.as_str()) {
        Some(&first) if first != ai => {
            let identical = model.actions.get(first).is_some_and(|f| same_action(f, a));
            out.push(messages::duplicated_action(sig(), &a.name, identical));
        }
        _ => check_name(out, sig, "action", &a.name, false),
    }
    if a.params.is_empty() {
        out.push(messages::action_without_parameters(sig(), &a.name));
    }
    for (k, p) in a.params.iter().enumerate() {
        check_param_name(out, sig, &p.name);
        if a.params[..k].iter().filter(|q| q.name == p.name).count() == 1 {
            out.push(messages::duplicated_parameter(sig(), &p.name, &a.name));
        }
        let earlier = a.params[..k].iter().map(|q| q.name.as_str());
        if let Some(first) = variable_clash(earlier, &p.name) {
            let place = format!("action '{}'", a.name);
            out.push(messages::variable_case_clash(sig(), &p.name, first, &place));
        }
        if p.types.is_empty() {
            out.push(messages::untyped_parameter(sig(), &p.name, &a.name));
        }
        for (ti, ty) in p.types.iter().enumerate() {
            if !ix.types.contains(ty) && !p.types[..ti].contains(ty) {
                out.push(messages::undefined_type(sig(), ty, &type_hint(ix, ty)));
            }
        }
        if ix.constants.contains_key(p.name.as_str()) {
            out.push(messages::parameter_shadows_constant(
                sig(),
                &p.name,
                &a.name,
            ));
        }
    }
}

/// Looks the literal's predicate up and checks its arity. Returns the declaration when the
/// arguments can be matched one to one with its parameters. Shared with the problem checks.
pub(crate) fn predicate_of<'m>(
    ix: &Index<'m>,
    l: &Literal,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) -> Option<&'m PredicateDecl> {
    if l.is_equality() {
        if l.args.len() != 2 {
            out.push(messages::predicate_mismatch(
                path(),
                EQUALITY,
                &format!(
                    "an equality compares exactly 2 arguments, here {}",
                    l.args.len()
                ),
            ));
        }
        return None;
    }
    let Some(&(_, decl)) = ix.predicates.get(l.predicate.as_str()) else {
        out.push(messages::missing_predicate(path(), &l.predicate));
        return None;
    };
    if decl.params.len() != l.args.len() {
        out.push(messages::predicate_mismatch(
            path(),
            &l.predicate,
            &format!(
                "it is defined with {} parameter{} but used with {} argument{}",
                decl.params.len(),
                plural(decl.params.len()),
                l.args.len(),
                plural(l.args.len())
            ),
        ));
        return None;
    }
    Some(decl)
}

pub(crate) fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// One mismatch for a detail sentence: `'room' of type 'ROOM' is argument 1 where 'BALL' is expected`.
pub(crate) fn mismatch<S: AsRef<str>>(
    detail: &mut String,
    arg: &str,
    arg_types: &[S],
    k: usize,
    slot: &[String],
) {
    if !detail.is_empty() {
        detail.push_str("; ");
    }
    let types: Vec<&str> = arg_types.iter().map(AsRef::as_ref).collect();
    detail.push_str(&format!(
        "'{arg}' of type '{}' is argument {} where '{}' is expected",
        types.join(" | "),
        k + 1,
        slot.join("' or '")
    ));
}

pub(crate) fn literal(
    ix: &Index,
    a: &Action,
    l: &Literal,
    path: &dyn Fn() -> String,
    out: &mut Vec<Diagnostic>,
) {
    let decl = predicate_of(ix, l, path, out);
    let mut detail = String::new();
    for (k, arg) in l.args.iter().enumerate() {
        let slot = decl.map(|d| d.params[k].types.as_slice());
        if let Some(p) = a.params.iter().find(|p| p.name == *arg) {
            if let Some(slot) = slot.filter(|s| !ix.types.fits(&p.types, s)) {
                mismatch(&mut detail, arg, &p.types, k, slot);
            }
            continue;
        }
        if let Some(&(_, c)) = ix.constants.get(arg.as_str()) {
            let ty = [c.ty_or_object()];
            if let Some(slot) = slot.filter(|s| !ix.types.fits(&ty, s)) {
                mismatch(&mut detail, arg, &ty, k, slot);
            }
            continue;
        }
        if l.args[..k].contains(arg) {
            continue; // the same undeclared name is reported once per literal
        }
        if let Some(ty) = ix.types.ignoring_case(arg) {
            let slot_ty = [ty];
            match a
                .params
                .iter()
                .find(|p| !p.types.is_empty() && ix.types.fits(&p.types, &slot_ty))
            {
                Some(p) => out.push(messages::type_as_parameter(
                    path(),
                    arg,
                    ty,
                    &l.predicate,
                    &a.name,
                    &p.name,
                )),
                None => out.push(messages::type_not_in_signature(
                    path(),
                    arg,
                    ty,
                    &l.predicate,
                    &a.name,
                )),
            }
            continue;
        }
        let hint = if ix.objects.contains_key(arg.as_str()) {
            format!(" '{arg}' is an object of the problem: an action can only use its parameters and the constants of the domain.")
        } else {
            String::new()
        };
        out.push(messages::undeclared_parameter(path(), arg, &a.name, &hint));
    }
    if !detail.is_empty() {
        out.push(messages::wrong_type_use(
            path(),
            &l.predicate,
            &format!("in action '{}', {detail}", a.name),
        ));
    }
}
