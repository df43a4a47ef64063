//! Fact landmarks of the delete relaxation (the LM^1 / Zhu–Givan fixpoint: the landmarks of a fact
//! are the fact plus the intersection, over its achievers, of the union of their preconditions'
//! landmarks), their reasonable orderings, and the landmark-sum heuristic over them, progressed
//! along the path as Fast Downward's `landmark_sum` does: a landmark is *future* until it holds, and
//! again while it is a false goal or reasonably ordered after a landmark not yet reached. The
//! disjunctive landmarks of `disjunctive.rs` count as well: reached when one of their facts holds.
//! Unlike Fast Downward, a reached landmark is not needed again for its greedy-necessary
//! successors: measured on the benchmarks, that made blocks-typed p05/p06, freecell p06 and
//! barman p04/p05 many times slower or unsolved within 30 s.

use super::disjunctive;
use super::mutex::Mutexes;
use super::op_tables::Csr;
use super::op_tables::{fixpoint, OpTables};
use super::orderings;

const NONE: u32 = u32::MAX;

/// The fixpoint keeps one bitset per fact: give up above this many words (32 MiB).
const MAX_WORDS: usize = 1 << 22;

pub(crate) struct Landmarks {
    /// The landmark facts (state variables).
    facts: Vec<u32>,
    /// The disjunctive landmarks (numbered after the facts), each a set of state variables.
    disj: Csr,
    /// The goal landmarks.
    goals: Vec<u32>,
    /// Per landmark, the landmarks reasonably ordered after it.
    reasonable: Csr,
    /// The landmarks no usable operator achieves: future means a dead end.
    unachievable: Vec<u64>,
    /// Words of one landmark set; a status is two sets (reached, future).
    pub(crate) words: usize,
}

#[inline]
fn bit(s: &[u64], i: usize) -> bool {
    s[i / 64] >> (i % 64) & 1 == 1
}

#[inline]
fn set(s: &mut [u64], i: usize) {
    s[i / 64] |= 1 << (i % 64);
}

/// The Zhu–Givan labels: per fact, a bitset over facts of its landmarks; `None` when too large.
struct Labels {
    w: usize,
    lm: Vec<u64>,
    reached: Vec<bool>,
}

impl Labels {
    fn compute(
        n: usize,
        pre: &Csr,
        add: &Csr,
        n_ops: usize,
        init: &[u32],
        stop: &mut impl FnMut() -> bool,
    ) -> Option<Labels> {
        let w = n.div_ceil(64).max(1);
        if n.checked_mul(w)? > MAX_WORDS {
            return None;
        }
        let mut lm = vec![0u64; n * w];
        let mut reached = vec![false; n];
        for &f in init {
            reached[f as usize] = true;
            set(&mut lm[f as usize * w..(f as usize + 1) * w], f as usize);
        }
        let mut tmp = vec![0u64; w];
        fixpoint(n_ops, pre, &mut *stop, |o, p| {
            if !p.iter().all(|&v| reached[v as usize]) {
                return false;
            }
            let mut changed = false;
            tmp.fill(0);
            for &v in p {
                let src = &lm[v as usize * w..(v as usize + 1) * w];
                for (t, s) in tmp.iter_mut().zip(src) {
                    *t |= s;
                }
            }
            for &a in add.row(o) {
                let a = a as usize;
                let row = &mut lm[a * w..(a + 1) * w];
                if !reached[a] {
                    reached[a] = true;
                    row.copy_from_slice(&tmp);
                    set(row, a);
                    changed = true;
                    continue;
                }
                for (i, (r, t)) in row.iter_mut().zip(&tmp).enumerate() {
                    let keep = if i == a / 64 { t | 1 << (a % 64) } else { *t };
                    let new = *r & keep;
                    if new != *r {
                        *r = new;
                        changed = true;
                    }
                }
            }
            changed
        })?;
        Some(Labels { w, lm, reached })
    }

    fn row(&self, f: u32) -> &[u64] {
        &self.lm[f as usize * self.w..(f as usize + 1) * self.w]
    }
}

