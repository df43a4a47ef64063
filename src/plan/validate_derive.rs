//! Derived predicates for the validator (PDDL 2.2, stratified, closed world): the `:derived` rules
//! compiled to queries over numbered names and variable slots, and their least fixpoint in a state.
//! A query binds its variables from the atoms it reads (through the store's indices) rather than
//! trying every object; within a stratum, after a first full pass, a rule is evaluated again only
//! from the atoms the last round added (semi-naive). Independent of the planner's grounding
//! (`axioms`, `ground`): the validator is the check on the planner.

use super::validate_store::Store;
use super::{Guard, StopReason};
use crate::model::formula::Derived;
use crate::model::TypeTable;
use rustc_hash::FxHashMap as HashMap;
use std::ops::{ControlFlow, Range};

type Flow = ControlFlow<()>;
const GO: Flow = ControlFlow::Continue(());
const STOP: Flow = ControlFlow::Break(());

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

/// The evaluation of one rule: the slots' values, and the seed (an atom place read only in the
/// atoms numbered in `delta`).
struct Env<'s> {
    b: Vec<u32>,
    slots: &'s [u32],
    store: &'s Store,
    seed: Option<u32>,
    delta: Range<u32>,
}

impl Env<'_> {
    fn value(&self, t: &Term) -> u32 {
        match t {
            Term::Name(n) => *n,
            Term::Var(s) => self.b[*s as usize],
        }
    }
    fn bound(&self, q: &Query) -> bool {
        q.free.iter().all(|&s| self.b[s as usize] != FREE)
    }
    /// The atom range a place reads.
    fn range(&self, occ: u32) -> Range<u32> {
        if self.seed == Some(occ) {
            self.delta.clone()
        } else {
            0..u32::MAX
        }
    }
    /// A child of an `or` on the seed's path that does not hold the seed is not searched: a new
    /// fact found from this seed uses the seed's atom.
    fn skips(&self, parent: &Query, child: &Query) -> bool {
        self.seed
            .is_some_and(|o| parent.occs.contains(&o) && !child.occs.contains(&o))
    }
}

