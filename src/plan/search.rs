//! Lazy greedy best-first search with the FF heuristic and preferred operators in a dual queue with
//! LAMA-style boosting; duplicate detection over bit-packed states stored in one arena.

use super::ground::Grounded;
use super::heuristic::{Ff, INF};
use super::task::Task;
use super::{Guard, Outcome, Plan, PlanReport, PlanStep};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

/// Bit-packed states in one arena, with a hash index for duplicate detection.
struct StateStore {
    words: usize,
    arena: Vec<u64>,
    heads: HashMap<u64, u32>,
    next: Vec<u32>,
    parent: Vec<u32>,
    via: Vec<u32>,
}

fn hash(s: &[u64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &w in s {
        h = (h ^ w).wrapping_mul(0x0100_0000_01b3).rotate_left(29);
    }
    h
}

impl StateStore {
    fn get(&self, id: u32) -> &[u64] {
        let o = id as usize * self.words;
        &self.arena[o..o + self.words]
    }
    /// Inserts the state; `None` when it was already stored.
    fn insert(&mut self, s: &[u64], parent: u32, via: u32) -> Option<u32> {
        let h = hash(s);
        let mut cur = self.heads.get(&h).copied().unwrap_or(u32::MAX);
        let head = cur;
        while cur != u32::MAX {
            if self.get(cur) == s {
                return None;
            }
            cur = self.next[cur as usize];
        }
        let id = self.parent.len() as u32;
        self.arena.extend_from_slice(s);
        self.next.push(head);
        self.parent.push(parent);
        self.via.push(via);
        self.heads.insert(h, id);
        Some(id)
    }
    fn bytes(&self) -> usize {
        self.arena.len() * 8 + self.parent.len() * 12 + self.heads.len() * 24
    }
}

fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

type Queue = BinaryHeap<Reverse<(u32, u64, u32)>>;

pub(crate) fn search(task: &Task, g: &Grounded, guard: &mut Guard) -> PlanReport {
    let started = Instant::now();
    let mut report = PlanReport::new("built-in", Outcome::Error(String::new()), started);
    report.facts = g.facts.len();
    report.ground_actions = g.ops.len();
    if let Some(why) = &g.unsolvable {
        report.outcome = Outcome::Unsolvable(format!("relaxed reachability: {why}"));
        return report;
    }
    let n = g.var_fact.len();
    let words = n.div_ceil(64).max(1);
    let mut store = StateStore {
        words,
        arena: Vec::new(),
        heads: HashMap::new(),
        next: Vec::new(),
        parent: Vec::new(),
        via: Vec::new(),
    };
    let mut init = vec![0u64; words];
    for &v in &g.init {
        init[(v / 64) as usize] |= 1 << (v % 64);
    }
    let is_goal = |s: &[u64]| {
        g.goal_pos.iter().all(|&v| holds(s, v)) && !g.goal_neg.iter().any(|&v| holds(s, v))
    };
    let mut goal = g.goal_pos.clone();
    goal.sort_unstable();
    goal.dedup();
    // Successor generator: operators indexed by their first precondition.
    let mut by_first: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut no_pre = Vec::new();
    for (i, op) in g.ops.iter().enumerate() {
        match op.pre.first() {
            Some(&p) => by_first[p as usize].push(i as u32),
            None => no_pre.push(i as u32),
        }
    }
    let applicable = |s: &[u64], op: u32| {
        let op = &g.ops[op as usize];
        op.pre.iter().all(|&v| holds(s, v)) && !op.neg.iter().any(|&v| holds(s, v))
    };
    let Some(root) = store.insert(&init, u32::MAX, u32::MAX) else {
        return report;
    };
    let mut ff = Ff::new(n, &g.ops);
    if is_goal(&init) {
        report.outcome = Outcome::Solved(extract(task, g, &store, root));
        return report;
    }
    let mut closed = vec![false];
    let mut open: [Queue; 2] = [BinaryHeap::new(), BinaryHeap::new()];
    let mut priority = [0i64; 2];
    let mut order = 0u64;
    open[0].push(Reverse((0, order, root)));
    let mut best_h = INF;
    let mut succ = vec![0u64; words];
    let mut preferred = vec![false; g.ops.len()];
    let mut pref_list: Vec<u32> = Vec::new();
    loop {
        if let Some(m) = guard
            .check()
            .or_else(|| guard.memory(store.bytes() + (open[0].len() + open[1].len()) * 16))
        {
            report.outcome = Outcome::LimitReached(m);
            return report;
        }
        // Alternate between the queues, lowest priority value first.
        let q = if open[1].is_empty() {
            0
        } else if open[0].is_empty() || priority[1] <= priority[0] {
            1
        } else {
            0
        };
        let Some(Reverse((_, _, id))) = open[q].pop() else {
            report.outcome = Outcome::Unsolvable(format!(
                "search space exhausted: all {} reachable states were explored without reaching the goal",
                store.parent.len()
            ));
            return report;
        };
        priority[q] += 1;
        if closed[id as usize] {
            continue;
        }
        closed[id as usize] = true;
        report.expanded += 1;
        let state = store.get(id).to_vec();
        let h = ff.evaluate(&g.ops, |v| holds(&state, v), &goal);
        if h == INF {
            continue;
        }
        if h < best_h {
            best_h = h;
            priority[1] -= 1000;
        }
        for &o in &pref_list {
            preferred[o as usize] = false;
        }
        pref_list.clear();
        for &o in &ff.relaxed_plan {
            if applicable(&state, o) {
                preferred[o as usize] = true;
                pref_list.push(o);
            }
        }
        let candidates = no_pre.iter().copied().chain(
            (0..n as u32)
                .filter(|&v| holds(&state, v))
                .flat_map(|v| by_first[v as usize].iter().copied()),
        );
        // Preferred successors first, so they get the earlier queue positions.
        let mut ops: Vec<u32> = candidates.filter(|&o| applicable(&state, o)).collect();
        ops.sort_by_key(|&o| !preferred[o as usize]);
        for o in ops {
            succ.copy_from_slice(&state);
            let op = &g.ops[o as usize];
            for &d in &op.del {
                succ[(d / 64) as usize] &= !(1 << (d % 64));
            }
            for &a in &op.add {
                succ[(a / 64) as usize] |= 1 << (a % 64);
            }
            let Some(sid) = store.insert(&succ, id, o) else {
                continue;
            };
            closed.push(false);
            report.generated += 1;
            if is_goal(&succ) {
                report.outcome = Outcome::Solved(extract(task, g, &store, sid));
                return report;
            }
            order += 1;
            open[0].push(Reverse((h, order, sid)));
            if preferred[o as usize] {
                open[1].push(Reverse((h, order, sid)));
            }
        }
    }
}

fn extract(task: &Task, g: &Grounded, store: &StateStore, mut id: u32) -> Plan {
    let mut steps = Vec::new();
    while store.via[id as usize] != u32::MAX {
        let op = &g.ops[store.via[id as usize] as usize];
        let (ai, args) = &g.bindings[op.binding as usize];
        steps.push(PlanStep {
            action: task.actions[*ai as usize].name.clone(),
            args: args
                .iter()
                .map(|&o| task.objects[o as usize].clone())
                .collect(),
        });
        id = store.parent[id as usize];
    }
    steps.reverse();
    Plan { steps }
}
