//! The FF heuristic (Hoffmann & Nebel 2001): a relaxed plan extracted from h_add best supporters,
//! with preferred operators (relaxed-plan actions applicable in the evaluated state).
//! Negative preconditions and delete effects are ignored in the relaxation. Operators from
//! `cond_from` on are conditional effects, each with its owner action: the relaxed plan holds
//! actions, each counted once however many of its effects it uses (as Fast Downward counts them;
//! counting each effect made a day of maintenance that serves five planes cost five). Operators
//! from `zero_from` on are the rules of derived predicates (`axioms.rs`): they cost nothing and
//! are not counted in the relaxed plan, though their conditions are traced back through it. All
//! tables are flat (CSR) arrays built once; an evaluation allocates nothing.

use super::grounded::GroundOp;
use super::op_tables::Csr;

pub(crate) const INF: u32 = u32::MAX;

pub(crate) struct Ff {
    /// For each variable, the operators having it as a precondition.
    pre_of: Csr,
    pre: Csr,
    add: Csr,
    /// Operators without positive preconditions.
    no_pre: Vec<u32>,
    goal: Vec<u32>,
    is_goal: Vec<bool>,
    cost: Vec<u32>,
    supporter: Vec<u32>,
    /// Per operator: (preconditions not yet reached, h_add cost so far).
    counters: Vec<(u32, u32)>,
    /// The initial value of `counters`: (number of preconditions, the operator's own cost).
    fresh: Vec<(u32, u32)>,
    /// Operators from this index on are conditional effects (owned by `owner`) or rules.
    cond_from: usize,
    /// Per conditional effect (from `cond_from`), the action it belongs to.
    owner: Vec<u32>,
    /// Operators from this index on are zero-cost rules.
    zero_from: usize,
    /// Per operator, whether extraction used it (for an action: whether it is in the plan).
    marked: Vec<bool>,
    /// The conditional effects and rules marked during extraction (to unmark them).
    marked_rules: Vec<u32>,
    buckets: Vec<Vec<u32>>,
    stack: Vec<u32>,
    /// The actions of the last relaxed plan (never a conditional effect or rule), each once.
    pub(crate) relaxed_plan: Vec<u32>,
    /// The operators whose positive preconditions all have cost 0 (found while propagating cost 0,
    /// which is always done completely): those that hold in the evaluated state, and with
    /// zero-cost rules also derived atoms the rules reach, which the search checks itself.
    pub(crate) applicable: Vec<u32>,
}

