//! Lazy greedy best-first search as in LAMA's lama-first: open-list entries are (parent state,
//! operator) pairs queued with the parent's h; the successor is built, deduplicated and evaluated
//! only when popped. Four queues alternate: FF and landmark sum, each with a queue of preferred
//! operators (FF's helpful actions) boosted on progress. A state where a landmark that no operator
//! achieves is still needed is a dead end. The search works on bit vectors; the state store
//! (`store.rs`) keeps every state reached, packed by mutex groups.

use super::ground::{GroundCond, GroundOp, Grounded};
use super::heuristic::{Csr, Ff, INF};
use super::landmarks::{Landmarks, OpTables};
use super::mutex::Mutexes;
use super::packing::Packing;
use super::store::StateStore;
use super::task::Task;
use super::{Guard, Outcome, Plan, PlanReport, PlanStep};
use std::collections::VecDeque;
use std::time::Instant;

const NONE: u32 = u32::MAX;
/// Wall-clock budget of the h² mutex fixpoint (about 0.2 s on visitall p06's 5,000 variables).
const MUTEX_BUDGET: std::time::Duration = std::time::Duration::from_secs(1);

#[inline]
fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

/// A bucket queue of (parent state, operator) entries keyed by the parent's h, FIFO within a key.
#[derive(Default)]
struct Queue {
    buckets: Vec<VecDeque<(u32, u32)>>,
    /// No entries below this key.
    min: usize,
    len: usize,
}

impl Queue {
    fn push(&mut self, h: u32, entry: (u32, u32)) {
        let h = h as usize;
        if self.buckets.len() <= h {
            self.buckets.resize_with(h + 1, VecDeque::new);
        }
        self.buckets[h].push_back(entry);
        self.min = self.min.min(h);
        self.len += 1;
    }
    fn pop(&mut self) -> Option<(u32, u32)> {
        while self.min < self.buckets.len() {
            if let Some(e) = self.buckets[self.min].pop_front() {
                self.len -= 1;
                return Some(e);
            }
            self.min += 1;
        }
        None
    }
    fn is_empty(&self) -> bool {
        self.len == 0
    }
}
const ENTRY_BYTES: usize = 8;

/// The flat operator tables of the search.
struct Ops {
    pre: Csr,
    neg: Csr,
    add: Csr,
    del: Csr,
    /// Successor order: operators without preconditions, then by first precondition, then index.
    rank: Vec<u32>,
    /// Conditional effects: per operator its effect ids, per effect its condition and changes.
    /// Only read when `has_cond` (a STRIPS task pays one branch per successor).
    has_cond: bool,
    cond_of: Csr,
    cpre: Csr,
    cneg: Csr,
    cadd: Csr,
    cdel: Csr,
}

