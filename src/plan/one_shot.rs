//! Dead ends on facts consumed once: a *one-shot* fact is one no operator adds (a day of
//! maintenance, an unused resource); an operator that needs it and deletes it *consumes* it, so of
//! all its consumers at most one ever fires after the state. A landmark every achiever of which
//! consumes a one-shot fact can only be achieved by those of its achievers whose one-shot facts
//! still hold. When all the ones left for a landmark that is still needed consume the same fact,
//! that fact is spoken for: its other consumers can no longer fire, which may leave another needed
//! landmark with fewer achievers or none (unit propagation). A landmark left with none means the
//! state is a dead end, one the delete relaxation cannot see (it lets a day serve two airports).
//! Sound: only landmarks every plan from the state must still achieve are read (false now, and
//! not reached on the path or a goal), and an operator is dropped only when it cannot fire.

use super::grounded::Grounded;
use super::landmarks::Landmarks;
use super::op_tables::Csr;

#[inline]
fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

pub(crate) struct OneShot {
    /// Per landmark read here: its landmark index, its state variable, whether it is a goal.
    lm: Vec<(u32, u32, bool)>,
    /// Per landmark read here, its achievers (local operator indices).
    achievers: Csr,
    /// Per local operator, the one-shot facts (local fact indices) it consumes.
    consumes: Csr,
    /// Per local operator, the landmarks read here it achieves.
    achieves: Csr,
    /// Per local fact, its state variable; per local fact, its consumers.
    fact_var: Vec<u32>,
    consumers: Csr,
    /// Per task operator, its local index (`u32::MAX`: none).
    local_of: Vec<u32>,
    /// Per local operator, after the last [`OneShot::dead_end`] that found none: whether it is
    /// the only achiever left to a needed landmark (every plan from the state applies it).
    forced: Vec<bool>,
    // Scratch, reused by every call.
    alive: Vec<bool>,
    needed: Vec<bool>,
    queued: Vec<bool>,
    mark: Vec<u32>,
    stamp: u32,
    queue: Vec<u32>,
    common: Vec<u32>,
}

impl OneShot {
    /// The test for `lms` over the task's operators; `None` when no landmark qualifies (the
    /// search then pays nothing). Variables from `n_basic` on (complements, derived atoms) are
    /// never one-shot and their landmarks are not read.
    pub(crate) fn new(g: &Grounded, n_basic: usize, lms: &Landmarks) -> Option<OneShot> {
        let derived = |v: usize| g.derived_var.get(v).copied().unwrap_or(false);
        // Adders per variable; a conditional add makes a variable's achievers unknown here.
        let mut added = vec![false; n_basic];
        let mut cond_added = vec![false; n_basic];
        for op in &g.ops {
            for &a in &op.add {
                added[a as usize] = true;
            }
            for c in &op.cond {
                for &a in &c.add {
                    added[a as usize] = true;
                    cond_added[a as usize] = true;
                }
            }
        }
        let one_shot =
            |v: u32| (v as usize) < n_basic && !added[v as usize] && !derived(v as usize);
        // The one-shot facts each operator consumes (needs and surely deletes).
        let consumed: Vec<Vec<u32>> = g
            .ops
            .iter()
            .map(|o| {
                o.pre
                    .iter()
                    .copied()
                    .filter(|&v| one_shot(v) && o.del.binary_search(&v).is_ok())
                    .collect()
            })
            .collect();
        // Landmarks whose every achiever is an action consuming some one-shot fact.
        let mut adders: Vec<Vec<u32>> = vec![Vec::new(); n_basic];
        for (o, op) in g.ops.iter().enumerate() {
            for &a in &op.add {
                adders[a as usize].push(o as u32);
            }
        }
        let mut lm = Vec::new();
        let mut achievers_global: Vec<&[u32]> = Vec::new();
        for (l, &v) in lms.facts().iter().enumerate() {
            let vu = v as usize;
            if vu >= n_basic || derived(vu) || cond_added[vu] || adders[vu].is_empty() {
                continue;
            }
            if adders[vu].iter().all(|&o| !consumed[o as usize].is_empty()) {
                lm.push((l as u32, v, lms.is_goal(l as u32)));
                achievers_global.push(&adders[vu]);
            }
        }
        if lm.is_empty() {
            return None;
        }
        // Local numbering of the operators and facts involved.
        let mut local_op = vec![u32::MAX; g.ops.len()];
        let mut ops: Vec<u32> = Vec::new();
        for a in &achievers_global {
            for &o in a.iter() {
                if local_op[o as usize] == u32::MAX {
                    local_op[o as usize] = ops.len() as u32;
                    ops.push(o);
                }
            }
        }
        let mut local_fact = vec![u32::MAX; n_basic];
        let mut fact_var = Vec::new();
        for &o in &ops {
            for &v in &consumed[o as usize] {
                if local_fact[v as usize] == u32::MAX {
                    local_fact[v as usize] = fact_var.len() as u32;
                    fact_var.push(v);
                }
            }
        }
        // Consumers of a fact among the operators involved only: an operator achieving no
        // landmark read here still spends the fact, but the propagation need not drop it.
        let mut consumers: Vec<Vec<u32>> = vec![Vec::new(); fact_var.len()];
        for (k, &o) in ops.iter().enumerate() {
            for &v in &consumed[o as usize] {
                consumers[local_fact[v as usize] as usize].push(k as u32);
            }
        }
        let mut achieves: Vec<Vec<u32>> = vec![Vec::new(); ops.len()];
        for (r, a) in achievers_global.iter().enumerate() {
            for &o in a.iter() {
                achieves[local_op[o as usize] as usize].push(r as u32);
            }
        }
        let n_lm = lm.len();
        Some(OneShot {
            achievers: Csr::from_rows(
                achievers_global
                    .iter()
                    .map(|a| a.iter().map(|&o| local_op[o as usize])),
            ),
            consumes: Csr::from_rows(
                ops.iter()
                    .map(|&o| consumed[o as usize].iter().map(|&v| local_fact[v as usize])),
            ),
            achieves: Csr::from_rows(achieves.into_iter()),
            consumers: Csr::from_rows(consumers.into_iter()),
            forced: vec![false; ops.len()],
            local_of: local_op,
            alive: vec![false; ops.len()],
            mark: vec![0; ops.len()],
            needed: vec![false; n_lm],
            queued: vec![false; n_lm],
            lm,
            fact_var,
            stamp: 0,
            queue: Vec::new(),
            common: Vec::new(),
        })
    }

