//! Checks of the domain's declarations: the type hierarchy, constants and predicates.

use super::case::{clashes, Decl};
use super::index::{root_normalised, Index};
use super::messages;
use super::names::{check_name, check_param_name, is_reserved, is_upper_case};
use crate::diagnostic::Diagnostic;
use crate::model::{Model, OBJECT};
use rustc_hash::FxHashMap as HashMap;

/// `, such as 'BALL'` when a declared type matches `ty` ignoring case, else nothing.
pub(crate) fn type_hint(ix: &Index, ty: &str) -> String {
    match ix.types.ignoring_case(ty) {
        Some(t) if t != ty => format!(", such as '{t}'"),
        _ => String::new(),
    }
}

pub(crate) fn check_domain_name(model: &Model, out: &mut Vec<Diagnostic>) {
    if !model.domain.is_empty() {
        check_name(out, || "/domain".into(), "domain", &model.domain, false);
    }
}

pub(crate) fn check_types(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let cycles = find_cycles(model, ix);
    // Name -> the parent seen so far (refined from root to a real parent, as `TypeIndex` does).
    let mut seen: HashMap<&str, Option<&str>> =
        HashMap::with_capacity_and_hasher(model.types.len(), Default::default());
    for (i, t) in model.types.iter().enumerate() {
        let path = || model.pointer("/types", i);
        let parent = root_normalised(t.parent.as_deref());
        if t.name == OBJECT {
            if let Some(p) = parent {
                out.push(messages::object_type_with_parent(path(), p));
            }
            continue;
        }
        match seen.get_mut(t.name.as_str()) {
            None => {
                seen.insert(&t.name, parent);
                check_name(out, path, "type", &t.name, true);
                if !is_upper_case(&t.name) {
                    out.push(messages::wrong_type_form(path(), &t.name));
                }
            }
            Some(slot @ None) => *slot = parent,
            Some(Some(first)) => {
                if let Some(p) = parent.filter(|p| p != first) {
                    out.push(messages::duplicated_type(path(), &t.name, first, p));
                }
            }
        }
        if let Some(p) = t.parent.as_deref() {
            if !ix.types.contains(p) {
                out.push(messages::undefined_type(path(), p, &type_hint(ix, p)));
            }
        }
        if let Some(cycle) = cycles.get(&i) {
            out.push(messages::type_cycle(path(), &t.name, cycle));
        }
    }
    let decls = model.types.iter().enumerate().map(|(i, t)| Decl {
        name: &t.name,
        kind: "type",
        model,
        list: "/types",
        index: i,
        field: None,
    });
    clashes(decls, 0, out);
}

/// Cycles of the merged parent relation, keyed by the position of the member declared first;
/// each cycle is listed from that member back to itself (`A -> B -> A`).
fn find_cycles<'m>(model: &'m Model, ix: &Index<'m>) -> HashMap<usize, Vec<&'m str>> {
    let mut first: HashMap<&str, usize> =
        HashMap::with_capacity_and_hasher(model.types.len(), Default::default());
    for (i, t) in model.types.iter().enumerate() {
        first.entry(t.name.as_str()).or_insert(i);
    }
    // 1 = on the current walk, 2 = finished.
    let mut state: HashMap<&str, u8> =
        HashMap::with_capacity_and_hasher(model.types.len(), Default::default());
    let mut found = HashMap::default();
    let mut walk: Vec<&str> = Vec::new();
    for t in &model.types {
        let mut cur = t.name.as_str();
        walk.clear();
        loop {
            match state.get(cur) {
                Some(2) => break,
                Some(_) => {
                    if let Some(pos) = walk.iter().position(|w| *w == cur) {
                        let members = &walk[pos..];
                        let (k, start) = members
                            .iter()
                            .enumerate()
                            .min_by_key(|(_, m)| first.get(*m).copied().unwrap_or(usize::MAX))
                            .map(|(k, m)| (k, first.get(m).copied().unwrap_or(0)))
                            .unwrap_or((0, 0));
                        let mut cycle: Vec<&str> =
                            members[k..].iter().chain(&members[..k]).copied().collect();
                        cycle.push(members[k]);
                        found.insert(start, cycle);
                    }
                    break;
                }
                None => {
                    state.insert(cur, 1);
                    walk.push(cur);
                    match ix.types.parent(cur) {
                        Some(p) if ix.types.contains(p) => cur = p,
                        _ => break,
                    }
                }
            }
        }
        for w in &walk {
            state.insert(w, 2);
        }
    }
    found
}

