//! Fixes for action costs: a cost term with a wrong number of arguments, `total-cost` as a cost, a
//! value given twice or out of range.

use super::entries::{Entry, Place};
use super::Ctx;
use crate::diagnostic::{Applicability, Fix};
use crate::model::Cost;
use crate::patch::Op;

use Applicability::{Maybe, Placeholder};

/// function-mismatch in a cost: an argument dropped or one of the action's parameters added, so
/// that the term fits the function's declaration.
pub(super) fn function_mismatch(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let Place::Cost(ai) = e.place else {
        return Vec::new();
    };
    let a = &ctx.m.actions[ai];
    let Some(Cost::Term { function, args }) = &a.cost else {
        return Vec::new();
    };
    let Some(decl) = ctx.m.functions.iter().find(|f| &f.name == function) else {
        return Vec::new();
    };
    let fits = |xs: &[String]| {
        xs.len() == decl.params.len()
            && xs.iter().zip(&decl.params).all(|(x, p)| {
                p.types.is_empty()
                    || ctx
                        .arg_types(Some(ai), x)
                        .is_some_and(|t| ctx.ix.types.fits(&t, &p.types))
            })
    };
    let mut cands: Vec<Vec<String>> = Vec::new();
    for k in 0..=args.len() {
        if args.len() > decl.params.len() && k < args.len() {
            let mut xs = args.clone();
            xs.remove(k);
            cands.push(xs);
        }
        if args.len() < decl.params.len() {
            for p in a.params.iter().filter(|p| !args.contains(&p.name)) {
                let mut xs = args.clone();
                xs.insert(k, p.name.clone());
                cands.push(xs);
            }
        }
    }
    cands.retain(|xs| fits(xs));
    cands.dedup();
    cands
        .into_iter()
        .take(3)
        .map(|xs| {
            let term = Cost::Term {
                function: function.clone(),
                args: xs,
            };
            Fix::new(
                format!("Write the cost as '{term}'"),
                Maybe,
                vec![Op::replace(e.pointer.clone(), term.to_string())],
            )
        })
        .collect()
}

/// total-cost-in-cost: a number instead (the human knows which).
pub(super) fn total_cost_in_cost(_ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    vec![Fix::new(
        "Give the action a number as its cost".to_string(),
        Placeholder,
        vec![Op::replace(e.pointer.clone(), 1).placeholder("the cost of the action")],
    )]
}

/// conflicting-function-value: the later value removed.
pub(super) fn conflicting_value(_ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    vec![Fix::new(
        "Remove the later value".to_string(),
        Maybe,
        vec![Op::remove(e.pointer.clone())],
    )]
}

/// cost-out-of-range: a value in range (the human knows which).
pub(super) fn out_of_range(ctx: &Ctx, e: &Entry) -> Vec<Fix> {
    let value = match e.place {
        Place::NumericInit(i) => {
            let n = &ctx.m.problem.numeric_init[i];
            serde_json::Value::String(format!("{}({}) = 1", n.function, n.args.join(", ")))
        }
        Place::Cost(_) => 1.into(),
        _ => return Vec::new(),
    };
    vec![Fix::new(
        "Use a value below 2^31 - 1".to_string(),
        Placeholder,
        vec![Op::replace(e.pointer.clone(), value).placeholder("a value below 2^31 - 1")],
    )]
}
