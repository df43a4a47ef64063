//! Checks of each action: its signature, and every literal of its preconditions and effects.
//!
//! Inside an action an argument is resolved in this order: a parameter of the action (exact name),
//! a constant of the domain (exact name), a type name (ignoring case, so `at(Ball, r)` with the type
//! `BALL` is read as the type), else it is undeclared. (The reader has already given a parameter or
//! constant written in another case its declared spelling, `model::resolve`.)

use super::case::{clashes, variable_clash, Decl};
use super::domain::type_hint;
use super::index::Index;
use super::literals::literal;
use super::messages;
use super::names::{check_name, check_param_name};
use crate::diagnostic::Diagnostic;
use crate::model::{Action, Model};

pub(crate) fn check_actions(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let decls = model.actions.iter().enumerate().map(|(ai, a)| Decl {
        name: &a.name,
        kind: "action",
        model,
        list: "/actions",
        index: ai,
        field: Some("signature"),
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