impl Ops {
    fn new(g: &Grounded) -> Ops {
        let mut order: Vec<u32> = (0..g.ops.len() as u32).collect();
        order.sort_by_key(|&o| g.ops[o as usize].pre.first().map_or(-1, |&v| i64::from(v)));
        let mut rank = vec![0; g.ops.len()];
        for (r, &o) in order.iter().enumerate() {
            rank[o as usize] = r as u32;
        }
        let conds: Vec<&GroundCond> = g.ops.iter().flat_map(|o| &o.cond).collect();
        let mut next = 0u32;
        let cond_of = Csr::from_rows(g.ops.iter().map(|o| {
            let r = next..next + o.cond.len() as u32;
            next = r.end;
            r
        }));
        Ops {
            rank,
            has_cond: g.has_cond,
            cond_of,
            cpre: Csr::from_rows(conds.iter().map(|c| c.pre.iter().copied())),
            cneg: Csr::from_rows(conds.iter().map(|c| c.neg.iter().copied())),
            cadd: Csr::from_rows(conds.iter().map(|c| c.add.iter().copied())),
            cdel: Csr::from_rows(conds.iter().map(|c| c.del.iter().copied())),
            pre: Csr::from_rows(g.ops.iter().map(|o| o.pre.iter().copied())),
            neg: Csr::from_rows(g.ops.iter().map(|o| o.neg.iter().copied())),
            add: Csr::from_rows(g.ops.iter().map(|o| o.add.iter().copied())),
            del: Csr::from_rows(g.ops.iter().map(|o| o.del.iter().copied())),
        }
    }
    /// Whether no negative precondition of `o` holds in `s`.
    #[inline]
    fn neg_ok(&self, s: &[u64], o: u32) -> bool {
        !self.neg.row(o as usize).iter().any(|&v| holds(s, v))
    }
    /// Writes the successor of `s` by `o` into `out`: every delete (of the operator and of its
    /// conditional effects whose condition holds in `s`), then every add.
    #[inline]
    fn apply(&self, s: &[u64], o: u32, out: &mut [u64]) {
        out.copy_from_slice(s);
        for &d in self.del.row(o as usize) {
            out[(d / 64) as usize] &= !(1 << (d % 64));
        }
        if self.has_cond {
            for &c in self.cond_of.row(o as usize) {
                if self.fires(s, c) {
                    for &d in self.cdel.row(c as usize) {
                        out[(d / 64) as usize] &= !(1 << (d % 64));
                    }
                }
            }
        }
        for &a in self.add.row(o as usize) {
            out[(a / 64) as usize] |= 1 << (a % 64);
        }
        if self.has_cond {
            for &c in self.cond_of.row(o as usize) {
                if self.fires(s, c) {
                    for &a in self.cadd.row(c as usize) {
                        out[(a / 64) as usize] |= 1 << (a % 64);
                    }
                }
            }
        }
    }
    /// Whether conditional effect `c`'s condition holds in `s`.
    fn fires(&self, s: &[u64], c: u32) -> bool {
        self.cpre.row(c as usize).iter().all(|&v| holds(s, v))
            && !self.cneg.row(c as usize).iter().any(|&v| holds(s, v))
    }
}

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
    let ops = Ops::new(g);
    if let Some(stop) = guard.check_resident() {
        report.outcome = stop.into_outcome();
        return report;
    }
    if is_goal(&init) {
        let mut store = StateStore::new(words, None);
        if let Some(root) = store.insert(&init, NONE, NONE) {
            report.outcome = Outcome::Solved(extract(task, g, &store, root));
        }
        return report;
    }
    // The FF relaxation of a conditional effect is an operator of its own (the action's and the
    // condition's preconditions, the effect's adds); `owner` maps it back to its action.
    let n_ops = g.ops.len() as u32;
    let (relaxed, owner) = relaxed_ops(g);
    let mut ff = Ff::new(n, relaxed.as_deref().unwrap_or(&g.ops), &goal);
    let owner = |o: u32| {
        if o < n_ops {
            o
        } else {
            owner[(o - n_ops) as usize]
        }
    };
    let tables = OpTables {
        pre: &ops.pre,
        add: &ops.add,
        del: &ops.del,
        n_ops: g.ops.len(),
    };
    // h² mutexes only sharpen the landmark orderings and pack states: on a task so large that
    // they take more than MUTEX_BUDGET, search without them.
    // With conditional effects both are off: the h² fixpoint and the landmark graph read only
    // unconditional effects, and would be unsound (search without them is not).
    let mutex_start = Instant::now();
    let mutexes = (!g.has_cond)
        .then(|| {
            Mutexes::compute(
                n,
                &ops.pre,
                &ops.add,
                &ops.del,
                g.ops.len(),
                &g.init,
                || guard.check_now().is_some() || mutex_start.elapsed() > MUTEX_BUDGET,
            )
        })
        .flatten();
    let lms = (!g.has_cond)
        .then(|| {
            Landmarks::compute(n, &tables, mutexes.as_ref(), &g.init, &goal, || {
                guard.check_now().is_some()
            })
        })
        .flatten();
    let packing = mutexes.as_ref().and_then(|m| Packing::new(n, m, words));
    drop(mutexes);
    let mut store = StateStore::new(words, packing);
    let mut parent_state = vec![0u64; words];
    let mut unpacked = NONE;
    let lw = lms.as_ref().map_or(0, |l| 2 * l.words);
    // Landmark status (reached, future) per stored state.
    let mut status_arena: Vec<u64> = Vec::new();
    let mut status = vec![0u64; lw];
    let mut open: [Queue; 4] = Default::default();
    let mut priority = [0i64; 4];
    let n_queues = if lms.is_some() { 4 } else { 2 };
    open[0].push(0, (NONE, NONE));
    let mut best_h = INF;
    let mut best_lm = INF;
    let mut state = vec![0u64; words];
    let mut succ = vec![0u64; words];
    let mut preferred = vec![false; g.ops.len()];
    let mut pref_list: Vec<u32> = Vec::new();
    let mut applicable: Vec<u32> = Vec::new();
    loop {
        if let Some(m) = guard.check().or_else(|| {
            let entries: usize = open.iter().map(|q| q.len).sum();
            guard.memory(store.bytes() + status_arena.len() * 8 + entries * ENTRY_BYTES)
        }) {
            report.outcome = m.into_outcome();
            return report;
        }
        // Alternate between the queues, lowest priority value first.
        let q = (0..n_queues)
            .filter(|&q| !open[q].is_empty())
            .min_by_key(|&q| priority[q])
            .unwrap_or(0);
        let Some((parent, op)) = open[q].pop() else {
            report.outcome = Outcome::Unsolvable(format!(
                "search space exhausted: all {} reachable states were explored without reaching the goal",
                store.len()
            ));
            return report;
        };
        priority[q] += 1;
        if parent == NONE {
            state.copy_from_slice(&init);
        } else {
            // Entries of one parent are queued together: unpack it once for them.
            if unpacked != parent {
                store.state(parent, &mut parent_state);
                unpacked = parent;
            }
            ops.apply(&parent_state, op, &mut state);
        }
        let Some(id) = store.insert(&state, parent, op) else {
            continue;
        };
        let mut hl = 0;
        if let Some(l) = &lms {
            if parent == NONE {
                l.initial(&state, &mut status);
            } else {
                l.progress(
                    &status_arena[parent as usize * lw..][..lw],
                    &state,
                    &mut status,
                );
            }
            status_arena.extend_from_slice(&status);
            hl = l.count(&status);
            if l.dead_end(&status) {
                report.expanded += 1;
                continue;
            }
        }
        report.expanded += 1;
        let h = ff.evaluate(&state);
        if h == INF {
            continue;
        }
        if h < best_h || (lms.is_some() && hl < best_lm) {
            best_h = best_h.min(h);
            best_lm = best_lm.min(hl);
            priority[1] -= 1000;
            priority[3] -= 1000;
        }
        for &o in &pref_list {
            preferred[o as usize] = false;
        }
        pref_list.clear();
        for &o in &ff.relaxed_plan {
            let o = owner(o);
            if !preferred[o as usize] && ff.pre_holds(o) && ops.neg_ok(&state, o) {
                preferred[o as usize] = true;
                pref_list.push(o);
            }
        }
        applicable.clear();
        applicable.extend(
            ff.applicable
                .iter()
                .copied()
                .filter(|&o| o < n_ops && ops.neg_ok(&state, o)),
        );
        // Preferred successors first, so they get the earlier queue positions; else by rank.
        applicable.sort_unstable_by_key(|&o| (!preferred[o as usize], ops.rank[o as usize]));
        for &o in &applicable {
            report.generated += 1;
            ops.apply(&state, o, &mut succ);
            if is_goal(&succ) {
                if let Some(sid) = store.insert(&succ, id, o) {
                    report.outcome = Outcome::Solved(extract(task, g, &store, sid));
                    return report;
                }
                continue;
            }
            open[0].push(h, (id, o));
            if preferred[o as usize] {
                open[1].push(h, (id, o));
            }
            if lms.is_some() {
                open[2].push(hl, (id, o));
                if preferred[o as usize] {
                    open[3].push(hl, (id, o));
                }
            }
        }
    }
}

