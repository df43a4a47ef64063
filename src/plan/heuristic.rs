//! The FF heuristic (Hoffmann & Nebel 2001): a relaxed plan extracted from h_add best supporters,
//! with preferred operators (relaxed-plan actions applicable in the evaluated state).
//! Negative preconditions and delete effects are ignored in the relaxation.

use super::ground::GroundOp;

pub(crate) const INF: u32 = u32::MAX;

pub(crate) struct Ff {
    /// For each variable, the operators having it as a precondition.
    pre_of: Vec<Vec<u32>>,
    /// Operators without positive preconditions.
    no_pre: Vec<u32>,
    cost: Vec<u32>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    marked: Vec<bool>,
    buckets: Vec<Vec<u32>>,
    stack: Vec<u32>,
    pub(crate) relaxed_plan: Vec<u32>,
}

impl Ff {
    pub(crate) fn new(n_vars: usize, ops: &[GroundOp]) -> Ff {
        let mut pre_of = vec![Vec::new(); n_vars];
        let mut no_pre = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            if op.pre.is_empty() {
                no_pre.push(i as u32);
            }
            for &p in &op.pre {
                pre_of[p as usize].push(i as u32);
            }
        }
        Ff {
            pre_of,
            no_pre,
            cost: vec![INF; n_vars],
            supporter: vec![u32::MAX; n_vars],
            unsat: vec![0; ops.len()],
            op_cost: vec![INF; ops.len()],
            marked: vec![false; ops.len()],
            buckets: Vec::new(),
            stack: Vec::new(),
            relaxed_plan: Vec::new(),
        }
    }

    /// h_FF of the state (`holds(v)` = variable v true), `INF` for a relaxed dead end. Fills
    /// `relaxed_plan` with the relaxed plan's operators.
    pub(crate) fn evaluate(
        &mut self,
        ops: &[GroundOp],
        holds: impl Fn(u32) -> bool,
        goal: &[u32],
    ) -> u32 {
        self.relaxed_plan.clear();
        self.cost.fill(INF);
        self.supporter.fill(u32::MAX);
        for (i, op) in ops.iter().enumerate() {
            self.unsat[i] = op.pre.len() as u32;
            self.op_cost[i] = 1;
        }
        for b in &mut self.buckets {
            b.clear();
        }
        if self.buckets.is_empty() {
            self.buckets.push(Vec::new());
        }
        for v in 0..self.cost.len() as u32 {
            if holds(v) {
                self.cost[v as usize] = 0;
                self.buckets[0].push(v);
            }
        }
        let mut goals_left = goal.iter().filter(|&&g| self.cost[g as usize] != 0).count();
        for i in 0..self.no_pre.len() {
            let o = self.no_pre[i];
            self.fire(ops, o);
        }
        let mut c = 0usize;
        while c < self.buckets.len() && goals_left > 0 {
            while let Some(v) = self.buckets[c].pop() {
                if self.cost[v as usize] as usize != c {
                    continue;
                }
                if c > 0 && goal.contains(&v) {
                    goals_left -= 1;
                }
                for k in 0..self.pre_of[v as usize].len() {
                    let o = self.pre_of[v as usize][k] as usize;
                    self.op_cost[o] = self.op_cost[o].saturating_add(c as u32);
                    self.unsat[o] -= 1;
                    if self.unsat[o] == 0 {
                        self.fire(ops, o as u32);
                    }
                }
            }
            c += 1;
        }
        if goal.iter().any(|&g| self.cost[g as usize] == INF) {
            return INF;
        }
        // Relaxed plan extraction from best supporters.
        self.stack.clear();
        self.stack.extend_from_slice(goal);
        while let Some(v) = self.stack.pop() {
            if self.cost[v as usize] == 0 {
                continue;
            }
            let o = self.supporter[v as usize];
            if o == u32::MAX || self.marked[o as usize] {
                continue;
            }
            self.marked[o as usize] = true;
            self.relaxed_plan.push(o);
            self.stack.extend_from_slice(&ops[o as usize].pre);
        }
        for &o in &self.relaxed_plan {
            self.marked[o as usize] = false;
        }
        self.relaxed_plan.len() as u32
    }

    fn fire(&mut self, ops: &[GroundOp], o: u32) {
        let c = self.op_cost[o as usize];
        for &a in &ops[o as usize].add {
            if c < self.cost[a as usize] {
                self.cost[a as usize] = c;
                self.supporter[a as usize] = o;
                let b = c as usize;
                if self.buckets.len() <= b {
                    self.buckets.resize_with(b + 1, Vec::new);
                }
                self.buckets[b].push(a);
            }
        }
    }
}
