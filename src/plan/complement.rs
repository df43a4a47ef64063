//! Negative literals as facts for the relaxation of a task beyond STRIPS, as a finite-domain
//! encoding has them (a STRIPS task keeps ignoring them; measured, see `search.rs`): every basic
//! state variable `p` that something reads negatively (a precondition, an effect's condition, a
//! rule's body, the goal) gets a complement variable `¬p`, true exactly when `p` is false, and the
//! relaxed operators that FF and the landmark graph read need `¬p` where the action needs `not p`
//! and achieve `¬p` where it deletes `p`. The search states keep basic atoms only; a state's
//! complements are filled in before it is evaluated. Derived atoms get none: no operator deletes
//! them, so `¬d` would have no achiever, and the relaxation would call reachable states dead ends.
//! Also here: the relaxed operators themselves (one per action, one per conditional effect, one
//! zero-cost operator per derived rule).

use super::grounded::{GroundOp, Grounded};

const NONE: u32 = u32::MAX;

pub(crate) struct Complements {
    /// Per basic state variable, its complement variable (`NONE`: it has none).
    of: Vec<u32>,
    /// (complement, variable) pairs, complements numbered from the task's variable count.
    pairs: Vec<(u32, u32)>,
    /// The complement variables as a mask over the extended state.
    mask: Vec<u64>,
}

#[inline]
fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

impl Complements {
    /// The complements the task reads; numbered from `g.var_fact.len()`.
    pub(crate) fn new(g: &Grounded) -> Complements {
        let n = g.var_fact.len();
        let derived = |v: u32| g.derived_var.get(v as usize).copied().unwrap_or(false);
        let mut read = vec![false; n];
        let negs = g
            .ops
            .iter()
            .flat_map(|o| o.neg.iter().chain(o.cond.iter().flat_map(|c| &c.neg)))
            .chain(g.axioms.iter().flat_map(|a| &a.neg))
            .chain(&g.goal_neg);
        for &v in negs {
            if !derived(v) {
                read[v as usize] = true;
            }
        }
        let mut of = vec![NONE; n];
        let mut pairs = Vec::new();
        for v in (0..n).filter(|&v| read[v]) {
            let c = (n + pairs.len()) as u32;
            of[v] = c;
            pairs.push((c, v as u32));
        }
        let words = (n + pairs.len()).div_ceil(64).max(1);
        let mut mask = vec![0u64; words];
        for &(c, _) in &pairs {
            mask[c as usize / 64] |= 1 << (c % 64);
        }
        Complements { of, pairs, mask }
    }

    /// No complements: the relaxation ignores negative literals (a STRIPS task, see `search.rs`).
    pub(crate) fn none(g: &Grounded) -> Complements {
        let n = g.var_fact.len();
        Complements {
            of: vec![NONE; n],
            pairs: Vec::new(),
            mask: vec![0; n.div_ceil(64).max(1)],
        }
    }

    /// How many complement variables there are.
    pub(crate) fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether `v` is a complement variable.
    pub(crate) fn is_complement(&self, v: usize) -> bool {
        v >= self.of.len() && v < self.of.len() + self.pairs.len()
    }

    /// The complements of the variables in `vars` that have one.
    fn of<'a>(&'a self, vars: &'a [u32]) -> impl Iterator<Item = u32> + 'a {
        vars.iter()
            .filter_map(|&v| self.of.get(v as usize).copied().filter(|&c| c != NONE))
    }

    /// Sets each complement of `state` to the negation of its variable.
    pub(crate) fn fill(&self, state: &mut [u64]) {
        for &(c, v) in &self.pairs {
            let (w, b) = ((c / 64) as usize, c % 64);
            if holds(state, v) {
                state[w] &= !(1 << b);
            } else {
                state[w] |= 1 << b;
            }
        }
    }

