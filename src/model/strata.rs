//! The strata of a model's derived predicates (PDDL 2.2): the order in which their rules can be
//! evaluated, or the rule that makes them unstratifiable (a predicate defined through its own
//! negation). One computation, read by the checks (which report it) and the plan validator (which
//! evaluates by it).
//!
//! A rule depends on each derived predicate its body mentions, with the polarity the body gives it
//! (`not` and the condition of an `imply` flip it; quantifiers keep it). Its stratum is at least
//! that of every predicate it uses positively, and above that of every one it uses negatively
//! ([`Rule::Pddl`], PDDL 2.2's rule, by which the plan validator evaluates).
//!
//! Fast Downward's translator is stricter ([`Rule::FastDownward`], what the checks require): it
//! compiles a universal condition of a rule's body (`forall`, or `exists` under a negation) into
//! the negation of a new rule, so every derived predicate read inside one counts as read negated
//! (`good(r) <- or(at(r), forall(s: ROOM): good(s))` is "not stratifiable" there).

use super::formula::{Derived, Formula};
use std::collections::{HashMap, HashSet};

/// Which reading of a rule's body decides its strata.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// PDDL 2.2: only a negated use must come from a lower stratum.
    Pddl,
    /// Fast Downward: a use inside a universal condition must as well.
    FastDownward,
}

/// Why the rules have no strata: rule `rule` (its position) uses `through` negatively (or, when
/// `universal`, inside a universal condition), and `through` depends, through the rules, on the
/// rule's own predicate (or is it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unstratified {
    pub rule: usize,
    pub through: String,
    pub universal: bool,
}

/// A derived predicate a body reads: whether it must come from a lower stratum, and why.
#[derive(Clone, Copy, Debug)]
struct Use<'f> {
    pred: &'f str,
    negated: bool,
    universal: bool,
}

impl Use<'_> {
    fn strict(self, rule: Rule) -> bool {
        self.negated || (rule == Rule::FastDownward && self.universal)
    }
}

/// The rules by stratum (positions, lowest stratum first), or why there are none.
pub fn stratify(rules: &[Derived], rule: Rule) -> Result<Vec<Vec<usize>>, Unstratified> {
    let derived: HashSet<&str> = rules.iter().map(|d| d.name.as_str()).collect();
    let mut level: HashMap<&str, usize> = derived.iter().map(|d| (*d, 0)).collect();
    let uses: Vec<Vec<Use>> = rules
        .iter()
        .map(|r| {
            let mut u = Vec::new();
            uses_of(&r.formula, true, false, &mut u);
            u.retain(|x| derived.contains(x.pred));
            u
        })
        .collect();
    let limit = derived.len();
    loop {
        let mut changed = false;
        for (r, u) in rules.iter().zip(&uses) {
            for x in u {
                let need = level[x.pred] + usize::from(x.strict(rule));
                if level[r.name.as_str()] < need {
                    if need > limit {
                        return Err(culprit(rules, &uses, rule));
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

/// The first rule with a strict use of a predicate depending (through any rules) on the rule's
/// head. Called only when the levels grew past every possible stratum, so such a rule exists.
fn culprit(rules: &[Derived], uses: &[Vec<Use>], rule: Rule) -> Unstratified {
    let mut deps: HashMap<&str, Vec<&str>> = HashMap::new();
    for (r, u) in rules.iter().zip(uses) {
        deps.entry(r.name.as_str())
            .or_default()
            .extend(u.iter().map(|x| x.pred));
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
        if let Some(x) = u
            .iter()
            .find(|x| x.strict(rule) && reaches(x.pred, &r.name))
        {
            return Unstratified {
                rule: i,
                through: x.pred.to_string(),
                universal: !x.negated,
            };
        }
    }
    // Not reached: levels only grow past the number of predicates around a strict cycle.
    Unstratified {
        rule: 0,
        through: rules.first().map(|r| r.name.clone()).unwrap_or_default(),
        universal: false,
    }
}

/// What a formula reads: each literal with its polarity (`positive`: the context's) and whether it
/// lies inside a universal condition (`forall` read positively, `exists` read negatively).
fn uses_of<'f>(f: &'f Formula, positive: bool, universal: bool, out: &mut Vec<Use<'f>>) {
    match f {
        Formula::Lit(l) => out.push(Use {
            pred: &l.predicate,
            negated: positive == l.negated,
            universal,
        }),
        Formula::And(v) | Formula::Or(v) => {
            v.iter().for_each(|g| uses_of(g, positive, universal, out))
        }
        Formula::Not(g) => uses_of(g, !positive, universal, out),
        Formula::Imply(a, b) => {
            uses_of(a, !positive, universal, out);
            uses_of(b, positive, universal, out);
        }
        Formula::Forall(_, g) => uses_of(g, positive, universal || positive, out),
        Formula::Exists(_, g) => uses_of(g, positive, universal || !positive, out),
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
        for r in [Rule::Pddl, Rule::FastDownward] {
            assert_eq!(stratify(&rules, r).unwrap(), vec![vec![1], vec![0, 2]]);
        }
    }

    #[test]
    fn a_predicate_through_its_own_negation_names_the_negating_rule() {
        // a <- not b, b <- a: a depends on its own negation through b.
        let rules = [rule("c", "p()"), rule("b", "a()"), rule("a", "not b()")];
        assert_eq!(
            stratify(&rules, Rule::Pddl),
            Err(Unstratified {
                rule: 2,
                through: "b".into(),
                universal: false
            })
        );
        let rules = [rule("a", "imply(a(), p())")];
        assert_eq!(
            stratify(&rules, Rule::FastDownward),
            Err(Unstratified {
                rule: 0,
                through: "a".into(),
                universal: false
            })
        );
    }

    #[test]
    fn recursion_through_forall_is_pddl_but_not_fast_downward() {
        let rules = [rule("good", "or(p(), forall(s: S): good())")];
        assert_eq!(stratify(&rules, Rule::Pddl).unwrap(), vec![vec![0]]);
        let fd = Err(Unstratified {
            rule: 0,
            through: "good".into(),
            universal: true,
        });
        assert_eq!(stratify(&rules, Rule::FastDownward), fd);
        // `not exists` is a universal condition too; `exists` read positively is not.
        let rules = [rule("good", "or(p(), not exists(s: S): not good())")];
        assert_eq!(stratify(&rules, Rule::FastDownward), fd);
        let rules = [rule("good", "or(p(), exists(s: S): good())")];
        assert!(stratify(&rules, Rule::FastDownward).is_ok());
    }
}