pub(crate) fn check_constants(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    for (i, c) in model.constants.iter().enumerate() {
        let path = || model.pointer("/constants", i);
        match ix.constants.get(c.name.as_str()) {
            Some(&(first, fc)) if first != i => {
                if fc.ty_or_object() == c.ty_or_object() {
                    out.push(messages::duplicated_object(
                        path(),
                        "constant",
                        &c.name,
                        c.ty_or_object(),
                    ));
                } else {
                    out.push(messages::object_multiple_types(
                        path(),
                        &c.name,
                        fc.ty_or_object(),
                        c.ty_or_object(),
                    ));
                }
            }
            _ => object_name(ix, out, &path, "constant", &c.name),
        }
        if let Some(ty) = c.ty.as_deref() {
            if !ix.types.contains(ty) {
                out.push(messages::undefined_type(path(), ty, &type_hint(ix, ty)));
            }
        }
    }
    clashes(object_decls(model, false), 0, out);
}

/// The constants, then (with `objects`) the problem's objects: one PDDL namespace.
pub(crate) fn object_decls(model: &Model, objects: bool) -> impl Iterator<Item = Decl<'_>> {
    let constants = model.constants.iter().enumerate().map(|(i, c)| Decl {
        name: &c.name,
        kind: "constant",
        model,
        list: "/constants",
        index: i,
        field: None,
    });
    let objects = model
        .problem
        .objects
        .iter()
        .enumerate()
        .take(if objects { usize::MAX } else { 0 })
        .map(|(i, o)| Decl {
            name: &o.name,
            kind: "object",
            model,
            list: "/problem/objects",
            index: i,
            field: None,
        });
    constants.chain(objects)
}

/// Name checks of an object or constant: valid, not a keyword, not the name of a type.
pub(crate) fn object_name(
    ix: &Index,
    out: &mut Vec<Diagnostic>,
    path: &dyn Fn() -> String,
    kind: &str,
    name: &str,
) {
    check_name(out, path, kind, name, false);
    if !is_reserved(name, false) {
        if let Some(t) = ix.types.ignoring_case(name) {
            out.push(messages::wrong_object_name(path(), name, t));
        }
    }
}

pub(crate) fn check_predicates(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    for (i, p) in model.predicates.iter().enumerate() {
        let path = || model.pointer("/predicates", i);
        if let Some(&(first, fp)) = ix.predicates.get(p.name.as_str()) {
            if first != i {
                out.push(messages::duplicated_predicate(path(), &p.name, fp == p));
                continue;
            }
        }
        check_name(out, path, "predicate", &p.name, false);
        for param in &p.params {
            check_param_name(out, path, &param.name);
        }
        let mut reported: Vec<&str> = Vec::new();
        for ty in p.params.iter().flat_map(|q| &q.types) {
            if !ix.types.contains(ty) && !reported.contains(&ty.as_str()) {
                reported.push(ty);
                out.push(messages::undefined_type_in_predicate(
                    path(),
                    ty,
                    &p.name,
                    &type_hint(ix, ty),
                ));
            }
        }
        let usage = ix.usage.get(p.name.as_str());
        if p.params.is_empty() {
            let action = usage
                .and_then(|u| u.first_action)
                .and_then(|a| model.actions.get(a))
                .map(|a| a.name.as_str());
            out.push(messages::predicate_without_parameters(
                path(),
                &p.name,
                action,
            ));
        }
        if usage.is_none() {
            out.push(messages::unused_predicate(path(), &p.name));
        }
    }
    let decls = model.predicates.iter().enumerate().map(|(i, p)| Decl {
        name: &p.name,
        kind: "predicate",
        model,
        list: "/predicates",
        index: i,
        field: None,
    });
    clashes(decls, 0, out);
}
