//! The search's fallback for an action whose precondition's normal form explodes (typically a
//! `forall` over atoms an action changes: each object doubles the disjuncts): each quantified entry
//! of the precondition becomes a hidden derived predicate over the parameters it mentions, as Fast
//! Downward's translator compiles universal conditions into axioms. A universal entry `φ` becomes
//! `not R(..)` with the rule `R(..) :- not φ`, whose existential the rule binds by grounding; an
//! existential one becomes `R(..)` with `R(..) :- φ`. The model's meaning is unchanged, so the plan
//! is validated on the model as written. Knows nothing of search.

use crate::model::formula::{Derived, Formula};
use crate::model::{Literal, Model, Param};

/// The hidden predicate of entry `j` of action `action`'s preconditions: not a PDDL name, so it
/// can meet no name of the model.
fn rule_name(action: &str, j: usize) -> String {
    format!("{action}/precondition-{j}")
}

/// Whether action `i` has a precondition entry with a quantifier (what [`as_rules`] compiles).
pub(crate) fn applies(model: &Model, i: usize) -> bool {
    model.actions[i]
        .precondition_formulas
        .iter()
        .any(has_quantifier)
}

/// Whether `f` holds a `forall` or an `exists`.
pub(crate) fn has_quantifier(f: &Formula) -> bool {
    match f {
        Formula::Lit(_) => false,
        Formula::And(v) | Formula::Or(v) => v.iter().any(has_quantifier),
        Formula::Not(x) => has_quantifier(x),
        Formula::Imply(a, b) => has_quantifier(a) || has_quantifier(b),
        Formula::Exists(..) | Formula::Forall(..) => true,
    }
}

/// Whether `f`, read `positive`ly, holds a universal quantifier (a `forall`, or a negated `exists`).
fn has_universal(f: &Formula, positive: bool) -> bool {
    match f {
        Formula::Lit(_) => false,
        Formula::And(v) | Formula::Or(v) => v.iter().any(|x| has_universal(x, positive)),
        Formula::Not(x) => has_universal(x, !positive),
        Formula::Imply(a, b) => has_universal(a, !positive) || has_universal(b, positive),
        Formula::Exists(_, x) | Formula::Forall(_, x) => {
            matches!(f, Formula::Forall(..)) == positive || has_universal(x, positive)
        }
    }
}

/// The action's parameters `f` mentions free (not under a quantifier of the same name), in order.
fn free_params(f: &Formula, params: &[Param]) -> Vec<usize> {
    fn walk(f: &Formula, bound: &mut Vec<String>, params: &[Param], used: &mut [bool]) {
        match f {
            Formula::Lit(l) => {
                for a in &l.args {
                    if !bound.contains(a) {
                        if let Some(k) = params.iter().position(|p| &p.name == a) {
                            used[k] = true;
                        }
                    }
                }
            }
            Formula::And(v) | Formula::Or(v) => v.iter().for_each(|x| walk(x, bound, params, used)),
            Formula::Not(x) => walk(x, bound, params, used),
            Formula::Imply(a, b) => {
                walk(a, bound, params, used);
                walk(b, bound, params, used);
            }
            Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
                let n = bound.len();
                bound.extend(ps.iter().map(|p| p.name.clone()));
                walk(x, bound, params, used);
                bound.truncate(n);
            }
        }
    }
    let mut used = vec![false; params.len()];
    walk(f, &mut Vec::new(), params, &mut used);
    (0..params.len()).filter(|&k| used[k]).collect()
}

/// `model` with each quantified precondition entry of action `i` replaced by a hidden derived atom
/// and its rule (see the module).
pub(crate) fn as_rules(model: &Model, i: usize) -> Model {
    let mut m = model.clone();
    let action = &model.actions[i];
    let mut formulas = action.precondition_formulas.clone();
    for (j, f) in formulas.iter_mut().enumerate() {
        if !has_quantifier(f) {
            continue;
        }
        let free = free_params(f, &action.params);
        let params: Vec<Param> = free.iter().map(|&k| action.params[k].clone()).collect();
        let names: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
        let args: Vec<&str> = names.iter().map(String::as_str).collect();
        let name = rule_name(&action.name, j);
        let universal = has_universal(f, true);
        let body = if universal {
            Formula::Not(Box::new(f.clone()))
        } else {
            f.clone()
        };
        m.derived.push(Derived {
            name: name.clone(),
            params,
            formula: body,
        });
        *f = Formula::Lit(if universal {
            Literal::neg(name, &args)
        } else {
            Literal::pos(name, &args)
        });
    }
    m.actions[i].precondition_formulas = formulas;
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(pre: &str) -> Model {
        let json = format!(
            r#"{{"domain": "d", "types": ["R", "F"], "predicates": ["in(f: F, r: R)", "cooked(f: F)", "hot(r: R)"],
  "actions": [{{"signature": "cook(r: R)", "preconditions": ["hot(r)", "{pre}"], "effects": ["hot(r)"]}}],
  "problem": {{"name": "p", "objects": ["r1: R", "f1: F"], "init": [], "goal": ["hot(r1)"]}}}}"#
        );
        crate::model::read_model(&json).model.unwrap()
    }

    #[test]
    fn a_universal_entry_becomes_a_negated_rule_over_the_parameters_it_uses() {
        let m = model("forall(f: F): imply(in(f, r), not cooked(f))");
        assert!(applies(&m, 0));
        let r = as_rules(&m, 0);
        assert!(!applies(&r, 0));
        assert_eq!(r.derived.len(), 1);
        let d = &r.derived[0];
        assert_eq!(d.name, "cook/precondition-0");
        assert_eq!(d.params.len(), 1);
        assert_eq!(
            d.formula.to_string(),
            "not(forall(f: F): imply(in(f, r), not cooked(f)))"
        );
        assert_eq!(
            r.actions[0].precondition_formulas[0].to_string(),
            "not cook/precondition-0(r)"
        );
    }

    #[test]
    fn an_existential_entry_becomes_a_rule_and_a_shadowed_name_is_not_free() {
        let m = model("exists(r: R): in(f1, r)");
        let r = as_rules(&m, 0);
        let d = &r.derived[0];
        assert!(d.params.is_empty(), "{d:?}");
        assert_eq!(
            r.actions[0].precondition_formulas[0].to_string(),
            "cook/precondition-0()"
        );
    }
}
