//! A goal beyond literals (`and`, `or`, `not`, `imply`, `exists`, `forall`, derived predicates)
//! put into the other side's vocabulary, so both sides test the same goal: predicates and objects
//! by the alignment (each predicate's arguments in its order there), quantified variables' types by
//! the aligned types, bound variables as they are.

use super::order::{placed, Orders};
use crate::model::{Formula, Literal, Param, EQUALITY};
use std::collections::{BTreeMap, HashMap};

/// A predicate's name in the other vocabulary, and where its arguments go there.
pub(super) type Predicates<'a> = (&'a HashMap<String, String>, &'a Orders);

/// What a goal formula needs and the alignment does not give: a predicate or a type.
#[derive(Debug, PartialEq, Eq)]
pub(super) enum Missing {
    Predicate(String),
    Type(String),
}

/// `f` in the other vocabulary: predicates (and their arguments' order) by `preds`, free object
/// names by `objs`, the types of
/// quantified variables by `ty`. `Err` is the first name without a counterpart (dropping a
/// literal inside `or` or `not` would change what the goal says, so nothing is dropped).
pub(super) fn translate_goal(
    f: &Formula,
    preds: Predicates,
    objs: &BTreeMap<String, String>,
    ty: &dyn Fn(&str) -> Option<String>,
) -> Result<Formula, Missing> {
    let mut bound = Vec::new();
    walk(f, preds, objs, ty, &mut bound)
}

fn walk(
    f: &Formula,
    preds: Predicates,
    objs: &BTreeMap<String, String>,
    ty: &dyn Fn(&str) -> Option<String>,
    bound: &mut Vec<String>,
) -> Result<Formula, Missing> {
    let all = |fs: &[Formula], bound: &mut Vec<String>| -> Result<Vec<Formula>, Missing> {
        fs.iter().map(|g| walk(g, preds, objs, ty, bound)).collect()
    };
    Ok(match f {
        Formula::Lit(l) => Formula::Lit(literal(l, preds, objs, bound)?),
        Formula::And(fs) => Formula::And(all(fs, bound)?),
        Formula::Or(fs) => Formula::Or(all(fs, bound)?),
        Formula::Not(g) => Formula::Not(Box::new(walk(g, preds, objs, ty, bound)?)),
        Formula::Imply(a, b) => Formula::Imply(
            Box::new(walk(a, preds, objs, ty, bound)?),
            Box::new(walk(b, preds, objs, ty, bound)?),
        ),
        Formula::Exists(ps, g) | Formula::Forall(ps, g) => {
            let params = ps
                .iter()
                .map(|p| {
                    let types = p
                        .types
                        .iter()
                        .map(|t| ty(t).ok_or_else(|| Missing::Type(t.clone())))
                        .collect::<Result<Vec<_>, _>>()?;
                    Ok(Param {
                        name: p.name.clone(),
                        types,
                    })
                })
                .collect::<Result<Vec<_>, Missing>>()?;
            let depth = bound.len();
            bound.extend(ps.iter().map(|p| p.name.clone()));
            let body = walk(g, preds, objs, ty, bound);
            bound.truncate(depth);
            let body = Box::new(body?);
            match f {
                Formula::Exists(..) => Formula::Exists(params, body),
                _ => Formula::Forall(params, body),
            }
        }
    })
}

fn literal(
    l: &Literal,
    preds: Predicates,
    objs: &BTreeMap<String, String>,
    bound: &[String],
) -> Result<Literal, Missing> {
    let (preds, orders) = preds;
    let predicate = if l.predicate == EQUALITY {
        l.predicate.clone()
    } else {
        preds
            .get(&l.predicate)
            .cloned()
            .ok_or_else(|| Missing::Predicate(l.predicate.clone()))?
    };
    let args: Vec<String> = l
        .args
        .iter()
        .map(|a| {
            if bound.contains(a) {
                a.clone()
            } else {
                objs.get(a).cloned().unwrap_or_else(|| a.clone())
            }
        })
        .collect();
    Ok(Literal {
        negated: l.negated,
        args: placed(&args, orders.get(&l.predicate)),
        predicate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quantified_goal_keeps_its_variables_and_renames_the_rest() {
        let f = crate::model::formula_syntax::parse_formula(
            "forall(b: block): or(on_table(b), on(b, a), not(b = a))",
        );
        let Ok(f) = f else { panic!("{f:?}") };
        let preds: HashMap<String, String> = [("on_table", "ontable"), ("on", "on-top")]
            .into_iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        // An object named like the variable: the variable stays a variable.
        let objs: BTreeMap<String, String> = [("a", "block1"), ("b", "block2")]
            .into_iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        let ty = |t: &str| (t == "block").then(|| "BLOCK".to_string());
        let g = translate_goal(&f, (&preds, &Orders::new()), &objs, &ty).unwrap();
        assert_eq!(
            g.to_string(),
            "forall(b: BLOCK): or(ontable(b), on-top(b, block1), b != block1)"
        );
        // `on` takes its arguments the other way round there.
        let swapped: Orders = [("on".to_string(), vec![1, 0])].into_iter().collect();
        let g = translate_goal(&f, (&preds, &swapped), &objs, &ty).unwrap();
        assert_eq!(
            g.to_string(),
            "forall(b: BLOCK): or(ontable(b), on-top(block1, b), b != block1)"
        );
        let none: HashMap<String, String> = HashMap::new();
        assert_eq!(
            translate_goal(&f, (&none, &Orders::new()), &objs, &ty),
            Err(Missing::Predicate("on_table".into()))
        );
        let no_type = |_: &str| None;
        assert_eq!(
            translate_goal(&f, (&preds, &Orders::new()), &objs, &no_type),
            Err(Missing::Type("block".into()))
        );
    }
}