fn extract(task: &Task, g: &Grounded, store: &StateStore, mut id: u32) -> Plan {
    let mut steps = Vec::new();
    while store.via[id as usize] != NONE {
        let op = &g.ops[store.via[id as usize] as usize];
        let (ai, args) = &g.bindings[op.binding as usize];
        id = store.parent[id as usize];
        if task.actions[*ai as usize].aux {
            continue;
        }
        steps.push(PlanStep {
            action: task.actions[*ai as usize].name.clone(),
            args: args
                .iter()
                .map(|&o| task.objects[o as usize].clone())
                .collect(),
        });
    }
    steps.reverse();
    Plan { steps }
}

/// With conditional effects: the operators and one relaxed operator per conditional effect, and
/// the owner of each of the latter. `None` for a task without conditional effects.
fn relaxed_ops(g: &Grounded) -> (Option<Vec<GroundOp>>, Vec<u32>) {
    if !g.has_cond {
        return (None, Vec::new());
    }
    let mut ops = g.ops.clone();
    let mut owner = Vec::new();
    for (o, op) in g.ops.iter().enumerate() {
        for c in &op.cond {
            let mut pre = op.pre.clone();
            pre.extend(&c.pre);
            pre.sort_unstable();
            pre.dedup();
            ops.push(GroundOp {
                binding: op.binding,
                pre,
                neg: Vec::new(),
                add: c.add.clone(),
                del: Vec::new(),
                cond: Vec::new(),
            });
            owner.push(o as u32);
        }
    }
    (Some(ops), owner)
}