    /// Whether `state`, whose landmark status is `status` (`lms`'s), is a dead end by the
    /// one-shot facts.
    pub(crate) fn dead_end(&mut self, lms: &Landmarks, status: &[u64], state: &[u64]) -> bool {
        for k in 0..self.alive.len() {
            self.alive[k] = self
                .consumes
                .row(k)
                .iter()
                .all(|&j| holds(state, self.fact_var[j as usize]));
        }
        self.queue.clear();
        for (r, &(l, v, goal)) in self.lm.iter().enumerate() {
            let needed = !holds(state, v) && (goal || !lms.reached(status, l));
            self.needed[r] = needed;
            self.queued[r] = needed;
            if needed {
                self.queue.push(r as u32);
            }
        }
        while let Some(r) = self.queue.pop() {
            let r = r as usize;
            self.queued[r] = false;
            // The one-shot facts every achiever left consumes.
            self.stamp = self.stamp.wrapping_add(1);
            if self.stamp == 0 {
                self.mark.fill(0);
                self.stamp = 1;
            }
            let mut first = true;
            self.common.clear();
            for &k in self.achievers.row(r) {
                if !self.alive[k as usize] {
                    continue;
                }
                self.mark[k as usize] = self.stamp;
                let c = self.consumes.row(k as usize);
                if first {
                    self.common.extend_from_slice(c);
                    first = false;
                } else {
                    self.common.retain(|j| c.contains(j));
                }
            }
            if first {
                return true;
            }
            // Each such fact goes to one of these achievers: its other consumers are out.
            for i in 0..self.common.len() {
                let j = self.common[i] as usize;
                for &k in self.consumers.row(j) {
                    let k = k as usize;
                    if !self.alive[k] || self.mark[k] == self.stamp {
                        continue;
                    }
                    self.alive[k] = false;
                    for &r2 in self.achieves.row(k) {
                        let r2 = r2 as usize;
                        if self.needed[r2] && !self.queued[r2] {
                            self.queued[r2] = true;
                            self.queue.push(r2 as u32);
                        }
                    }
                }
            }
        }
        self.forced.fill(false);
        for r in 0..self.lm.len() {
            if !self.needed[r] {
                continue;
            }
            let mut left = self
                .achievers
                .row(r)
                .iter()
                .filter(|&&k| self.alive[k as usize]);
            if let (Some(&k), None) = (left.next(), left.next()) {
                self.forced[k as usize] = true;
            }
        }
        false
    }

