//! Lazy greedy best-first search as in LAMA's lama-first: open-list entries are (parent state,
//! operator) pairs queued with the parent's h; the successor is built, deduplicated and evaluated
//! only when popped. Four queues alternate: FF and landmark sum, each with a queue of preferred
//! operators (FF's helpful actions) boosted on progress. A state where a landmark that no operator
//! achieves is still needed is a dead end. The search works on bit vectors; the state store
//! (`store.rs`) keeps every state reached, packed by mutex groups. With derived predicates, every
//! state built (the initial one, each successor) has its derived atoms recomputed before it is
//! stored, tested or evaluated (`axioms.rs`). FF and the landmark graph read one relaxation
//! (`complement.rs`): negative literals as facts (as a finite-domain encoding has them), each
//! conditional effect an operator of its own, each rule a zero-cost operator.

use super::axioms::AxiomEval;
use super::complement::{relaxed_ops, Complements};
use super::disjunctive;
use super::grounded::{GroundCond, Grounded};
use super::guard::Guard;
use super::heuristic::{Ff, INF};
use super::landmarks::Landmarks;
use super::mutex::{CondTables, Mutexes};
use super::one_shot::OneShot;
use super::op_tables::{Csr, OpTables, RelaxedTables};
use super::outcome::{Outcome, PlanReport};
use super::packing::Packing;
use super::plan_text::{Plan, PlanStep};
use super::store::StateStore;
use super::task::Task;
use std::collections::VecDeque;
use std::time::Instant;

pub(super) const NONE: u32 = u32::MAX;
/// Wall-clock budget of the h² mutex fixpoint (about 0.2 s on visitall p06's 5,000 variables).
const MUTEX_BUDGET: std::time::Duration = std::time::Duration::from_secs(1);

