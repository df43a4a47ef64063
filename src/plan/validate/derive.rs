//! Derived predicates for the validator (PDDL 2.2, stratified, closed world): the `:derived` rules
//! compiled to queries over numbered names and variable slots, and their least fixpoint in a state.
//! A query binds its variables from the atoms it reads (through the store's indices) rather than
//! trying every object; within a stratum, after a first full pass, a rule is evaluated again only
//! from the atoms the last round added (semi-naive). Independent of the planner's grounding
//! (`axioms`, `ground`): the validator is the check on the planner.

use super::atom_store::Store;
use crate::model::formula::Derived;
use crate::model::TypeTable;
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use rustc_hash::FxHashMap as HashMap;
use std::ops::Range;

/// A slot's value while it has none.
const FREE: u32 = u32::MAX;
/// An `and` is split into nested ones of at most this many conjuncts (its choices fit a `u64`).
const AND_WIDTH: usize = 64;

/// A ground atom, its names borrowed from the model.
pub(super) type Fact<'m> = (&'m str, Vec<&'m str>);

enum Term {
    Name(u32),
    Var(u32),
}

enum Node {
    Const(bool),
    /// `occ` numbers the atom's place in the rule (depth first), for the semi-naive seeds.
    Atom {
        pred: u32,
        args: Vec<Term>,
        negated: bool,
        occ: u32,
    },
    Eq(Term, Term, bool),
    And(Vec<Query>),
    Or(Vec<Query>),
    Not(Box<Query>),
    Imply(Box<Query>, Box<Query>),
    Exists(Vec<u32>, Box<Query>),
    Forall(Vec<u32>, Box<Query>),
}

struct Query {
    node: Node,
    /// The slots the query reads that it does not quantify itself, ascending.
    free: Vec<u32>,
    /// The atom places inside.
    occs: Range<u32>,
}

/// The objects a variable ranges over (its types), as a list and as a membership test.
struct Domain {
    objects: Vec<u32>,
    fits: Vec<bool>,
}

struct Rule {
    head: u32,
    /// The head's slots are `0..arity`.
    arity: usize,
    /// Each slot's domain.
    slots: Vec<u32>,
    body: Query,
    /// Atom places in the body whose predicate the rule's stratum defines, all reached through
    /// `and`, `or` and `exists` only: (place, predicate).
    seeds: Vec<(u32, u32)>,
    /// Predicates of the rule's stratum that the body reads elsewhere (under `forall`, `imply` or
    /// `not`): when one changes, the rule is evaluated in full.
    full_on: Vec<u32>,
}

pub(super) struct Derivation<'m> {
    names: Vec<&'m str>,
    ids: HashMap<&'m str, u32>,
    /// Names `0..objects` are the objects, in declaration order.
    objects: u32,
    preds: HashMap<(&'m str, usize), u32>,
    pred_names: Vec<&'m str>,
    domains: Vec<Domain>,
    strata: Vec<Vec<Rule>>,
}

mod compile;
mod solve;

use solve::{Env, GO};