    /// Clears every complement of `state` (the store keeps basic atoms only).
    pub(crate) fn clear(&self, state: &mut [u64]) {
        for (w, m) in state.iter_mut().zip(&self.mask) {
            *w &= !m;
        }
    }

    /// The initial facts with the complements of the variables not in them.
    pub(crate) fn extend_init(&self, init: &[u32]) -> Vec<u32> {
        let mut out = init.to_vec();
        out.extend(
            self.pairs
                .iter()
                .filter(|&&(_, v)| !init.contains(&v))
                .map(|&(c, _)| c),
        );
        out
    }

    /// The goal facts with the complements of the negative goals.
    pub(crate) fn extend_goal(&self, pos: &[u32], neg: &[u32]) -> Vec<u32> {
        let mut goal: Vec<u32> = pos.iter().copied().chain(self.of(neg)).collect();
        goal.sort_unstable();
        goal.dedup();
        goal
    }
}

fn sorted(v: impl Iterator<Item = u32>) -> Vec<u32> {
    let mut v: Vec<u32> = v.collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// The relaxed operators FF and the landmark graph read: each action (with its complements), one
/// operator per conditional effect (the action's and the condition's preconditions, the effect's
/// adds; its deletes are what firing it deletes, which FF ignores and landmark orderings read),
/// then one zero-cost operator per ground rule, from the index returned last; with the owner
/// action of each conditional one. `None` when the task's own operators serve (STRIPS without
/// negative preconditions).
pub(crate) fn relaxed_ops(
    g: &Grounded,
    comp: &Complements,
) -> (Option<Vec<GroundOp>>, Vec<u32>, usize) {
    if !g.has_cond && g.axioms.is_empty() && comp.len() == 0 {
        return (None, Vec::new(), g.ops.len());
    }
    // A delete of `p` achieves `¬p` unless the same step surely adds `p` again.
    let achieved = |del: &[u32], add: &[u32]| -> Vec<u32> {
        let gone: Vec<u32> = del.iter().copied().filter(|v| !add.contains(v)).collect();
        comp.of(&gone).collect()
    };
    let mut ops: Vec<GroundOp> = g
        .ops
        .iter()
        .map(|op| GroundOp {
            binding: op.binding,
            pre: sorted(op.pre.iter().copied().chain(comp.of(&op.neg))),
            neg: Vec::new(),
            add: sorted(op.add.iter().copied().chain(achieved(&op.del, &op.add))),
            del: sorted(op.del.iter().copied().chain(comp.of(&op.add))),
            cond: Vec::new(),
        })
        .collect();
    let mut owner = Vec::new();
    for (o, op) in g.ops.iter().enumerate() {
        for c in &op.cond {
            let sure: Vec<u32> = op.add.iter().chain(&c.add).copied().collect();
            ops.push(GroundOp {
                binding: op.binding,
                pre: sorted(
                    op.pre
                        .iter()
                        .chain(&c.pre)
                        .copied()
                        .chain(comp.of(&op.neg))
                        .chain(comp.of(&c.neg)),
                ),
                neg: Vec::new(),
                add: sorted(c.add.iter().copied().chain(achieved(&c.del, &sure))),
                del: sorted(op.del.iter().chain(&c.del).copied().chain(comp.of(&sure))),
                cond: Vec::new(),
            });
            owner.push(o as u32);
        }
    }
    let zero_from = ops.len();
    ops.extend(g.axioms.iter().map(|a| GroundOp {
        binding: u32::MAX,
        pre: sorted(a.pre.iter().copied().chain(comp.of(&a.neg))),
        neg: Vec::new(),
        add: vec![a.head],
        del: Vec::new(),
        cond: Vec::new(),
    }));
    (Some(ops), owner, zero_from)
}

#[cfg(test)]
mod tests {
    use super::super::grounded::GroundCond;
    use super::*;

    fn op(pre: &[u32], neg: &[u32], add: &[u32], del: &[u32]) -> GroundOp {
        GroundOp {
            binding: 0,
            pre: pre.to_vec(),
            neg: neg.to_vec(),
            add: add.to_vec(),
            del: del.to_vec(),
            cond: Vec::new(),
        }
    }

    /// Five variables; 1 is read negatively by op0 and the goal, 3 by op1's conditional effect.
    fn task() -> Grounded {
        let mut op1 = op(&[2], &[], &[1], &[]);
        op1.cond.push(GroundCond {
            pre: vec![2],
            neg: vec![3],
            add: vec![4],
            del: vec![1, 2],
        });
        Grounded {
            var_fact: vec![0; 5],
            ops: vec![op(&[0], &[1], &[2], &[0, 1]), op1],
            init: vec![0, 3],
            goal_neg: vec![1],
            has_cond: true,
            ..Grounded::default()
        }
    }

    #[test]
    fn negative_literals_become_facts_needed_and_achieved() {
        let g = task();
        let comp = Complements::new(&g);
        assert_eq!(comp.len(), 2, "¬1 is variable 5, ¬3 is 6");
        let (ops, owner, zero_from) = relaxed_ops(&g, &comp);
        let ops = ops.expect("relaxed operators");
        assert_eq!((owner, zero_from), (vec![1], 3));
        // op0 needs ¬1 and achieves it by deleting 1.
        assert_eq!(
            (ops[0].pre.clone(), ops[0].add.clone()),
            (vec![0, 5], vec![2, 5])
        );
        // op1 adds 1, so deletes ¬1.
        assert_eq!(ops[1].del, vec![5]);
        // Its conditional effect needs ¬3; its delete of 1 achieves nothing (op1 surely adds 1
        // again), its delete of 2 has no complement.
        assert_eq!(
            (ops[2].pre.clone(), ops[2].add.clone()),
            (vec![2, 6], vec![4])
        );
        assert_eq!(comp.extend_goal(&[4], &g.goal_neg), vec![4, 5]);
        assert_eq!(
            comp.extend_init(&g.init),
            vec![0, 3, 5],
            "1 is false at first, 3 true"
        );
    }

    #[test]
    fn a_state_gets_its_complements_and_the_store_none() {
        let g = task();
        let comp = Complements::new(&g);
        let mut s = vec![0b0_1010u64]; // 1 and 3 hold
        comp.fill(&mut s);
        assert_eq!(s[0], 0b0_1010);
        s[0] = 0b0_0001; // only 0 holds: ¬1 and ¬3 do too
        comp.fill(&mut s);
        assert_eq!(s[0], 0b110_0001);
        comp.clear(&mut s);
        assert_eq!(s[0], 0b0_0001);
        assert!(comp.is_complement(5) && comp.is_complement(6) && !comp.is_complement(4));
    }

    #[test]
    fn a_derived_atom_read_negatively_gets_no_complement() {
        let mut g = task();
        g.derived_var = vec![false, true, false, false, false];
        let comp = Complements::new(&g);
        assert_eq!(comp.len(), 1, "only 3");
        assert_eq!(comp.extend_goal(&[], &g.goal_neg), Vec::<u32>::new());
    }

    #[test]
    fn no_complements_leave_negative_literals_ignored() {
        let g = task();
        let comp = Complements::none(&g);
        assert_eq!(comp.len(), 0);
        let (ops, _, _) = relaxed_ops(&g, &comp);
        let ops = ops.expect("conditional effects still need relaxed operators");
        assert_eq!(ops[0].pre, vec![0]);
        assert_eq!(comp.extend_goal(&[4], &g.goal_neg), vec![4]);
    }

    #[test]
    fn strips_without_negative_literals_keeps_its_own_operators() {
        let g = Grounded {
            var_fact: vec![0; 2],
            ops: vec![op(&[0], &[], &[1], &[0])],
            ..Grounded::default()
        };
        let comp = Complements::new(&g);
        assert!(relaxed_ops(&g, &comp).0.is_none());
    }
}