#[inline]
pub(super) fn holds(s: &[u64], v: u32) -> bool {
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
pub(super) struct Ops {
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
    pub(super) fn new(g: &Grounded) -> Ops {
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
    /// The tables the landmark graph reads, without a relaxation of their own.
    pub(super) fn tables(&self) -> OpTables<'_> {
        OpTables::of(&self.pre, &self.add, &self.del)
    }
    /// Whether every positive precondition of `o` holds in `s` (with derived predicates, FF's
    /// cost-0 facts include derived atoms its zero-cost rules reach, not only the state's).
    #[inline]
    pub(super) fn pre_ok(&self, s: &[u64], o: u32) -> bool {
        self.pre.row(o as usize).iter().all(|&v| holds(s, v))
    }
    /// Whether no negative precondition of `o` holds in `s`.
    #[inline]
    pub(super) fn neg_ok(&self, s: &[u64], o: u32) -> bool {
        !self.neg.row(o as usize).iter().any(|&v| holds(s, v))
    }
    /// Writes the successor of `s` by `o` into `out`: every delete (of the operator and of its
    /// conditional effects whose condition holds in `s`), then every add.
    #[inline]
    pub(super) fn apply(&self, s: &[u64], o: u32, out: &mut [u64]) {
        out.copy_from_slice(s);
        for &d in self.del.row(o as usize) {
            out[(d / 64) as usize] &= !(1 << (d % 64));
        }
        if self.has_cond {
            self.apply_cond(s, o, out);
            return;
        }
        for &a in self.add.row(o as usize) {
            out[(a / 64) as usize] |= 1 << (a % 64);
        }
    }
    /// The rest of [`Ops::apply`] with conditional effects: their deletes, then every add.
    fn apply_cond(&self, s: &[u64], o: u32, out: &mut [u64]) {
        for &c in self.cond_of.row(o as usize) {
            if self.fires(s, c) {
                for &d in self.cdel.row(c as usize) {
                    out[(d / 64) as usize] &= !(1 << (d % 64));
                }
            }
        }
        for &a in self.add.row(o as usize) {
            out[(a / 64) as usize] |= 1 << (a % 64);
        }
        for &c in self.cond_of.row(o as usize) {
            if self.fires(s, c) {
                for &a in self.cadd.row(c as usize) {
                    out[(a / 64) as usize] |= 1 << (a % 64);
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
    if !g.unsolvable.is_empty() {
        let why: Vec<String> = g.unsolvable.iter().map(ToString::to_string).collect();
        report.outcome = Outcome::Unsolvable(format!("relaxed reachability: {}", why.join("; ")));
        return report;
    }
    // The state: the task's variables, then the complements the relaxation reads. A STRIPS model
    // keeps negative preconditions invisible to the relaxation, as it was measured: of the STRIPS
    // benchmarks only termes and pizzaiolo read one, and termes p15 took 6x longer with them
    // (p20 half as long); beyond STRIPS they made nurikabe, psr, fridge 10-20x faster.
    let comp = if task.beyond_strips {
        Complements::new(g)
    } else {
        Complements::none(g)
    };
    let n_basic = g.var_fact.len();
    let n = n_basic + comp.len();
    let words = n.div_ceil(64).max(1);
    let mut init = vec![0u64; words];
    for &v in &g.init {
        init[(v / 64) as usize] |= 1 << (v % 64);
    }
    let mut axioms = (!g.axioms.is_empty()).then(|| AxiomEval::new(n, &g.axioms, &g.derived_var));
    // Whether the goal test must see a state's derived atoms: then it is made when a successor is
    // popped, after they are computed, rather than when it is generated.
    let goal_derived = axioms.is_some()
        && g.goal_pos
            .iter()
            .chain(&g.goal_neg)
            .any(|&v| g.derived_var[v as usize]);
    if let Some(ax) = &mut axioms {
        if let Some(stop) = ax.close(&mut init, guard) {
            report.outcome = stop.into_outcome();
            return report;
        }
    }
    comp.fill(&mut init);
    let is_goal = |s: &[u64]| {
        g.goal_pos.iter().all(|&v| holds(s, v)) && !g.goal_neg.iter().any(|&v| holds(s, v))
    };
    let goal = comp.extend_goal(&g.goal_pos, &g.goal_neg);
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
    // FF and the landmark graph read the relaxed operators (`complement.rs`): negative literals
    // as complement facts, each conditional effect an operator of its own (`owner` maps it back
    // to its action; FF's relaxed plan holds actions), each derived rule a zero-cost operator.
    let n_ops = g.ops.len() as u32;
    let (relaxed, owner, zero_from) = relaxed_ops(g, &comp);
    let mut ff = Ff::new(
        n,
        relaxed.as_deref().unwrap_or(&g.ops),
        &owner,
        zero_from,
        &goal,
    );
    drop(owner);
    // An effect conditional on `c` achieves its adds only where the action's and `c`'s
    // preconditions hold (as Fast Downward's `lm_rhw` reads it), a rule achieves its head, a
    // delete of `p` achieves `¬p`; a fact is a landmark only if every achiever needs it, so the
    // graph stays sound.
    let relaxed_tables = relaxed.as_deref().map(RelaxedTables::new);
    let tables = relaxed_tables
        .as_ref()
        .map_or(ops.tables(), RelaxedTables::tables);
    // h² mutexes only sharpen the landmark orderings and pack states: on a task so large that
    // they take more than MUTEX_BUDGET, search without them. They read conditional effects and
    // derived atoms soundly (`mutex.rs`).
    let mutex_start = Instant::now();
    let cond_tables = CondTables {
        of: &ops.cond_of,
        pre: &ops.cpre,
        add: &ops.cadd,
    };
    // Derived atoms and complements are paired with everything (neither is stored).
    let unpaired: Vec<bool> = (0..n)
        .map(|v| comp.is_complement(v) || g.derived_var.get(v).copied().unwrap_or(false))
        .collect();
    let mutexes = Mutexes::compute_with(
        n,
        &ops.pre,
        &ops.add,
        &ops.del,
        g.ops.len(),
        g.has_cond.then_some(&cond_tables),
        &unpaired,
        &g.init,
        || guard.check_now().is_some() || mutex_start.elapsed() > MUTEX_BUDGET,
    );
    let lm_init = comp.extend_init(&g.init);
    // The predicate of each task variable, for the disjunctive landmarks (`disjunctive.rs`).
    let group = disjunctive::groups(g, n, |v| unpaired[v]);
    let lms = Landmarks::compute(
        n,
        &tables,
        mutexes.as_ref(),
        &lm_init,
        &goal,
        &group,
        || guard.check_now().is_some(),
    );
    drop(relaxed_tables);
    // Dead ends on facts consumed once (`one_shot.rs`); `None` costs nothing per state.
    let mut one_shot = lms.as_ref().and_then(|l| OneShot::new(g, n_basic, l));
    let packing = mutexes
        .as_ref()
        .and_then(|m| Packing::new(n_basic, m, words));
    drop(mutexes);
    let mut store = StateStore::new(words, packing);
    // The last parent unpacked per queue (its entries are contiguous in each queue).
    let mut parent_state: [Vec<u64>; 4] = std::array::from_fn(|_| vec![0u64; words]);
    let mut unpacked = [NONE; 4];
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
            // The store holds basic atoms only: the parent's derived ones are recomputed (its
            // conditional effects may read them).
            if unpacked[q] != parent {
                store.state(parent, &mut parent_state[q]);
                unpacked[q] = parent;
                if let Some(ax) = &mut axioms {
                    if let Some(stop) = ax.close(&mut parent_state[q], guard) {
                        report.outcome = stop.into_outcome();
                        return report;
                    }
                }
                // The landmark status reads the parent's complements (cleared in the successor).
                comp.fill(&mut parent_state[q]);
            }
            ops.apply(&parent_state[q], op, &mut state);
        }
        // Duplicates are found on the basic atoms, before the derived ones are computed.
        if let Some(ax) = &axioms {
            ax.clear(&mut state);
        }
        if comp.len() > 0 {
            comp.clear(&mut state);
        }
        let Some(id) = store.insert(&state, parent, op) else {
            continue;
        };
        if let Some(ax) = &mut axioms {
            if let Some(stop) = ax.close(&mut state, guard) {
                report.outcome = stop.into_outcome();
                return report;
            }
        }
        comp.fill(&mut state);
        if goal_derived && is_goal(&state) {
            report.outcome = Outcome::Solved(extract(task, g, &store, id));
            return report;
        }
        let mut hl = 0;
        if let Some(l) = &lms {
            let from = (parent != NONE).then(|| {
                (
                    &status_arena[parent as usize * lw..][..lw],
                    &parent_state[q][..],
                )
            });
            l.status(from, &state, &mut status);
            status_arena.extend_from_slice(&status);
            hl = l.count(&status);
            if l.dead_end(&status)
                || one_shot
                    .as_mut()
                    .is_some_and(|o| o.dead_end(l, &status, &state))
            {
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
            if !preferred[o as usize]
                && ff.pre_holds(o)
                && ops.neg_ok(&state, o)
                && (axioms.is_none() || ops.pre_ok(&state, o))
            {
                preferred[o as usize] = true;
                pref_list.push(o);
            }
        }
        // A plain loop: as a chain of filtering adapters this took about 5% of a small
        // problem's instructions (childsnack p02).
        applicable.clear();
        for &o in &ff.applicable {
            if o < n_ops && ops.neg_ok(&state, o) && (axioms.is_none() || ops.pre_ok(&state, o)) {
                applicable.push(o);
            }
        }
        // Preferred successors first, so they get the earlier queue positions; else by rank.
        // With facts consumed once, an operator every plan from here applies (the only achiever
        // left to a needed landmark, `one_shot.rs`) comes first among its kind: fail first.
        // (Ordering by the fewest achievers left instead lost freecell p05.)
        match &one_shot {
            None => {
                applicable.sort_unstable_by_key(|&o| (!preferred[o as usize], ops.rank[o as usize]))
            }
            Some(os) => applicable.sort_unstable_by_key(|&o| {
                (!preferred[o as usize], !os.forced(o), ops.rank[o as usize])
            }),
        }
        for &o in &applicable {
            report.generated += 1;
            ops.apply(&state, o, &mut succ);
            // A goal on derived atoms is tested when the successor is popped (and closed) instead.
            if !goal_derived && is_goal(&succ) {
                if let Some(ax) = &axioms {
                    ax.clear(&mut succ);
                }
                comp.clear(&mut succ);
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

pub(super) fn extract(task: &Task, g: &Grounded, store: &StateStore, mut id: u32) -> Plan {
    let mut steps = Vec::new();
    while store.via[id as usize] != NONE {
        steps.extend(plan_step(task, g, store.via[id as usize]));
        id = store.parent[id as usize];
    }
    steps.reverse();
    Plan { steps }
}

/// Ground operator `op` as a plan step; `None` for the hidden goal action (never shown).
pub(super) fn plan_step(task: &Task, g: &Grounded, op: u32) -> Option<PlanStep> {
    let (ai, args) = &g.bindings[g.ops[op as usize].binding as usize];
    let action = &task.actions[*ai as usize];
    (!action.aux).then(|| PlanStep {
        action: action.name.clone(),
        args: args
            .iter()
            .map(|&o| task.objects[o as usize].clone())
            .collect(),
    })
}