impl Landmarks {
    /// Computes the landmarks of the goal and their orderings (reasonable ones only with
    /// `mutexes`); `None` when the task is too large for the fixpoint or `stop()` asks to give up.
    /// `group[v]` is the predicate of variable `v` for the disjunctive landmarks (none when empty).
    pub(crate) fn compute(
        n: usize,
        ops: &OpTables,
        mutexes: Option<&Mutexes>,
        init: &[u32],
        goal: &[u32],
        group: &[u32],
        mut stop: impl FnMut() -> bool,
    ) -> Option<Landmarks> {
        let labels = Labels::compute(n, ops.pre, ops.add, ops.n_ops, init, &mut stop)?;
        let mut index = vec![NONE; n];
        let mut facts = Vec::new();
        for &g in goal {
            if !labels.reached[g as usize] {
                return None;
            }
            let row = labels.row(g);
            for (v, slot) in index.iter_mut().enumerate() {
                if bit(row, v) && *slot == NONE {
                    *slot = facts.len() as u32;
                    facts.push(v as u32);
                }
            }
        }
        // Natural orderings: every other landmark in a landmark's label.
        let natural: Vec<Vec<u32>> = facts
            .iter()
            .map(|&f| {
                let row = labels.row(f);
                facts
                    .iter()
                    .filter(|&&v| v != f && bit(row, v as usize))
                    .map(|&v| index[v as usize])
                    .collect()
            })
            .collect();
        let mut is_goal = vec![false; facts.len()];
        for &g in goal {
            is_goal[index[g as usize] as usize] = true;
        }
        let mut in_init = vec![false; facts.len()];
        for &f in init {
            if index[f as usize] != NONE {
                in_init[index[f as usize] as usize] = true;
            }
        }
        // Usable achievers: relaxed reachable, no two preconditions mutex. First achievers of a
        // landmark also do not need the landmark itself before.
        let usable: Vec<bool> = (0..ops.n_ops)
            .map(|o| {
                let p = ops.pre.row(o);
                p.iter().all(|&v| labels.reached[v as usize])
                    && mutexes.is_none_or(|m| {
                        p.iter()
                            .enumerate()
                            .all(|(i, &a)| p[i + 1..].iter().all(|&b| !m.mutex(a, b)))
                    })
            })
            .collect();
        let first = |o: u32, f: u32| {
            ops.pre
                .row(o as usize)
                .iter()
                .all(|&p| !bit(labels.row(p), f as usize))
        };
        let commons = orderings::commons(&facts, &index, ops, &usable, &first);
        let disj = if group.is_empty() {
            Vec::new()
        } else {
            let mut init_var = vec![false; n];
            for &f in init {
                init_var[f as usize] = true;
            }
            disjunctive::find(&facts, &index, ops, &usable, &first, group, &init_var)
        };
        drop(labels);
        let gn_parents = orderings::greedy_necessary(&index, &commons);
        let reasonable = match mutexes {
            Some(m) => orderings::reasonable(
                &natural,
                &gn_parents,
                &facts,
                &is_goal,
                &in_init,
                &commons,
                m,
                &mut stop,
            ),
            None => vec![Vec::new(); facts.len()],
        };
        let total = facts.len() + disj.len();
        let words = total.div_ceil(64).max(1);
        let mut unachievable = vec![0u64; words];
        let mut achieved = vec![false; total];
        let mut in_disj = vec![NONE; n];
        for (k, set) in disj.iter().enumerate() {
            for &v in set {
                in_disj[v as usize] = (facts.len() + k) as u32;
            }
        }
        for o in (0..ops.n_ops).filter(|&o| usable[o]) {
            for &a in ops.add.row(o) {
                for l in [index[a as usize], in_disj[a as usize]] {
                    if l != NONE {
                        achieved[l as usize] = true;
                    }
                }
            }
        }
        for (l, &a) in achieved.iter().enumerate() {
            if !a {
                set(&mut unachievable, l);
            }
        }
        Some(Landmarks {
            unachievable,
            goals: (0..facts.len() as u32)
                .filter(|&l| is_goal[l as usize])
                .collect(),
            facts,
            disj: Csr::from_rows(disj.into_iter()),
            reasonable: Csr::from_rows(reasonable.into_iter()),
            words,
        })
    }

    /// The landmark facts (state variables), by landmark index.
    pub(crate) fn facts(&self) -> &[u32] {
        &self.facts
    }