impl<'m> Derivation<'m> {
    /// Compiles the rules, grouped by stratum (`strata` holds rule indices, lowest first).
    pub(super) fn new(
        rules: &'m [Derived],
        strata: &[Vec<usize>],
        objects: &[(&'m str, &'m str)],
        types: &TypeTable,
    ) -> Derivation<'m> {
        compile::derivation(rules, strata, objects, types)
    }

    /// The derived facts of the state `basic` (facts of derived predicates already in it count),
    /// stratum by stratum, each to its least fixpoint.
    pub(super) fn close<'a>(
        &self,
        basic: impl Iterator<Item = (&'a str, &'a [&'a str])>,
        guard: &Guard,
    ) -> Result<Vec<Fact<'m>>, StopReason> {
        if self.strata.iter().all(Vec::is_empty) {
            return Ok(Vec::new());
        }
        let mut store = Store::new(self.pred_names.len());
        let mut ids = Vec::new();
        for (p, args) in basic {
            // A fact no rule can read (its predicate or a name unknown to every rule) is left out.
            let Some(&pred) = self.preds.get(&(p, args.len())) else {
                continue;
            };
            ids.clear();
            ids.extend(args.iter().map_while(|a| self.ids.get(a).copied()));
            if ids.len() == args.len() {
                store.insert(pred, &ids);
            }
        }
        let first = store.len();
        let mut out = Vec::new();
        let mut changed = vec![false; self.pred_names.len()];
        for stratum in &self.strata {
            let start = store.len();
            for rule in stratum {
                stopped(guard)?;
                self.eval(rule, None, 0..0, &store, guard, &mut out)?;
                out.drain(..).for_each(|a| _ = store.insert(rule.head, &a));
            }
            let mut delta = start..store.len();
            while !delta.is_empty() {
                stopped(guard)?;
                changed.iter_mut().for_each(|c| *c = false);
                store
                    .atoms(delta.clone())
                    .for_each(|(p, _)| changed[p as usize] = true);
                for rule in stratum {
                    if rule.full_on.iter().any(|&p| changed[p as usize]) {
                        self.eval(rule, None, 0..0, &store, guard, &mut out)?;
                    } else {
                        for &(occ, p) in &rule.seeds {
                            if changed[p as usize] {
                                let d = delta.clone();
                                self.eval(rule, Some(occ), d, &store, guard, &mut out)?;
                            }
                        }
                    }
                    out.drain(..).for_each(|a| _ = store.insert(rule.head, &a));
                }
                delta = delta.end..store.len();
            }
        }
        let facts = store.atoms(first..store.len()).map(|(p, args)| {
            let names = args.iter().map(|&a| self.names[a as usize]).collect();
            (self.pred_names[p as usize], names)
        });
        Ok(facts.collect())
    }

    /// Adds to `out` the rule's head facts that are not in the store yet (the seed: an atom place
    /// read only in the atoms numbered in `delta`).
    fn eval(
        &self,
        rule: &Rule,
        seed: Option<u32>,
        delta: Range<u32>,
        store: &Store,
        guard: &Guard,
        out: &mut Vec<Vec<u32>>,
    ) -> Result<(), StopReason> {
        let mut e = Env::new(&rule.slots, store, seed, delta, guard);
        let head: Vec<u32> = (0u32..).take(rule.arity).collect();
        _ = self.solve(&rule.body, &mut e, &mut |e| {
            self.each(&head, e, &mut |e| {
                let args = &e.b[..rule.arity];
                if e.store.find(rule.head, args).is_none() {
                    out.push(args.to_vec());
                }
                GO
            })
        });
        e.stopped().map_or(Ok(()), Err)
    }
}

fn stopped(guard: &Guard) -> Result<(), StopReason> {
    guard.check_now().map_or(Ok(()), Err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pddl::{import, Source};
    use crate::plan::limits::Limits;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    use std::time::Instant;

    /// `big(x, y, z)` holds for every triple of objects: `n`^3 facts from one rule.
    fn big(n: usize) -> crate::model::Model {
        let domain = "(define (domain d) (:requirements :adl :derived-predicates) (:types t)
          (:predicates (p ?x - t) (big ?x ?y ?z - t))
          (:derived (big ?x ?y ?z - t) (not (p ?x))))";
        let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
        let problem = format!(
            "(define (problem p) (:domain d) (:objects {} - t) (:init) (:goal (and)))",
            objects.join(" ")
        );
        let d = Source::new("d.pddl", domain);
        match import(&d, Some(&Source::new("p.pddl", problem))) {
            Ok(i) => i.model,
            Err(e) => panic!("{e}"),
        }
    }

    fn eval(m: &crate::model::Model, limits: &Limits) -> (Result<(), StopReason>, usize) {
        let objects: Vec<(&str, &str)> = (m.problem.objects.iter())
            .map(|o| (o.name.as_str(), o.ty_or_object()))
            .collect();
        let d = Derivation::new(&m.derived, &[vec![0]], &objects, &TypeTable::new(&m.types));
        let guard = Guard::new(limits, Instant::now());
        let store = Store::new(d.pred_names.len());
        let mut out = Vec::new();
        let r = d.eval(&d.strata[0][0], None, 0..0, &store, &guard, &mut out);
        (r, out.len())
    }

    #[test]
    fn a_rule_is_evaluated_in_full_within_the_limits_and_stops_when_cancelled() {
        assert_eq!(eval(&big(8), &Limits::default()), (Ok(()), 512));
        let limits = Limits {
            cancel: Some(Arc::new(AtomicBool::new(true))),
            ..Limits::default()
        };
        let (r, n) = eval(&big(40), &limits);
        assert_eq!(r, Err(StopReason::Cancelled));
        assert!(
            n < 40 * 40 * 40,
            "the search went on after the cancel ({n} facts)"
        );
    }
}
