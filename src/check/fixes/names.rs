//! Fixes for references: an undeclared predicate, parameter, object or function (the nearest
//! declared name that fits, or the declaration the use needs), a type written as an argument.

use super::args::{replace_arg, slot, sure};
use super::entries::{Entry, Place};
use super::nearest::nearest;
use super::Ctx;
use crate::diagnostic::{Applicability, Fix};
use crate::model::{Literal, Param, PredicateDecl, OBJECT};
use crate::patch::Op;

use Applicability::{Machine, Maybe};

pub(super) fn missing_predicate(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((action, lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let fitting: Vec<&str> = nearest(
        &lit.predicate,
        ctx.m.predicates.iter().map(|p| p.name.as_str()),
        8,
    )
    .into_iter()
    .filter(|n| {
        ctx.m
            .predicate(n)
            .is_some_and(|d| ctx.fits(action, &lit.args, d))
    })
    .collect();
    let mut out: Vec<Fix> = fitting
        .iter()
        .map(|name| {
            let l = Literal {
                predicate: name.to_string(),
                ..lit.clone()
            };
            ctx.replace_literal(
                e,
                &l,
                format!(
                    "Use the declared predicate '{name}' instead of '{}'",
                    lit.predicate
                ),
                sure(fitting.len()),
            )
        })
        .collect();
    if let Some(decl) = declaration_from_uses(ctx, &lit.predicate) {
        out.push(Fix::new(
            format!("Declare the predicate '{decl}'"),
            Maybe,
            vec![Op::add("/predicates/-", decl.to_string())],
        ));
    }
    out
}

/// The declaration the uses of an undeclared predicate need: its arguments' types at the first use
/// where all of them are known, parameter names from the action's parameters or the types.
fn declaration_from_uses(ctx: &Ctx, name: &str) -> Option<PredicateDecl> {
    if !crate::check::is_valid_name(name) || crate::check::is_reserved(name, false) {
        return None;
    }
    let m = ctx.m;
    let uses = m.actions.iter().enumerate().flat_map(|(ai, a)| {
        a.preconditions
            .iter()
            .chain(&a.effects)
            .map(move |l| (Some(ai), l))
    });
    let uses = uses.chain(
        m.problem
            .init
            .iter()
            .chain(&m.problem.goal)
            .map(|l| (None, l)),
    );
    for (action, l) in uses.filter(|(_, l)| l.predicate == name) {
        let types: Option<Vec<Vec<String>>> =
            l.args.iter().map(|x| ctx.arg_types(action, x)).collect();
        let Some(types) = types else { continue };
        let mut params: Vec<Param> = Vec::new();
        for (x, t) in l.args.iter().zip(types) {
            let base = if action.is_some() {
                x.clone()
            } else {
                t[0].to_lowercase()
            };
            let mut pname = base.clone();
            let mut n = 1;
            while params.iter().any(|p| p.name == pname) {
                n += 1;
                pname = format!("{base}{n}");
            }
            let types = if t == [OBJECT] { Vec::new() } else { t };
            params.push(Param { name: pname, types });
        }
        return Some(PredicateDecl {
            name: name.to_string(),
            params,
        });
    }
    None
}

pub(super) fn undeclared_parameter(ctx: &Ctx, e: &Entry, arg: Option<&str>) -> Vec<Fix> {
    let (Some((Some(ai), lit)), Some(arg)) = (ctx.literal(e.place), arg) else {
        return Vec::new();
    };
    let a = &ctx.m.actions[ai];
    let names = a
        .params
        .iter()
        .map(|p| p.name.as_str())
        .chain(ctx.m.constants.iter().map(|c| c.name.as_str()));
    let near = nearest(arg, names, 4);
    let mut out = replace_arg(ctx, e, lit, (arg, None), &near, "parameter");
    if let Some(k) = lit.args.iter().position(|x| x == arg) {
        out.extend(add_parameter(ctx, e, ai, lit, arg, k));
    }
    out
}

/// Adding `name` to the action's signature with the type of slot `k` (and using it, when the
/// literal names it differently).
fn add_parameter(
    ctx: &Ctx,
    e: &Entry,
    ai: usize,
    lit: &Literal,
    name: &str,
    k: usize,
) -> Option<Fix> {
    if !crate::check::is_valid_name(name) || ctx.ix.constants.contains_key(name) {
        return None;
    }
    let types = slot(ctx, lit, k)?;
    let a = &ctx.m.actions[ai];
    let mut sig = a.clone();
    sig.params.push(Param {
        name: name.to_string(),
        types: types.clone(),
    });
    let mut ops = vec![Op::replace(
        ctx.m.action_pointer(ai, "signature"),
        sig.signature(),
    )];
    let mut l = lit.clone();
    if l.args[k] != name {
        l.args[k] = name.to_string();
        ops.push(Op::replace(e.pointer.clone(), l.to_string()));
    }
    let shown = Param {
        name: name.to_string(),
        types,
    };
    Some(Fix::new(
        format!(
            "Add the parameter '{shown}' to the signature of action '{}'",
            a.name
        ),
        Maybe,
        ops,
    ))
}

pub(super) fn undefined_object(ctx: &Ctx, e: &Entry, obj: Option<&str>) -> Vec<Fix> {
    let (Some((None, lit)), Some(obj)) = (ctx.literal(e.place), obj) else {
        return Vec::new();
    };
    let m = ctx.m;
    let names = m
        .problem
        .objects
        .iter()
        .chain(&m.constants)
        .map(|o| o.name.as_str());
    let near = nearest(obj, names, 4);
    let mut out = replace_arg(ctx, e, lit, (obj, None), &near, "object");
    let k = lit.args.iter().position(|x| x == obj);
    let ty = k
        .and_then(|k| slot(ctx, lit, k))
        .and_then(|t| match t.as_slice() {
            [t] => Some(t.clone()),
            [] => Some(OBJECT.to_string()),
            _ => None,
        });
    if let Some(ty) = ty.filter(|_| crate::check::is_valid_name(obj)) {
        let decl = crate::model::ObjectDecl::new(obj, ty);
        out.push(Fix::new(
            format!("Declare the object '{decl}'"),
            Maybe,
            vec![Op::add("/problem/objects/-", decl.to_string())],
        ));
    }
    out
}

/// type-as-parameter and type-not-in-signature: the argument names a type. The type written as an
/// argument means one parameter in the whole action: every literal of the action that writes it
/// gets the parameter.
pub(super) fn type_as_argument(ctx: &Ctx, e: &Entry, arg: Option<&str>) -> Vec<Fix> {
    let (Some((Some(ai), _)), Some(arg)) = (ctx.literal(e.place), arg) else {
        return Vec::new();
    };
    let a = &ctx.m.actions[ai];
    let Some(ty) = ctx.ix.types.ignoring_case(arg) else {
        return Vec::new();
    };
    let params: Vec<&str> = a
        .params
        .iter()
        .filter(|p| p.types.iter().any(|t| ctx.ix.types.is_subtype(t, ty)))
        .map(|p| p.name.as_str())
        .collect();
    let use_param = |m: &mut crate::model::Model, name: &str| {
        super::rename::rename_args_in_action(&mut m.actions[ai], arg, name);
    };
    let sure = if params.len() == 1 { Machine } else { Maybe };
    let mut out: Vec<Fix> = params
        .iter()
        .filter_map(|p| {
            ctx.edit(
                format!(
                    "Use the parameter '{p}' instead of '{arg}' in action '{}'",
                    a.name
                ),
                sure,
                |m| use_param(m, p),
            )
        })
        .collect();
    let name = fresh_param(ctx, ai, &ty.to_lowercase());
    out.extend(ctx.edit(
        format!(
            "Add the parameter '{name}: {ty}' to action '{}' and use it for '{arg}'",
            a.name
        ),
        Maybe,
        |m| {
            m.actions[ai].params.push(Param::new(name.clone(), ty));
            use_param(m, &name);
        },
    ));
    out
}

/// A parameter name for action `ai`: `base` if free (not a parameter, constant or type), else
/// `base` with the smallest index that is.
fn fresh_param(ctx: &Ctx, ai: usize, base: &str) -> String {
    let a = &ctx.m.actions[ai];
    let free = |n: &str| {
        a.params.iter().all(|p| !p.name.eq_ignore_ascii_case(n))
            && !ctx.ix.constants.contains_key(n)
    };
    if free(base) {
        return base.to_string();
    }
    (1..)
        .map(|n| format!("{base}{n}"))
        .find(|c| free(c))
        .unwrap_or_else(|| format!("{base}_p"))
}

/// An undefined function in a cost: the nearest declared function of that arity.
pub(super) fn undefined_function(ctx: &Ctx, e: &Entry, name: Option<&str>) -> Vec<Fix> {
    let (Place::Cost(ai), Some(name)) = (e.place, name) else {
        return Vec::new();
    };
    let Some(crate::model::Cost::Term { args, .. }) = &ctx.m.actions[ai].cost else {
        return Vec::new();
    };
    let near = nearest(name, ctx.m.functions.iter().map(|f| f.name.as_str()), 4);
    let fitting: Vec<&str> = near
        .into_iter()
        .filter(|f| {
            ctx.m
                .functions
                .iter()
                .any(|d| d.name == *f && d.params.len() == args.len())
        })
        .collect();
    fitting
        .iter()
        .filter_map(|f| {
            ctx.edit(
                format!("Use the declared function '{f}' instead of '{name}'"),
                sure(fitting.len()),
                |m| {
                    if let Some(crate::model::Cost::Term { function, .. }) = &mut m.actions[ai].cost
                    {
                        *function = f.to_string();
                    }
                },
            )
        })
        .collect()
}
