//! Fixes for the arguments of a literal: a wrong number of them (one dropped, one of the action's
//! parameters added, another predicate of that arity), wrong types (two swapped, the one parameter
//! or object that fits the slot, another predicate they fit), and the argument replacements the
//! reference fixes share.

use super::entries::Entry;
use super::nearest::nearest;
use super::Ctx;
use crate::diagnostic::{Applicability, Fix};
use crate::model::{Literal, PredicateDecl};

use Applicability::{Machine, Maybe};

/// Machine when it is the only candidate, maybe when there are others.
pub(super) fn sure(n: usize) -> Applicability {
    if n == 1 {
        Machine
    } else {
        Maybe
    }
}

/// The slot types of argument `k` of the literal's declared predicate.
pub(super) fn slot(ctx: &Ctx, lit: &Literal, k: usize) -> Option<Vec<String>> {
    let d = ctx.m.predicate(&lit.predicate)?;
    (d.params.len() == lit.args.len()).then(|| d.params[k].types.clone())
}

/// The literal with the argument `arg` (only at position `at`, when given) replaced by `by`.
fn with_arg(lit: &Literal, arg: &str, at: Option<usize>, by: &str) -> Literal {
    let mut l = lit.clone();
    for (k, x) in l.args.iter_mut().enumerate() {
        if x == arg && at.is_none_or(|a| a == k) {
            *x = by.to_string();
        }
    }
    l
}

/// Replacing argument `arg` of the literal (everywhere in it, or at position `at`) by each
/// candidate that fits its slot.
pub(super) fn replace_arg(
    ctx: &Ctx,
    e: &Entry,
    lit: &Literal,
    (arg, at): (&str, Option<usize>),
    candidates: &[&str],
    what: &str,
) -> Vec<Fix> {
    let action = ctx.literal(e.place).and_then(|(a, _)| a);
    let decl = ctx.m.predicate(&lit.predicate);
    let fitting: Vec<&&str> = candidates
        .iter()
        .filter(|c| decl.is_none_or(|d| ctx.fits(action, &with_arg(lit, arg, at, c).args, d)))
        .collect();
    fitting
        .iter()
        .map(|c| {
            let l = with_arg(lit, arg, at, c);
            ctx.replace_literal(
                e,
                &l,
                format!("Use the {what} '{c}' instead of '{arg}'"),
                sure(fitting.len()),
            )
        })
        .collect()
}

/// A wrong number of arguments: another declared predicate of that arity, one argument dropped,
/// or the missing one taken from the action's parameters.
pub(super) fn predicate_mismatch(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((action, lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let Some(decl) = ctx.m.predicate(&lit.predicate) else {
        return Vec::new();
    };
    let n = decl.params.len();
    if lit.args.len() == n {
        return wrong_type_use(ctx, e);
    }
    let mut out = Vec::new();
    if lit.args.len() == n + 1 {
        let drops: Vec<usize> = (0..lit.args.len())
            .filter(|&k| {
                let mut args = lit.args.clone();
                args.remove(k);
                ctx.fits(action, &args, decl)
            })
            .collect();
        for &k in &drops {
            let mut l = lit.clone();
            let x = l.args.remove(k);
            out.push(ctx.replace_literal(
                e,
                &l,
                format!("Drop the argument '{x}' ('{decl}' takes {n})"),
                sure(drops.len()),
            ));
        }
    }
    if lit.args.len() + 1 == n {
        if let Some(ai) = action {
            let mut adds = Vec::new();
            for k in 0..n {
                for p in &ctx.m.actions[ai].params {
                    let mut args = lit.args.clone();
                    args.insert(k, p.name.clone());
                    if !lit.args.contains(&p.name) && ctx.fits(action, &args, decl) {
                        adds.push(args);
                    }
                }
            }
            let many = adds.len();
            for args in adds.into_iter().take(3) {
                let l = Literal {
                    args,
                    ..lit.clone()
                };
                out.push(ctx.replace_literal(
                    e,
                    &l,
                    format!("Write '{l}' ('{decl}' takes {n} arguments)"),
                    sure(many),
                ));
            }
        }
    }
    out.extend(other_predicate(ctx, e, action, lit));
    out
}

/// Another declared predicate, near in name, that the literal's arguments fit.
fn other_predicate(ctx: &Ctx, e: &Entry, action: Option<usize>, lit: &Literal) -> Vec<Fix> {
    let near = nearest(
        &lit.predicate,
        ctx.m.predicates.iter().map(|p| p.name.as_str()),
        8,
    );
    near.into_iter()
        .filter(|n| {
            ctx.m
                .predicate(n)
                .is_some_and(|d| ctx.fits(action, &lit.args, d))
        })
        .take(2)
        .map(|name| {
            let l = Literal {
                predicate: name.to_string(),
                ..lit.clone()
            };
            ctx.replace_literal(e, &l, format!("Use the predicate '{name}' instead"), Maybe)
        })
        .collect()
}

/// Wrong argument types: two arguments swapped, a mismatched argument replaced by the one
/// parameter of the slot's type, or another predicate the arguments fit.
pub(super) fn wrong_type_use(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Some((action, lit)) = ctx.literal(e.place) else {
        return Vec::new();
    };
    let Some(decl) = ctx.m.predicate(&lit.predicate) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let n = lit.args.len();
    for i in 0..n {
        for j in i + 1..n {
            let mut l = lit.clone();
            l.args.swap(i, j);
            if ctx.fits(action, &l.args, decl) {
                out.push(ctx.replace_literal(
                    e,
                    &l,
                    format!("Swap the arguments '{}' and '{}'", lit.args[i], lit.args[j]),
                    Machine,
                ));
            }
        }
    }
    if let Some(ai) = action {
        let wrong = wrong_args(ctx, action, lit, decl);
        if let [k] = wrong[..] {
            let cands: Vec<&str> = ctx.m.actions[ai]
                .params
                .iter()
                .map(|p| p.name.as_str())
                .filter(|p| !lit.args.iter().any(|x| x == p))
                .collect();
            out.extend(replace_arg(
                ctx,
                e,
                lit,
                (&lit.args[k], Some(k)),
                &cands,
                "parameter",
            ));
        }
    } else if let [k] = wrong_args(ctx, None, lit, decl)[..] {
        let cands: Vec<&str> = ctx
            .m
            .problem
            .objects
            .iter()
            .chain(&ctx.m.constants)
            .map(|o| o.name.as_str())
            .collect();
        let mut cands: Vec<&str> = cands
            .into_iter()
            .filter(|c| ctx.arg_fits(None, c, decl, k) && !lit.args.iter().any(|x| x == c))
            .collect();
        cands.sort_by_key(|c| super::nearest::distance(&lit.args[k], c));
        cands.truncate(3);
        out.extend(replace_arg(
            ctx,
            e,
            lit,
            (&lit.args[k], Some(k)),
            &cands,
            "object",
        ));
    }
    out.extend(other_predicate(ctx, e, action, lit));
    if out.len() > 1 {
        for f in out.iter_mut().skip(1) {
            f.applicability = f.applicability.max(Maybe);
        }
        out[0].applicability = out[0].applicability.max(Maybe);
    }
    out
}

/// The positions of the arguments that do not fit their slots.
fn wrong_args(ctx: &Ctx, action: Option<usize>, lit: &Literal, decl: &PredicateDecl) -> Vec<usize> {
    (0..lit.args.len())
        .filter(|&k| !ctx.arg_fits(action, &lit.args[k], decl, k))
        .collect()
}