    /// Whether task operator `o` is, in the state last found no dead end, the only achiever
    /// left to a landmark still needed.
    #[inline]
    pub(crate) fn forced(&self, o: u32) -> bool {
        match self.local_of[o as usize] {
            u32::MAX => false,
            k => self.forced[k as usize],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::grounded::GroundOp;
    use super::super::op_tables::OpTables;
    use super::*;

    fn op(pre: &[u32], add: &[u32]) -> GroundOp {
        GroundOp {
            binding: 0,
            pre: pre.to_vec(),
            neg: Vec::new(),
            add: add.to_vec(),
            del: pre.to_vec(),
            cond: Vec::new(),
        }
    }

    fn bits(vars: &[u32]) -> Vec<u64> {
        let mut s = vec![0u64];
        for &v in vars {
            s[0] |= 1 << v;
        }
        s
    }

    /// Two days (0, 1: `today`), two planes (2, 3: `done`). Plane 2 is at airport A on both
    /// days, plane 3 at airport B on day 0 only. Operators: 0 = day 0 at A, 1 = day 0 at B,
    /// 2 = day 1 at A, 3 = day 1 at B (serves nobody).
    fn task() -> (Grounded, Landmarks) {
        let g = Grounded {
            var_fact: vec![0; 4],
            ops: vec![
                op(&[0], &[2]),
                op(&[0], &[3]),
                op(&[1], &[2]),
                op(&[1], &[]),
            ],
            init: vec![0, 1],
            goal_pos: vec![2, 3],
            ..Grounded::default()
        };
        let pre = Csr::from_rows(g.ops.iter().map(|o| o.pre.iter().copied()));
        let add = Csr::from_rows(g.ops.iter().map(|o| o.add.iter().copied()));
        let del = Csr::from_rows(g.ops.iter().map(|o| o.del.iter().copied()));
        let t = OpTables::of(&pre, &add, &del);
        let l = Landmarks::compute(4, &t, None, &g.init, &g.goal_pos, &[], || false)
            .expect("landmarks");
        (g, l)
    }

    fn check(one: &mut OneShot, l: &Landmarks, state: &[u32]) -> bool {
        let s = bits(state);
        let mut status = vec![0u64; 2 * l.words];
        l.status(None, &s, &mut status);
        one.dead_end(l, &status, &s)
    }

    #[test]
    fn two_needs_of_one_day_at_two_airports_are_a_dead_end() {
        let (g, l) = task();
        let mut one = OneShot::new(&g, 4, &l).expect("both goals consume days");
        // Day 1 spent at B: both planes need day 0, at different airports. The delete
        // relaxation still reaches both goals.
        assert!(check(&mut one, &l, &[0]));
        // At the start, plane 3 claims day 0 (at B), so plane 2 must take day 1.
        assert!(!check(&mut one, &l, &[0, 1]));
        assert!(one.forced(1), "day 0 at B: plane 3's only achiever");
        assert!(one.forced(2), "day 1 at A: the only one left to plane 2");
        assert!(!one.forced(0), "day 0 at A would strand plane 3");
        assert!(!one.forced(3), "day 1 at B achieves nothing");
        // Plane 2 done: only plane 3 is owed day 0.
        assert!(!check(&mut one, &l, &[0, 2]));
        // Day 0 spent at A: plane 3 has no achiever left.
        assert!(check(&mut one, &l, &[1, 2]));
    }

    #[test]
    fn a_fact_some_operator_adds_is_not_consumed_once() {
        let (mut g, l) = task();
        // An operator giving day 0 back (once plane 3 is done): day 0 is no longer consumed
        // once, so neither plane's landmark is read (each has an achiever spending no day).
        g.ops.push(op(&[3], &[0]));
        assert!(OneShot::new(&g, 4, &l).is_none());
        // Giving day 1 back instead leaves plane 3's landmark (day 0 at B) to read, and the
        // state with day 1 spent no longer strands plane 2 (day 1 comes back).
        g.ops.pop();
        g.ops.push(op(&[3], &[1]));
        let mut one = OneShot::new(&g, 4, &l).expect("plane 3 still consumes day 0");
        assert!(!check(&mut one, &l, &[0]));
        assert!(
            check(&mut one, &l, &[1, 2]),
            "day 0 spent at A still strands plane 3"
        );
    }

    #[test]
    fn no_landmark_achieved_by_consumers_only_costs_nothing() {
        let (mut g, l) = task();
        for o in &mut g.ops {
            o.del.clear();
        }
        assert!(OneShot::new(&g, 4, &l).is_none());
    }
}