    /// Whether landmark `l` is a goal.
    pub(crate) fn is_goal(&self, l: u32) -> bool {
        self.goals.contains(&l)
    }

    /// Whether landmark `l` was reached on the path to a state of status `status`.
    #[inline]
    pub(crate) fn reached(&self, status: &[u64], l: u32) -> bool {
        bit(&status[..self.words], l as usize)
    }

    /// The reasonable orderings as (before, after) state variables.
    #[cfg(test)]
    fn reasonable_pairs(&self) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for a in 0..self.facts.len() {
            for &b in self.reasonable.row(a) {
                v.push((self.facts[a], self.facts[b as usize]));
            }
        }
        v
    }

    /// The status of `state`: reached from `parent` (its status and its state), or the initial
    /// one.
    pub(crate) fn status(&self, parent: Option<(&[u64], &[u64])>, state: &[u64], out: &mut [u64]) {
        match parent {
            None => self.initial(state, out),
            Some((p, ps)) => self.progress(p, ps, state, out),
        }
    }

    /// The status (reached set, then future set) of the initial state.
    pub(crate) fn initial(&self, state: &[u64], out: &mut [u64]) {
        let (past, future) = out.split_at_mut(self.words);
        past.fill(0);
        future.fill(0);
        for (l, &f) in self.facts.iter().enumerate() {
            if bit(state, f as usize) {
                set(past, l);
            } else {
                set(future, l);
            }
        }
        for k in 0..self.disj.rows() {
            let l = self.facts.len() + k;
            if self.disj.row(k).iter().any(|&f| bit(state, f as usize)) {
                set(past, l);
            } else {
                set(future, l);
            }
        }
        self.progress_orderings(state, past, future);
    }

    /// The status of `state` reached from `parent_state`, a state with status `parent`. A future
    /// landmark is reached when the step makes it true: one that already held in the parent (a
    /// landmark reasonably ordered after one reached later, or a goal) stays future until it is
    /// achieved again, as Fast Downward's `landmark_sum` progresses it.
    pub(crate) fn progress(
        &self,
        parent: &[u64],
        parent_state: &[u64],
        state: &[u64],
        out: &mut [u64],
    ) {
        let (pp, pf) = parent.split_at(self.words);
        let (past, future) = out.split_at_mut(self.words);
        past.copy_from_slice(pp);
        future.fill(0);
        for (l, &f) in self.facts.iter().enumerate() {
            let now = bit(state, f as usize);
            if now {
                set(past, l);
            }
            if bit(pf, l) && (!now || bit(parent_state, f as usize)) {
                set(future, l);
            }
        }
        for k in 0..self.disj.rows() {
            let l = self.facts.len() + k;
            if !bit(pf, l) {
                continue;
            }
            let holds = |s: &[u64]| self.disj.row(k).iter().any(|&f| bit(s, f as usize));
            let now = holds(state);
            if now {
                set(past, l);
            }
            if !now || holds(parent_state) {
                set(future, l);
            }
        }
        self.progress_orderings(state, past, future);
    }

    fn progress_orderings(&self, state: &[u64], past: &[u64], future: &mut [u64]) {
        for &g in &self.goals {
            if !bit(state, self.facts[g as usize] as usize) {
                set(future, g as usize);
            }
        }
        for (w, &bits) in past.iter().enumerate() {
            let mut open = !bits;
            while open != 0 {
                let l = w * 64 + open.trailing_zeros() as usize;
                open &= open - 1;
                if l >= self.facts.len() {
                    break;
                }
                for &c in self.reasonable.row(l) {
                    set(future, c as usize);
                }
            }
        }
    }

    /// Whether a future landmark can never be achieved again: the state is a dead end.
    pub(crate) fn dead_end(&self, status: &[u64]) -> bool {
        status[self.words..]
            .iter()
            .zip(&self.unachievable)
            .any(|(f, u)| f & u != 0)
    }

    /// Per landmark, the least cost of an operator of `ops` that achieves it (`cost(o)`); a
    /// landmark no operator achieves costs 0 (it is a dead end when future).
    pub(crate) fn costs(&self, ops: &OpTables, cost: impl Fn(u32) -> u64) -> Vec<u64> {
        let total = self.facts.len() + self.disj.rows();
        let mut of_var: Vec<Vec<u32>> = Vec::new();
        let mut best = vec![u64::MAX; total];
        for (l, &f) in self.facts.iter().enumerate() {
            let f = f as usize;
            if of_var.len() <= f {
                of_var.resize_with(f + 1, Vec::new);
            }
            of_var[f].push(l as u32);
        }
        for k in 0..self.disj.rows() {
            for &f in self.disj.row(k) {
                let f = f as usize;
                if of_var.len() <= f {
                    of_var.resize_with(f + 1, Vec::new);
                }
                of_var[f].push((self.facts.len() + k) as u32);
            }
        }
        for o in 0..ops.n_ops {
            let c = cost(o as u32);
            for &a in ops.add.row(o) {
                for &l in of_var.get(a as usize).map_or(&[][..], Vec::as_slice) {
                    best[l as usize] = best[l as usize].min(c);
                }
            }
        }
        best.iter()
            .map(|&c| if c == u64::MAX { 0 } else { c })
            .collect()
    }

    /// The landmark-sum value with landmark costs (from [`Landmarks::costs`]).
    pub(crate) fn cost(&self, status: &[u64], costs: &[u64]) -> u64 {
        let mut sum = 0;
        for (w, &bits) in status[self.words..].iter().enumerate() {
            let mut b = bits;
            while b != 0 {
                sum += costs[w * 64 + b.trailing_zeros() as usize];
                b &= b - 1;
            }
        }
        sum
    }

    /// The landmark-sum value (unit costs): the number of future landmarks.
    pub(crate) fn count(&self, status: &[u64]) -> u32 {
        status[self.words..].iter().map(|w| w.count_ones()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::op_tables::RelaxedTables;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }

    fn bits(vars: &[u32]) -> Vec<u64> {
        let mut s = vec![0u64];
        for &v in vars {
            set(&mut s, v as usize);
        }
        s
    }

    /// The status of `state` reached from `parent` (its status and its facts), or the initial one.
    fn status(l: &Landmarks, parent: Option<(&[u64], &[u32])>, state: &[u32]) -> Vec<u64> {
        let mut out = vec![0u64; 2 * l.words];
        match parent {
            None => l.initial(&bits(state), &mut out),
            Some((p, ps)) => l.progress(p, &bits(ps), &bits(state), &mut out),
        }
        out
    }

    #[test]
    fn chain_alternatives_and_goals_needed_again() {
        // Facts: 0 init; op0: 0 -> 1; op1: 1 -> 3; op2: 0 -> 2; op3: 2 -> 3; op4: 3 -> 4.
        // Goal 4: landmarks are 0, 3, 4 (1 and 2 are alternatives).
        let pre = csr(&[&[0], &[1], &[0], &[2], &[3]]);
        let add = csr(&[&[1], &[3], &[2], &[3], &[4]]);
        let del = csr(&[&[], &[], &[], &[], &[]]);
        let ops = OpTables::of(&pre, &add, &del);
        let l = Landmarks::compute(5, &ops, None, &[0], &[4], &[], || false).expect("landmarks");
        let mut facts = l.facts.clone();
        facts.sort_unstable();
        assert_eq!(facts, vec![0, 3, 4]);

        let s0 = status(&l, None, &[0]);
        assert_eq!(l.count(&s0), 2, "3 and 4 are future");
        let s3 = status(&l, Some((&s0, &[0])), &[0, 3]);
        assert_eq!(l.count(&s3), 1);
        // 3 reached, then lost before 4: counted as reached (greedy-necessary successors do not
        // make it needed again).
        let lost = status(&l, Some((&s3, &[0, 3])), &[0]);
        assert_eq!(l.count(&lost), 1);
        let s34 = status(&l, Some((&s3, &[0, 3])), &[0, 3, 4]);
        assert_eq!(l.count(&s34), 0);
        // The goal 4, when false again, is needed again.
        assert_eq!(l.count(&status(&l, Some((&s34, &[0, 3, 4])), &[0, 4])), 0);
        assert_eq!(l.count(&status(&l, Some((&s34, &[0, 3, 4])), &[0])), 1);
    }

    #[test]
    fn a_goal_reached_too_early_stays_future() {
        // Facts 0 (init), 1, 2 goals. op0: 0 -> 1. op1: 0 -> 2, deleting 1. So 2 must come first:
        // 1 is reasonably ordered after 2, and reaching 1 before 2 does not count.
        let pre = csr(&[&[0], &[0]]);
        let add = csr(&[&[1], &[2]]);
        let del = csr(&[&[], &[1]]);
        let ops = OpTables::of(&pre, &add, &del);
        let m = Mutexes::compute(3, &pre, &add, &del, 2, &[0], || false).expect("mutexes");
        let l =
            Landmarks::compute(3, &ops, Some(&m), &[0], &[1, 2], &[], || false).expect("landmarks");
        assert_eq!(l.reasonable_pairs(), vec![(2, 1)]);
        let s0 = status(&l, None, &[0]);
        assert_eq!(l.count(&s0), 2);
        assert_eq!(
            l.count(&status(&l, Some((&s0, &[0])), &[0, 1])),
            2,
            "1 before 2 is no progress"
        );
        let s2 = status(&l, Some((&s0, &[0])), &[0, 2]);
        assert_eq!(l.count(&s2), 1);
        assert_eq!(l.count(&status(&l, Some((&s2, &[0, 2])), &[0, 1, 2])), 0);
        // 1 held too early stays future once 2 is reached: it counts when it is achieved again
        // (as Fast Downward progresses it), not because it still holds.
        let s1 = status(&l, Some((&s0, &[0])), &[0, 1]);
        assert_eq!(l.count(&status(&l, Some((&s1, &[0, 1])), &[0, 1, 2])), 1);
        let s12 = status(&l, Some((&s1, &[0, 1])), &[0, 1, 2]);
        let s2 = status(&l, Some((&s12, &[0, 1, 2])), &[0, 2]);
        assert_eq!(l.count(&s2), 1, "1 still to be achieved again");
        assert_eq!(l.count(&status(&l, Some((&s2, &[0, 2])), &[0, 1, 2])), 0);
    }

    #[test]
    fn a_conditional_achiever_needs_its_condition() {
        // op0 (pre 0) adds 3 when 1 holds, op1 (pre 0) adds 1, op2 (pre 0) adds 3 when 2 holds,
        // op3 (pre 0) adds 2. Goal 3: its two achievers are conditional on 1 and on 2, so neither
        // is a landmark; with op2 gone, 1 is one (the only achiever needs it).
        let op = |pre: &[u32], add: &[u32]| super::super::grounded::GroundOp {
            binding: 0,
            pre: pre.to_vec(),
            neg: Vec::new(),
            add: add.to_vec(),
            del: Vec::new(),
            cond: Vec::new(),
        };
        // The relaxed operators: the actions, then one per conditional effect.
        let both = [
            op(&[0], &[]),
            op(&[0], &[1]),
            op(&[0], &[]),
            op(&[0], &[2]),
            op(&[0, 1], &[3]),
            op(&[0, 2], &[3]),
        ];
        let t = RelaxedTables::new(&both);
        let l =
            Landmarks::compute(4, &t.tables(), None, &[0], &[3], &[], || false).expect("landmarks");
        let mut facts = l.facts.clone();
        facts.sort_unstable();
        assert_eq!(facts, vec![0, 3]);
        let one = [op(&[0], &[]), op(&[0], &[1]), op(&[0, 1], &[3])];
        let t = RelaxedTables::new(&one);
        let l =
            Landmarks::compute(4, &t.tables(), None, &[0], &[3], &[], || false).expect("landmarks");
        let mut facts = l.facts.clone();
        facts.sort_unstable();
        assert_eq!(facts, vec![0, 1, 3]);
        let s0 = status(&l, None, &[0]);
        assert_eq!(l.count(&s0), 2, "1 and 3 are future");
        assert_eq!(l.count(&status(&l, Some((&s0, &[0])), &[0, 1])), 1);
    }

    #[test]
    fn unreachable_goal_has_no_landmarks() {
        let pre = csr(&[&[1]]);
        let add = csr(&[&[2]]);
        let del = csr(&[&[]]);
        let ops = OpTables::of(&pre, &add, &del);
        assert!(Landmarks::compute(3, &ops, None, &[0], &[2], &[], || false).is_none());
    }
}