impl Ff {
    /// The heuristic over `ops`: actions, then from `owner.len()` before `zero_from` the
    /// conditional effects (`owner` gives each one's action), then zero-cost rules.
    pub(crate) fn new(
        n_vars: usize,
        ops: &[GroundOp],
        owner: &[u32],
        zero_from: usize,
        goal: &[u32],
    ) -> Ff {
        let mut rows: Vec<Vec<u32>> = vec![Vec::new(); n_vars];
        let mut no_pre = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            if op.pre.is_empty() {
                no_pre.push(i as u32);
            }
            for &p in &op.pre {
                rows[p as usize].push(i as u32);
            }
        }
        let mut is_goal = vec![false; n_vars];
        for &g in goal {
            is_goal[g as usize] = true;
        }
        Ff {
            pre_of: Csr::from_rows(rows.into_iter()),
            pre: Csr::from_rows(ops.iter().map(|o| o.pre.iter().copied())),
            add: Csr::from_rows(ops.iter().map(|o| o.add.iter().copied())),
            no_pre,
            goal: goal.to_vec(),
            is_goal,
            cost: vec![INF; n_vars],
            supporter: vec![u32::MAX; n_vars],
            counters: vec![(0, 1); ops.len()],
            fresh: ops
                .iter()
                .enumerate()
                .map(|(i, o)| (o.pre.len() as u32, u32::from(i < zero_from)))
                .collect(),
            cond_from: zero_from - owner.len(),
            owner: owner.to_vec(),
            zero_from,
            marked: vec![false; ops.len()],
            marked_rules: Vec::new(),
            buckets: vec![Vec::new()],
            stack: Vec::new(),
            relaxed_plan: Vec::new(),
            applicable: Vec::new(),
        }
    }

    /// h_FF of the bit-packed state, `INF` for a relaxed dead end. Fills `relaxed_plan` with the
    /// relaxed plan's operators and `applicable` with the operators whose positive preconditions
    /// hold in the state.
    pub(crate) fn evaluate(&mut self, state: &[u64]) -> u32 {
        self.relaxed_plan.clear();
        self.applicable.clear();
        self.applicable.extend_from_slice(&self.no_pre);
        self.cost.fill(INF);
        self.counters.copy_from_slice(&self.fresh);
        for b in &mut self.buckets {
            b.clear();
        }
        let mut goals_left = self.goal.len();
        for (w, &bits) in state.iter().enumerate() {
            let mut b = bits;
            while b != 0 {
                let v = w * 64 + b.trailing_zeros() as usize;
                b &= b - 1;
                if v < self.cost.len() {
                    self.cost[v] = 0;
                    self.buckets[0].push(v as u32);
                }
            }
        }
        for i in 0..self.no_pre.len() {
            let o = self.no_pre[i];
            self.fire(o, self.fresh[o as usize].1);
        }
        let mut c = 0usize;
        while c < self.buckets.len() && (goals_left > 0 || c == 0) {
            while let Some(v) = self.buckets[c].pop() {
                let v = v as usize;
                if self.cost[v] as usize != c {
                    continue;
                }
                if self.is_goal[v] {
                    goals_left -= 1;
                    // Cost 0 is propagated completely, for `applicable`.
                    if goals_left == 0 && c > 0 {
                        break;
                    }
                }
                let (s, e) = (
                    self.pre_of.start[v] as usize,
                    self.pre_of.start[v + 1] as usize,
                );
                for k in s..e {
                    let o = self.pre_of.items[k] as usize;
                    let (left, oc) = &mut self.counters[o];
                    *oc = oc.saturating_add(c as u32);
                    *left -= 1;
                    if *left == 0 {
                        let oc = *oc;
                        if c == 0 {
                            self.applicable.push(o as u32);
                        }
                        self.fire(o as u32, oc);
                    }
                }
            }
            c += 1;
        }
        if self.goal.iter().any(|&g| self.cost[g as usize] == INF) {
            return INF;
        }
        // Relaxed plan extraction from best supporters.
        self.stack.clear();
        self.stack.extend_from_slice(&self.goal);
        while let Some(v) = self.stack.pop() {
            if self.cost[v as usize] == 0 {
                continue;
            }
            let o = self.supporter[v as usize];
            if o == u32::MAX || self.marked[o as usize] {
                continue;
            }
            self.marked[o as usize] = true;
            if (o as usize) < self.cond_from {
                self.relaxed_plan.push(o);
            } else {
                self.marked_rules.push(o);
                // A conditional effect puts its action in the plan, once. Marking the action
                // skips its own preconditions later: they are among the effect's, already traced.
                if (o as usize) < self.zero_from {
                    let a = self.owner[o as usize - self.cond_from];
                    if !self.marked[a as usize] {
                        self.marked[a as usize] = true;
                        self.relaxed_plan.push(a);
                    }
                }
            }
            self.stack.extend_from_slice(self.pre.row(o as usize));
        }
        for &o in self.relaxed_plan.iter().chain(&self.marked_rules) {
            self.marked[o as usize] = false;
        }
        self.marked_rules.clear();
        self.relaxed_plan.len() as u32
    }

    /// Whether operator `o`'s positive preconditions hold in the last evaluated state.
    #[inline]
    pub(crate) fn pre_holds(&self, o: u32) -> bool {
        self.counters[o as usize] == (0, 1)
    }

    #[inline]
    fn fire(&mut self, o: u32, c: u32) {
        let (s, e) = (
            self.add.start[o as usize] as usize,
            self.add.start[o as usize + 1] as usize,
        );
        for k in s..e {
            let a = self.add.items[k] as usize;
            if c < self.cost[a] {
                self.cost[a] = c;
                self.supporter[a] = o;
                let b = c as usize;
                if self.buckets.len() <= b {
                    self.buckets.resize_with(b + 1, Vec::new);
                }
                self.buckets[b].push(a as u32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn op(pre: &[u32], add: &[u32]) -> GroundOp {
        GroundOp {
            binding: 0,
            pre: pre.to_vec(),
            neg: Vec::new(),
            add: add.to_vec(),
            del: Vec::new(),
            cond: Vec::new(),
        }
    }

    #[test]
    fn an_action_is_counted_once_however_many_of_its_effects_the_plan_uses() {
        // Action 0 (needs 0) has two conditional effects, adding 1 and 2; action 1 adds 3.
        let ops = [
            op(&[0], &[]),
            op(&[0], &[3]),
            op(&[0], &[1]),
            op(&[0], &[2]),
        ];
        let mut ff = Ff::new(4, &ops, &[0, 0], 4, &[1, 2, 3]);
        assert_eq!(ff.evaluate(&[0b1]), 2);
        let mut plan = ff.relaxed_plan.clone();
        plan.sort_unstable();
        assert_eq!(plan, vec![0, 1], "actions, not effects");
        // Evaluated again (nothing left marked), with goal 1 already true.
        assert_eq!(ff.evaluate(&[0b11]), 2);
        assert_eq!(ff.evaluate(&[0b1011]), 1);
        assert_eq!(ff.relaxed_plan, vec![0]);
    }

    #[test]
    fn without_conditional_effects_each_operator_counts() {
        let ops = [op(&[0], &[1]), op(&[1], &[2])];
        let mut ff = Ff::new(3, &ops, &[], 2, &[2]);
        assert_eq!(ff.evaluate(&[0b1]), 2);
        assert!(ff.pre_holds(0) && !ff.pre_holds(1));
    }
}
