//! The strata of a model's derived predicates (PDDL 2.2): the order in which their rules can be
//! evaluated, or the rule that makes them unstratifiable (a predicate defined through its own
//! negation). One computation, read by the checks (which report it) and the plan validator (which
//! evaluates by it).
//!
//! A rule depends on each derived predicate its body mentions, with the polarity the body gives it
//! (`not` and the condition of an `imply` flip it; quantifiers keep it). Its stratum is at least
//! that of every predicate it uses positively, and above that of every one it uses negatively.

use super::formula::{Derived, Formula};
use std::collections::{HashMap, HashSet};

/// Why the rules have no strata: rule `rule` (its position) uses `negated` negatively, and
/// `negated` depends, through the rules, on the rule's own predicate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unstratified {
    pub rule: usize,
    pub negated: String,
}

/// The rules by stratum (positions, lowest stratum first), or why there are none.
pub fn stratify(rules: &[Derived]) -> Result<Vec<Vec<usize>>, Unstratified> {
    let derived: HashSet<&str> = rules.iter().map(|d| d.name.as_str()).collect();
    let mut level: HashMap<&str, usize> = derived.iter().map(|d| (*d, 0)).collect();
    let uses: Vec<Vec<(&str, bool)>> = rules
        .iter()
        .map(|r| {
            let mut u = Vec::new();
            polarities(&r.formula, true, &mut u);
            u.retain(|(p, _)| derived.contains(p));
            u
        })
        .collect();
    let limit = derived.len();
    loop {
        let mut changed = false;
        for (r, u) in rules.iter().zip(&uses) {
            for &(p, positive) in u {
                let need = level[p] + usize::from(!positive);
                if level[r.name.as_str()] < need {
                    if need > limit {
                        return Err(culprit(rules, &uses));
                    }
                    level.insert(&r.name, need);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let top = level.values().copied().max().unwrap_or(0);
    let mut strata = vec![Vec::new(); top + 1];
    for (i, r) in rules.iter().enumerate() {
        strata[level[r.name.as_str()]].push(i);
    }
    Ok(strata)
}

/// The first rule that negates a predicate depending (through any rules) on the rule's head.
/// Called only when the levels grew past every possible stratum, so such a rule exists.
fn culprit(rules: &[Derived], uses: &[Vec<(&str, bool)>]) -> Unstratified {
    let mut deps: HashMap<&str, Vec<&str>> = HashMap::new();
    for (r, u) in rules.iter().zip(uses) {
        deps.entry(r.name.as_str())
            .or_default()
            .extend(u.iter().map(|(p, _)| *p));
    }
    let reaches = |from: &str, to: &str| {
        let mut seen: HashSet<&str> = HashSet::new();
        let mut stack = vec![from];
        while let Some(p) = stack.pop() {
            if p == to {
                return true;
            }
            if seen.insert(p) {
                stack.extend(deps.get(p).into_iter().flatten());
            }
        }
        false
    };
    for (i, (r, u)) in rules.iter().zip(uses).enumerate() {
        if let Some((p, _)) = u.iter().find(|(p, pos)| !pos && reaches(p, &r.name)) {
            return Unstratified {
                rule: i,
                negated: p.to_string(),
            };
        }
    }
    // Not reached: levels only grow past the number of predicates around a negated cycle.
    Unstratified {
        rule: 0,
        negated: rules.first().map(|r| r.name.clone()).unwrap_or_default(),
    }
}

/// What a formula mentions, with polarity (`true`: positive).
fn polarities<'f>(f: &'f Formula, positive: bool, out: &mut Vec<(&'f str, bool)>) {
    match f {
        Formula::Lit(l) => out.push((&l.predicate, positive != l.negated)),
        Formula::And(v) | Formula::Or(v) => v.iter().for_each(|g| polarities(g, positive, out)),
        Formula::Not(g) => polarities(g, !positive, out),
        Formula::Imply(a, b) => {
            polarities(a, !positive, out);
            polarities(b, positive, out);
        }
        Formula::Exists(_, g) | Formula::Forall(_, g) => polarities(g, positive, out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::formula_syntax::parse_formula;

    fn rule(name: &str, body: &str) -> Derived {
        Derived {
            name: name.into(),
            params: Vec::new(),
            formula: parse_formula(body).unwrap(),
        }
    }

    #[test]
    fn negation_of_a_lower_stratum_is_fine() {
        let rules = [rule("b", "not a()"), rule("a", "p()"), rule("c", "b()")];
        assert_eq!(stratify(&rules).unwrap(), vec![vec![1], vec![0, 2]]);
    }

    #[test]
    fn a_predicate_through_its_own_negation_names_the_negating_rule() {
        // a <- not b, b <- a: a depends on its own negation through b.
        let rules = [rule("c", "p()"), rule("b", "a()"), rule("a", "not b()")];
        assert_eq!(
            stratify(&rules),
            Err(Unstratified {
                rule: 2,
                negated: "b".into()
            })
        );
        let rules = [rule("a", "imply(a(), p())")];
        assert_eq!(
            stratify(&rules),
            Err(Unstratified {
                rule: 0,
                negated: "a".into()
            })
        );
    }
}
