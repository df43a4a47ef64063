//! The strata of a model's derived predicates (PDDL 2.2): the order in which their rules can be
//! evaluated, or the rule that makes them unstratifiable (a predicate defined through its own
//! negation). One computation ([`levels`], over a dependency graph), read by the checks (which
//! report it), the plan validator (which evaluates by it) and the compiled task's axioms.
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
use std::collections::HashMap;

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
    let mut node: HashMap<&str, usize> = HashMap::new();
    for r in rules {
        let n = node.len();
        node.entry(r.name.as_str()).or_insert(n);
    }
    let uses: Vec<Vec<Use>> = rules
        .iter()
        .map(|r| {
            let mut u = Vec::new();
            uses_of(&r.formula, true, false, &mut u);
            u.retain(|x| node.contains_key(x.pred));
            u
        })
        .collect();
    let heads: Vec<usize> = rules.iter().map(|r| node[r.name.as_str()]).collect();
    let bodies: Vec<Vec<Dep>> = uses
        .iter()
        .map(|u| {
            u.iter()
                .map(|x| Dep {
                    node: node[x.pred],
                    strict: x.strict(rule),
                })
                .collect()
        })
        .collect();
    let level = levels(&heads, &bodies, node.len()).map_err(|c| {
        let x = uses[c.rule][c.dep];
        Unstratified {
            rule: c.rule,
            through: x.pred.to_string(),
            universal: !x.negated,
        }
    })?;
    let top = level.iter().copied().max().unwrap_or(0);
    let mut strata = vec![Vec::new(); top + 1];
    for (i, &l) in level.iter().enumerate() {
        strata[l].push(i);
    }
    Ok(strata)
}

/// A node (a derived predicate) that a rule's body uses: whether it must come from a lower
/// stratum (a negated use, or one the reading counts as such).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dep {
    pub node: usize,
    pub strict: bool,
}

/// Why a dependency graph has no strata: use `dep` (its position in the body) of rule `rule` is
/// strict, of a node that depends, through the rules, on the rule's own head (or is it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cycle {
    pub rule: usize,
    pub dep: usize,
}

/// The stratifier every reader of derived predicates shares (the checks and the plan validator over
/// the model's rules, the compiled task's axioms): the stratum of each rule of a dependency graph
/// over `nodes` nodes, where rule `i` defines node `heads[i]` from the uses `bodies[i]`. A rule's
/// stratum is at least that of every node it uses and above that of every one it uses strictly; a
/// node no rule defines is at stratum 0. The error names the first rule whose strict use closes a
/// cycle.
pub fn levels(heads: &[usize], bodies: &[Vec<Dep>], nodes: usize) -> Result<Vec<usize>, Cycle> {
    let mut level = vec![0usize; nodes];
    let mut defined = vec![false; nodes];
    heads.iter().for_each(|&h| defined[h] = true);
    // Without a strict cycle no stratum exceeds the number of defined nodes.
    let limit = defined.iter().filter(|&&d| d).count();
    loop {
        let mut changed = false;
        for (&h, body) in heads.iter().zip(bodies) {
            for d in body {
                let need = level[d.node] + usize::from(d.strict);
                if level[h] < need {
                    if need > limit {
                        return Err(cycle(heads, bodies, nodes));
                    }
                    level[h] = need;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Ok(heads.iter().map(|&h| level[h]).collect())
}

/// The first rule with a strict use of a node depending (through any rules) on the rule's head.
/// Called only when the levels grew past every possible stratum, so such a rule exists.
fn cycle(heads: &[usize], bodies: &[Vec<Dep>], nodes: usize) -> Cycle {
    let mut deps: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (&h, body) in heads.iter().zip(bodies) {
        deps[h].extend(body.iter().map(|d| d.node));
    }
    let reaches = |from: usize, to: usize| {
        let mut seen = vec![false; nodes];
        let mut stack = vec![from];
        while let Some(p) = stack.pop() {
            if p == to {
                return true;
            }
            if !std::mem::replace(&mut seen[p], true) {
                stack.extend(&deps[p]);
            }
        }
        false
    };
    for (rule, (&h, body)) in heads.iter().zip(bodies).enumerate() {
        if let Some(dep) = body.iter().position(|d| d.strict && reaches(d.node, h)) {
            return Cycle { rule, dep };
        }
    }
    // Not reached: levels only grow past the number of nodes around a strict cycle.
    Cycle { rule: 0, dep: 0 }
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

    /// The shared stratifier over a graph: a node no rule defines is at stratum 0, a strict use
    /// lifts the user above it, and a strict cycle names the first rule and use that close it.
    #[test]
    fn the_graph_stratifier_orders_rules_and_names_a_strict_cycle() {
        let dep = |node: usize, strict: bool| Dep { node, strict };
        // Node 3 is no rule's head; rule 0 (node 0) uses 3 strictly, rule 1 (node 1) uses 0 strictly.
        let heads = [0, 1, 2];
        let bodies = [vec![dep(3, true)], vec![dep(0, true)], vec![dep(1, false)]];
        assert_eq!(levels(&heads, &bodies, 4), Ok(vec![1, 2, 2]));
        // 0 <- not 1, 1 <- 0: the strict use 1 of rule 0 closes the cycle.
        let heads = [1, 0];
        let bodies = [vec![dep(0, false)], vec![dep(2, false), dep(1, true)]];
        assert_eq!(levels(&heads, &bodies, 3), Err(Cycle { rule: 1, dep: 1 }));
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