mod compile;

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
                self.eval(rule, None, 0..0, &store, &mut out);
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
                        self.eval(rule, None, 0..0, &store, &mut out);
                    } else {
                        for &(occ, p) in &rule.seeds {
                            if changed[p as usize] {
                                self.eval(rule, Some(occ), delta.clone(), &store, &mut out);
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

    /// Adds to `out` the rule's head facts that are not in the store yet.
    fn eval(
        &self,
        rule: &Rule,
        seed: Option<u32>,
        delta: Range<u32>,
        store: &Store,
        out: &mut Vec<Vec<u32>>,
    ) {
        let mut e = Env {
            b: vec![FREE; rule.slots.len()],
            slots: &rule.slots,
            store,
            seed,
            delta,
        };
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
    }

    /// Calls `k` with every extension of the slots that makes `q` true for every value of the
    /// slots it still leaves free (an `or` whose true branch does not mention a slot leaves it
    /// free), each in the slots' domains; `k` can stop the search. The slots are as before on return.
    fn solve(&self, q: &Query, e: &mut Env, k: &mut dyn FnMut(&mut Env) -> Flow) -> Flow {
        let bound = e.bound(q);
        match &q.node {
            Node::Atom {
                pred,
                args,
                negated: false,
                occ,
            } => self.atom(*pred, args, *occ, e, k),
            Node::Eq(a, b, false) if !bound => self.equal(a, b, e, k),
            Node::Exists(vars, body) if !bound => self.solve(body, e, &mut |e| {
                if self.witnessed(vars, e) {
                    k(e)
                } else {
                    GO
                }
            }),
            Node::And(v) if !bound => self.and(v, 0, e, k),
            Node::Or(v) if !bound => {
                for c in v {
                    if !e.skips(q, c) {
                        self.solve(c, e, k)?;
                    }
                }
                GO
            }
            _ if bound => {
                if self.check(q, e) {
                    k(e)
                } else {
                    GO
                }
            }
            // `not`, `imply`, `forall`, a negated atom or `=`: the free slots are tried in turn.
            _ => self.each(&q.free, e, &mut |e| {
                if self.check(q, e) {
                    k(e)
                } else {
                    GO
                }
            }),
        }
    }

    /// Whether `q` holds; every slot it reads is set.
    fn check(&self, q: &Query, e: &mut Env) -> bool {
        match &q.node {
            Node::Const(t) => *t,
            Node::Atom {
                pred,
                args,
                negated: true,
                ..
            } => {
                let args: Vec<u32> = args.iter().map(|t| e.value(t)).collect();
                e.store.find(*pred, &args).is_none()
            }
            Node::Atom { .. } => self.solve(q, e, &mut |_| STOP).is_break(),
            Node::Exists(vars, body) => self
                .solve(body, e, &mut |e| {
                    if self.witnessed(vars, e) {
                        STOP
                    } else {
                        GO
                    }
                })
                .is_break(),
            Node::Eq(a, b, negated) => (e.value(a) == e.value(b)) != *negated,
            Node::And(v) => v.iter().all(|c| self.check(c, e)),
            Node::Or(v) => v.iter().any(|c| !e.skips(q, c) && self.check(c, e)),
            Node::Not(g) => !self.check(g, e),
            Node::Imply(a, b) => !self.check(a, e) || self.check(b, e),
            Node::Forall(vars, body) => self
                .each(vars, e, &mut |e| {
                    if self.check(body, e) {
                        GO
                    } else {
                        STOP
                    }
                })
                .is_continue(),
        }
    }

    /// The conjuncts not in `done`, the cheapest first (by the bindings so far).
    fn and(
        &self,
        v: &[Query],
        done: u64,
        e: &mut Env,
        k: &mut dyn FnMut(&mut Env) -> Flow,
    ) -> Flow {
        let next = (0..v.len())
            .filter(|&i| done & (1 << i) == 0)
            .min_by_key(|&i| self.cost(&v[i], e));
        match next {
            None => k(e),
            Some(i) => self.solve(&v[i], e, &mut |e| self.and(v, done | (1 << i), e, k)),
        }
    }

    /// About how many bindings solving `q` first would try: checks first, then the atom with the
    /// fewest matching atoms, and slots tried in turn last.
    fn cost(&self, q: &Query, e: &Env) -> u64 {
        if e.bound(q) {
            return u64::from(!matches!(
                q.node,
                Node::Atom { .. } | Node::Eq(..) | Node::Const(_)
            ));
        }
        match &q.node {
            Node::Atom {
                pred,
                args,
                negated: false,
                occ,
            } => {
                let range = e.range(*occ);
                let mut n = e.store.candidates(*pred, None, &range).len();
                for (pos, t) in (0u32..).zip(args) {
                    let v = e.value(t);
                    if v != FREE {
                        n = n.min(e.store.candidates(*pred, Some((pos, v)), &range).len());
                    }
                }
                2 + n as u64
            }
            Node::Eq(a, b, false) => match (e.value(a), e.value(b)) {
                (FREE, FREE) => 2 + self.domain_size(a, e),
                _ => 2,
            },
            Node::And(v) => v.iter().map(|c| self.cost(c, e)).min().unwrap_or(0),
            Node::Or(v) => v
                .iter()
                .filter(|c| !e.skips(q, c))
                .fold(0u64, |n, c| n.saturating_add(self.cost(c, e))),
            Node::Exists(_, body) => self.cost(body, e),
            _ => q
                .free
                .iter()
                .filter(|&&s| e.b[s as usize] == FREE)
                .fold(1u64 << 40, |n, &s| {
                    let d = &self.domains[e.slots[s as usize] as usize];
                    n.saturating_mul(d.objects.len().max(1) as u64)
                }),
        }
    }

    fn domain_size(&self, t: &Term, e: &Env) -> u64 {
        match t {
            Term::Var(s) => self.domains[e.slots[*s as usize] as usize].objects.len() as u64,
            Term::Name(_) => 1,
        }
    }

    /// Every unset slot of `vars` has a value to take (an `exists` needs a witness).
    fn witnessed(&self, vars: &[u32], e: &Env) -> bool {
        vars.iter().all(|&s| {
            e.b[s as usize] != FREE
                || !self.domains[e.slots[s as usize] as usize]
                    .objects
                    .is_empty()
        })
    }

    /// Whether slot `s` may take name `v`.
    fn fits(&self, s: u32, v: u32, e: &Env) -> bool {
        v < self.objects
            && self.domains[e.slots[s as usize] as usize]
                .fits
                .get(v as usize)
                .copied()
                .unwrap_or(false)
    }

    /// A positive atom: the atoms of its predicate that agree with the set slots, from the
    /// shortest index list, each binding the unset ones.
    fn atom(
        &self,
        pred: u32,
        args: &[Term],
        occ: u32,
        e: &mut Env,
        k: &mut dyn FnMut(&mut Env) -> Flow,
    ) -> Flow {
        let store = e.store;
        let range = e.range(occ);
        let vals: Vec<u32> = args.iter().map(|t| e.value(t)).collect();
        if !vals.contains(&FREE) {
            return match store.find(pred, &vals) {
                Some(id) if range.contains(&id) => k(e),
                _ => GO,
            };
        }
        let mut list = store.candidates(pred, None, &range);
        for (pos, &v) in (0u32..).zip(&vals) {
            if v != FREE {
                let l = store.candidates(pred, Some((pos, v)), &range);
                if l.len() < list.len() {
                    list = l;
                }
            }
        }
        for &id in list {
            let (_, atom) = store.atom(id);
            let mut ok = atom.len() == args.len();
            for ((t, &v), &a) in args.iter().zip(&vals).zip(atom) {
                if !ok {
                    break;
                }
                ok = match t {
                    _ if v != FREE => v == a,
                    Term::Var(s) => match e.b[*s as usize] {
                        FREE if self.fits(*s, a, e) => {
                            e.b[*s as usize] = a;
                            true
                        }
                        cur => cur == a,
                    },
                    Term::Name(_) => false,
                };
            }
            let flow = if ok { k(e) } else { GO };
            for (t, &v) in args.iter().zip(&vals) {
                if let (Term::Var(s), FREE) = (t, v) {
                    e.b[*s as usize] = FREE;
                }
            }
            flow?;
        }
        GO
    }

    /// `a = b` with a side unset: the unset slot takes the other side's value.
    fn equal(&self, a: &Term, b: &Term, e: &mut Env, k: &mut dyn FnMut(&mut Env) -> Flow) -> Flow {
        match (a, e.value(a), b, e.value(b)) {
            (Term::Var(s), FREE, _, FREE) => self.each(&[*s], e, &mut |e| self.equal(a, b, e, k)),
            (Term::Var(s), FREE, _, v) | (_, v, Term::Var(s), FREE) => {
                if !self.fits(*s, v, e) {
                    return GO;
                }
                e.b[*s as usize] = v;
                let flow = k(e);
                e.b[*s as usize] = FREE;
                flow
            }
            (_, x, _, y) if x == y => k(e),
            _ => GO,
        }
    }

    /// Tries every value of the unset slots of `vars`, in their domains.
    fn each(&self, vars: &[u32], e: &mut Env, k: &mut dyn FnMut(&mut Env) -> Flow) -> Flow {
        let Some((&s, rest)) = vars.split_first() else {
            return k(e);
        };
        if e.b[s as usize] != FREE {
            return self.each(rest, e, k);
        }
        for &o in &self.domains[e.slots[s as usize] as usize].objects {
            e.b[s as usize] = o;
            let flow = self.each(rest, e, k);
            e.b[s as usize] = FREE;
            flow?;
        }
        GO
    }
}

fn stopped(guard: &Guard) -> Result<(), StopReason> {
    guard.check_now().map_or(Ok(()), Err)
}
