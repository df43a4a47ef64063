//! Fixes for the type hierarchy and typed parameters: an undefined type (the nearest declared one,
//! or its declaration), a type not in upper case, an untyped parameter (the type its uses imply),
//! a cycle.

use super::entries::{Entry, Place};
use super::nearest::nearest;
use super::rename::rename_type;
use super::Ctx;
use crate::check::index::TypeIndex;
use crate::check::names::{is_reserved, is_valid_name};
use crate::diagnostic::{Applicability, Fix};
use crate::model::{Model, Param, TypeDecl, EQUALITY, OBJECT};
use crate::patch::Op;

use Applicability::{Machine, Maybe};

pub(super) fn undefined_type(ctx: &Ctx, _e: &Entry, ty: Option<&str>) -> Vec<Fix> {
    let Some(ty) = ty else {
        return Vec::new();
    };
    let declared = ctx.m.types.iter().map(|t| t.name.as_str()).chain([OBJECT]);
    let near = nearest(ty, declared, 3);
    let sure = if near.len() == 1 { Machine } else { Maybe };
    let mut out: Vec<Fix> = near
        .iter()
        .filter_map(|to| {
            ctx.edit(
                format!("Use the declared type '{to}' instead of '{ty}'"),
                sure,
                |m| {
                    rename_type(m, ty, to);
                },
            )
        })
        .collect();
    if is_valid_name(ty) && !is_reserved(ty, true) {
        for parent in implied_parents(ctx, ty).into_iter().take(2) {
            let decl = TypeDecl {
                name: ty.to_string(),
                parent: (parent != OBJECT).then(|| parent.to_string()),
            };
            out.push(Fix::new(
                format!("Declare the type '{decl}'"),
                Maybe,
                vec![Op::add("/types/-", decl.to_string())],
            ));
        }
    }
    out
}

/// The parents a new type could take: the slot types its objects and parameters are used in
/// (most specific first), else `OBJECT`.
fn implied_parents<'m>(ctx: &Ctx<'m>, ty: &str) -> Vec<&'m str> {
    let m = ctx.m;
    let mut slots: Vec<&'m str> = Vec::new();
    let mut note = |l: &'m crate::model::Literal, typed: &dyn Fn(&str) -> bool| {
        if let Some(d) = m.predicate(&l.predicate) {
            for (k, x) in l.args.iter().enumerate() {
                if let Some([s]) = d.params.get(k).map(|p| p.types.as_slice()) {
                    if typed(x) && s != ty && !slots.contains(&s.as_str()) {
                        slots.push(s);
                    }
                }
            }
        }
    };
    for a in &m.actions {
        let typed = |x: &str| a.params.iter().any(|p| p.name == x && p.types == [ty]);
        for l in a.preconditions.iter().chain(&a.effects) {
            note(l, &typed);
        }
    }
    let typed = |x: &str| {
        m.problem
            .objects
            .iter()
            .chain(&m.constants)
            .any(|o| o.name == x && o.ty.as_deref() == Some(ty))
    };
    for l in m.problem.init.iter().chain(&m.problem.goal) {
        note(l, &typed);
    }
    if slots.is_empty() {
        return vec![OBJECT];
    }
    slots.sort_by_key(|s| std::cmp::Reverse(depth(&ctx.ix.types, s)));
    slots.retain(|s| ctx.ix.types.contains(s));
    slots.push(OBJECT);
    slots
}

pub(super) fn wrong_type_form(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Place::Type(i) = e.place else {
        return Vec::new();
    };
    let name = &ctx.m.types[i].name;
    let upper = name.to_uppercase();
    if ctx.m.types.iter().any(|t| t.name == upper) {
        return Vec::new();
    }
    ctx.edit(
        format!("Rename the type '{name}' to '{upper}' everywhere"),
        Machine,
        |m| {
            rename_type(m, name, &upper);
        },
    )
    .into_iter()
    .collect()
}

pub(super) fn type_cycle(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Place::Type(i) = e.place else {
        return Vec::new();
    };
    let t = &ctx.m.types[i];
    let Some(parent) = &t.parent else {
        return Vec::new();
    };
    vec![Fix::new(
        format!("Make '{}' a root type (drop its parent '{parent}')", t.name),
        Maybe,
        vec![Op::replace(e.pointer.clone(), t.name.clone())],
    )]
}

pub(super) fn untyped_parameter(ctx: &Ctx, e: &Entry, param: Option<&str>) -> Vec<Fix> {
    let (Place::Signature(ai), Some(param)) = (e.place, param) else {
        return Vec::new();
    };
    let a = &ctx.m.actions[ai];
    let Some(k) = a.params.iter().position(|p| p.name == param) else {
        return Vec::new();
    };
    let with = |ty: &str| {
        let mut b = a.clone();
        b.params[k] = Param::new(param, ty);
        b.signature()
    };
    if a.params.iter().filter(|p| p.name == param).count() == 1 {
        if let Some(t) = implied_type(ctx.m, &ctx.ix.types, ai, param) {
            return vec![Fix::new(
                format!("Give the parameter '{param}' the type '{t}' its uses require"),
                Machine,
                vec![Op::replace(e.pointer.clone(), with(&t))],
            )];
        }
    }
    vec![Fix::new(
        format!("Give the parameter '{param}' a type"),
        Maybe,
        vec![Op::replace(e.pointer.clone(), with("TYPE"))
            .placeholder(format!("the type of the parameter '{param}'"))],
    )]
}

/// The type implied for parameter `name` of action `ai` by its uses, if exactly one is implied:
/// the most specific of the slot types, which must fit every use (`OBJECT` when every use is an
/// `OBJECT` slot).
pub(crate) fn implied_type(m: &Model, types: &TypeIndex, ai: usize, name: &str) -> Option<String> {
    let a = &m.actions[ai];
    let mut slots: Vec<&[String]> = Vec::new();
    for l in a.preconditions.iter().chain(&a.effects) {
        if l.predicate == EQUALITY || !l.args.iter().any(|x| x == name) {
            continue;
        }
        let decl = m.predicate(&l.predicate)?;
        if decl.params.len() != l.args.len() {
            return None;
        }
        for (k, x) in l.args.iter().enumerate() {
            if x == name {
                let slot = decl.params[k].types.as_slice();
                if slot.iter().any(|s| !types.contains(s)) {
                    return None;
                }
                slots.push(slot);
            }
        }
    }
    if slots.is_empty() {
        return None;
    }
    let singles: Vec<&str> = slots
        .iter()
        .filter_map(|s| match s {
            [t] if t != OBJECT => Some(t.as_str()),
            _ => None,
        })
        .collect();
    let candidate = if singles.is_empty() {
        if slots.iter().all(|s| s.is_empty() || s == &[OBJECT]) {
            OBJECT
        } else {
            return None;
        }
    } else {
        *singles
            .iter()
            .find(|c| singles.iter().all(|o| types.is_subtype(c, o)))?
    };
    slots
        .iter()
        .all(|s| types.fits(&[candidate], s))
        .then(|| candidate.to_string())
}

/// How many parents a type has above it (bounded, so a cycle ends).
fn depth(types: &TypeIndex, ty: &str) -> usize {
    let mut n = 0;
    let mut cur = ty;
    while let Some(p) = types.parent(cur) {
        n += 1;
        cur = p;
        if n > 64 {
            break;
        }
    }
    n
}
