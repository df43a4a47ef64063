//! The query solver of the validator's derived-predicate fixpoint (`super`): binds a rule's slots
//! from the atoms its body reads (a positive atom through the store's shortest index list, `=` by
//! copying a value, `and` cheapest conjunct first) and tries objects in turn only for slots that
//! `not`, `imply`, `forall` or a negated atom read unbound. A seed restricts one atom place to the
//! atoms of the last round.

use super::super::atom_store::{Ids, Store};
use super::{Derivation, Node, Query, Term, FREE};
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use std::ops::{ControlFlow, Range};

pub(super) type Flow = ControlFlow<()>;
pub(super) const GO: Flow = ControlFlow::Continue(());
const STOP: Flow = ControlFlow::Break(());

/// The limits are checked once per this many steps of a search.
const CHECK_EVERY: u32 = 1 << 12;

/// The evaluation of one rule: the slots' values, the seed (an atom place read only in the atoms
/// numbered in `delta`), and the limits, checked as the search goes.
pub(super) struct Env<'s> {
    pub(super) b: Vec<u32>,
    slots: &'s [u32],
    pub(super) store: &'s Store,
    seed: Option<u32>,
    delta: Range<u32>,
    guard: &'s Guard<'s>,
    ticks: u32,
    /// Set once a limit is reached: every search then stops.
    stop: Option<StopReason>,
}

impl<'s> Env<'s> {
    pub(super) fn new(
        slots: &'s [u32],
        store: &'s Store,
        seed: Option<u32>,
        delta: Range<u32>,
        guard: &'s Guard<'s>,
    ) -> Env<'s> {
        Env {
            b: vec![FREE; slots.len()],
            slots,
            store,
            seed,
            delta,
            guard,
            ticks: 0,
            stop: None,
        }
    }
    /// What stopped the search, if a limit did.
    pub(super) fn stopped(self) -> Option<StopReason> {
        self.stop
    }
    /// `false` once a limit is reached (read every `CHECK_EVERY` steps).
    fn go_on(&mut self) -> bool {
        if self.stop.is_none() {
            self.ticks = self.ticks.wrapping_add(1);
            if self.ticks.is_multiple_of(CHECK_EVERY) {
                self.stop = self.guard.check_now();
            }
        }
        self.stop.is_none()
    }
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

impl Derivation<'_> {
    /// Calls `k` with every extension of the slots that makes `q` true for every value of the
    /// slots it still leaves free (an `or` whose true branch does not mention a slot leaves it
    /// free), each in the slots' domains; `k` can stop the search. The slots are as before on return.
    pub(super) fn solve(
        &self,
        q: &Query,
        e: &mut Env,
        k: &mut dyn FnMut(&mut Env) -> Flow,
    ) -> Flow {
        if !e.go_on() {
            return STOP;
        }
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
                negated: false,
                pred,
                args,
                occ,
            } => {
                let values = args.iter().map(|t| e.value(t));
                2 + fewest(e.store, *pred, values, &e.range(*occ)).len() as u64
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
        for &id in fewest(store, pred, vals.iter().copied(), &range) {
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
    pub(super) fn each(
        &self,
        vars: &[u32],
        e: &mut Env,
        k: &mut dyn FnMut(&mut Env) -> Flow,
    ) -> Flow {
        let Some((&s, rest)) = vars.split_first() else {
            return k(e);
        };
        if e.b[s as usize] != FREE {
            return self.each(rest, e, k);
        }
        for &o in &self.domains[e.slots[s as usize] as usize].objects {
            if !e.go_on() {
                return STOP;
            }
            e.b[s as usize] = o;
            let flow = self.each(rest, e, k);
            e.b[s as usize] = FREE;
            flow?;
        }
        GO
    }
}

/// The shortest list of the predicate's atoms within `range` that every atom matching `values`
/// (a name, or [`FREE`] at a position that takes any) is in: all of them, or those with one of
/// the names at its position.
fn fewest<'s>(
    store: &'s Store,
    pred: u32,
    values: impl Iterator<Item = u32>,
    range: &Range<u32>,
) -> &'s Ids {
    let mut list = store.candidates(pred, None, range);
    for (pos, v) in (0u32..).zip(values) {
        if v != FREE {
            let l = store.candidates(pred, Some((pos, v)), range);
            if l.len() < list.len() {
                list = l;
            }
        }
    }
    list
}
