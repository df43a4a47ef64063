//! Anytime plan improvement after the first plan, as LAMA does after its greedy search: lazy
//! weighted A* at weights 5, 3, 2 and 1 with FF and the landmark sum (both in cost units: a
//! landmark costs its cheapest achiever) in four alternating queues, each with a queue of FF's
//! helpful actions, each search pruned by the cost of the best plan so far (a step that reaches that
//! cost or more is never queued). Each plan found goes to the caller, which validates it before it
//! becomes the bound; the next search starts at the next weight (weight 1 repeats). A search that
//! empties its open lists has expanded every state cheaper than the bound (states reached more
//! cheaply again are expanded again; only states that still need a landmark no action achieves are
//! cut), so the best plan is then proved optimal for the model's costs. A model with derived
//! predicates is not improved: its states need the axiom closure the greedy search does.

use super::complement::{relaxed_ops, Complements};
use super::disjunctive;
use super::grounded::Grounded;
use super::guard::Guard;
use super::heuristic::{Ff, INF};
use super::landmarks::Landmarks;
use super::op_tables::RelaxedTables;
use super::outcome::StopReason;
use super::plan_text::Plan;
use super::search::{holds, plan_step, Ops, NONE};
use super::store::StateStore;
use super::task::Task;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The weights of the searches, in order (the last repeats while it finds plans).
pub(crate) const WEIGHTS: [u64; 4] = [5, 3, 2, 1];

/// Bytes an open-list entry takes (key, tie-breaks, parent, operator).
const ENTRY_BYTES: usize = 40;

/// An open-list entry: (cost plus weighted heuristic, heuristic, not preferred, insertion order,
/// parent state, operator), least first.
type Entry = Reverse<(u64, u64, bool, u64, u32, u32)>;

/// How the improvement ended.
#[derive(Debug)]
pub(crate) enum Ended {
    /// A search emptied its open list: no plan cheaper than the best one exists.
    Exhausted,
    /// A limit (time, memory, cancel) stopped it: the best plan so far stands, unproved.
    Stopped(StopReason),
    /// Not tried, and why.
    NotTried(&'static str),
    /// A plan the search found is not a cheaper plan of the model (the caller's validation said
    /// why): the searches would find it again, so the improvement stops.
    Rejected(Rejection),
}

/// Why a plan the search found is not taken as the new best plan.
#[derive(Debug, thiserror::Error)]
pub(crate) enum Rejection {
    /// A limit stopped its validation.
    #[error("its validation stopped: {}", .0.message())]
    ValidationStopped(StopReason),
    /// The model refuses it (the validation's summary).
    #[error("the model refuses it: {0}")]
    Refused(String),
    /// The model counts it at least as costly as the best plan.
    #[error("the search counted cost {searched}, the model {model}, not below {bound}")]
    NotCheaper {
        searched: u64,
        model: u64,
        bound: u64,
    },
}

/// A plan the improvement found, before the caller validated it.
pub(crate) struct Found {
    pub plan: Plan,
    pub weight: u64,
}

/// Each ground operator's cost: 1 without action costs, else its cost term's value (an instance
/// whose term has no value is never grounded); the hidden goal action costs nothing.
fn op_costs(task: &Task, g: &Grounded, unit: bool) -> Vec<u64> {
    g.ops
        .iter()
        .map(|op| {
            let (ai, args) = &g.bindings[op.binding as usize];
            let a = &task.actions[*ai as usize];
            match () {
                _ if a.aux => 0,
                _ if unit => 1,
                _ => task.costs.cost(a.source, args).unwrap_or(0),
            }
        })
        .collect()
}

/// Improves on a plan of cost `bound`: calls `found` with each cheaper plan (it answers whether the
/// plan holds — validated on the model — and so becomes the new bound) until a search is exhausted
/// or a limit stops it.
pub(crate) fn improve(
    task: &Task,
    g: &Grounded,
    guard: &mut Guard,
    unit: bool,
    mut bound: u64,
    mut found: impl FnMut(Found, &mut Guard) -> Result<u64, Rejection>,
) -> Ended {
    if !g.axioms.is_empty() {
        return Ended::NotTried("the model has derived predicates");
    }
    let costs = op_costs(task, g, unit);
    let mut setup = Setup::new(task, g, guard, costs);
    let mut w = 0;
    loop {
        let weight = WEIGHTS[w.min(WEIGHTS.len() - 1)];
        match wastar(task, g, guard, &mut setup, weight, bound) {
            Search::Exhausted => return Ended::Exhausted,
            Search::Stopped(s) => return Ended::Stopped(s),
            Search::Plan(plan, cost) => {
                match found(Found { plan, weight }, guard) {
                    Ok(c) if c < bound => bound = c,
                    Ok(c) => {
                        return Ended::Rejected(Rejection::NotCheaper {
                            searched: cost,
                            model: c,
                            bound,
                        })
                    }
                    Err(why) => return Ended::Rejected(why),
                }
                w += 1;
            }
        }
    }
}

enum Search {
    Plan(Plan, u64),
    Exhausted,
    Stopped(StopReason),
}

/// What every search of the improvement reads, built once: the state layout, the operators, FF,
/// and the landmark graph (natural orderings only: no h² mutexes are computed again) with each
/// landmark's cost, the least of its achievers'.
struct Setup {
    comp: Complements,
    words: usize,
    init: Vec<u64>,
    ops: Ops,
    ff: Ff,
    n_ops: u32,
    costs: Vec<u64>,
    lms: Option<Landmarks>,
    lm_costs: Vec<u64>,
}

impl Setup {
    fn new(task: &Task, g: &Grounded, guard: &Guard, costs: Vec<u64>) -> Setup {
        let comp = if task.beyond_strips {
            Complements::new(g)
        } else {
            Complements::none(g)
        };
        let n = g.var_fact.len() + comp.len();
        let words = n.div_ceil(64).max(1);
        let mut init = vec![0u64; words];
        for &v in &g.init {
            init[(v / 64) as usize] |= 1 << (v % 64);
        }
        comp.fill(&mut init);
        let goal = comp.extend_goal(&g.goal_pos, &g.goal_neg);
        let ops = Ops::new(g);
        let n_ops = g.ops.len() as u32;
        let (relaxed, owner, zero_from) = relaxed_ops(g, &comp);
        let ff = Ff::new(
            n,
            relaxed.as_deref().unwrap_or(&g.ops),
            &owner,
            zero_from,
            &goal,
        );
        let relaxed_tables = relaxed.as_deref().map(RelaxedTables::new);
        let tables = relaxed_tables
            .as_ref()
            .map_or(ops.tables(), RelaxedTables::tables);
        let group = disjunctive::groups(g, n, |v| comp.is_complement(v));
        let lm_init = comp.extend_init(&g.init);
        let lms = Landmarks::compute(n, &tables, None, &lm_init, &goal, &group, || {
            guard.check_now().is_some()
        });
        let of = |o: u32| {
            if o < n_ops {
                o
            } else {
                owner[(o - n_ops) as usize]
            }
        };
        let lm_costs = lms
            .as_ref()
            .map_or(Vec::new(), |l| l.costs(&tables, |o| costs[of(o) as usize]));
        drop(relaxed_tables);
        Setup {
            comp,
            words,
            init,
            ops,
            ff,
            n_ops,
            costs,
            lms,
            lm_costs,
        }
    }
}

/// One lazy weighted A* under `bound`: entries (parent, operator) keyed by the successor's cost
/// plus `weight` times the parent's heuristic value. Four queues as in LAMA, taken in turn: FF and
/// the landmark sum, each with one of every successor and one of those by a preferred operator
/// (FF's helpful actions), the preferred ones boosted whenever a heuristic improves.
fn wastar(
    task: &Task,
    g: &Grounded,
    guard: &mut Guard,
    setup: &mut Setup,
    weight: u64,
    bound: u64,
) -> Search {
    let words = setup.words;
    let is_goal = |s: &[u64]| {
        g.goal_pos.iter().all(|&v| holds(s, v)) && !g.goal_neg.iter().any(|&v| holds(s, v))
    };
    let mut store = StateStore::new(words, None);
    let mut cost_to: Vec<u64> = Vec::new();
    let lw = setup.lms.as_ref().map_or(0, |l| 2 * l.words);
    // Landmark status (reached, future) per stored state.
    let mut status_arena: Vec<u64> = Vec::new();
    let mut status = vec![0u64; lw];
    let n_queues = if setup.lms.is_some() { 4 } else { 2 };
    let mut open: [BinaryHeap<Entry>; 4] = Default::default();
    let mut priority = [0i64; 4];
    let mut best_h = u64::MAX;
    let mut best_lm = u64::MAX;
    let mut seq = 0u64;
    let mut state = vec![0u64; words];
    let mut parent_state = vec![0u64; words];
    let mut preferred = vec![false; g.ops.len()];
    open[0].push(Reverse((0, 0, false, 0, NONE, NONE)));
    loop {
        let q = (0..n_queues)
            .filter(|&q| !open[q].is_empty())
            .min_by_key(|&q| priority[q]);
        let Some(q) = q else {
            break;
        };
        priority[q] += 1;
        let Some(Reverse((_, _, _, _, parent, op))) = open[q].pop() else {
            break;
        };
        if let Some(stop) = guard.check().or_else(|| {
            let entries: usize = open.iter().map(BinaryHeap::len).sum();
            guard.memory(
                store.bytes() + cost_to.len() * 8 + status_arena.len() * 8 + entries * ENTRY_BYTES,
            )
        }) {
            return Search::Stopped(stop);
        }
        let ops = &setup.ops;
        let comp = &setup.comp;
        let reached = if parent == NONE {
            state.copy_from_slice(&setup.init);
            0
        } else {
            store.state(parent, &mut parent_state);
            comp.fill(&mut parent_state);
            ops.apply(&parent_state, op, &mut state);
            cost_to[parent as usize] + setup.costs[op as usize]
        };
        if reached >= bound {
            continue;
        }
        comp.clear(&mut state);
        let (id, fresh) = match store.insert_or_find(&state, parent, op) {
            Ok(id) => {
                cost_to.push(reached);
                (id, true)
            }
            Err(id) if reached < cost_to[id as usize] => {
                // Reached more cheaply: re-link and expand it again.
                cost_to[id as usize] = reached;
                store.parent[id as usize] = parent;
                store.via[id as usize] = op;
                (id, false)
            }
            Err(_) => continue,
        };
        comp.fill(&mut state);
        if is_goal(&state) {
            let mut path = Vec::new();
            let mut at = id;
            while store.via[at as usize] != NONE {
                path.push(store.via[at as usize]);
                at = store.parent[at as usize];
            }
            path.reverse();
            let cost = eliminate(
                guard,
                ops,
                comp,
                &setup.init,
                &mut path,
                &setup.costs,
                &is_goal,
            );
            let steps = path.iter().filter_map(|&o| plan_step(task, g, o)).collect();
            return Search::Plan(Plan { steps }, cost);
        }
        // The landmark status along the path it was reached by (the latest one when re-linked).
        let mut hl = 0;
        if let Some(l) = &setup.lms {
            let from = (parent != NONE).then(|| {
                (
                    &status_arena[parent as usize * lw..][..lw],
                    &parent_state[..],
                )
            });
            l.status(from, &state, &mut status);
            if fresh {
                status_arena.extend_from_slice(&status);
            } else {
                status_arena[id as usize * lw..][..lw].copy_from_slice(&status);
            }
            if l.dead_end(&status) {
                continue;
            }
            hl = l.cost(&status, &setup.lm_costs);
        }
        if setup.ff.evaluate(&state) == INF {
            continue;
        }
        let h: u64 = setup
            .ff
            .relaxed_plan
            .iter()
            .map(|&o| setup.costs[o as usize])
            .sum();
        if h < best_h || (n_queues == 4 && hl < best_lm) {
            best_h = best_h.min(h);
            best_lm = best_lm.min(hl);
            priority[1] -= 1000;
            priority[3] -= 1000;
        }
        for &o in &setup.ff.relaxed_plan {
            preferred[o as usize] = true;
        }
        for &o in &setup.ff.applicable {
            if o >= setup.n_ops || !ops.neg_ok(&state, o) {
                continue;
            }
            let to = reached + setup.costs[o as usize];
            if to >= bound {
                continue;
            }
            seq += 1;
            let is_preferred = preferred[o as usize] && setup.ff.pre_holds(o);
            let key = |h: u64| {
                Reverse((
                    to.saturating_add(weight.saturating_mul(h)),
                    h,
                    !is_preferred,
                    seq,
                    id,
                    o,
                ))
            };
            if is_preferred {
                open[1].push(key(h));
            }
            open[0].push(key(h));
            if n_queues == 4 {
                if is_preferred {
                    open[3].push(key(hl));
                }
                open[2].push(key(hl));
            }
        }
        for &o in &setup.ff.relaxed_plan {
            preferred[o as usize] = false;
        }
    }
    Search::Exhausted
}

/// Greedy action elimination (Nakhost and Müller, 2010) on a plan as ground operators: for each
/// step in turn, drop it and every later one that no longer applies, and keep the shorter plan when
/// the goal still holds at its end and it costs less. One pass, quadratic in the plan's length,
/// stopped by the run's limits. Returns the plan's cost. (The caller validates the plan on the
/// model either way.)
fn eliminate(
    guard: &Guard,
    ops: &Ops,
    comp: &Complements,
    init: &[u64],
    plan: &mut Vec<u32>,
    costs: &[u64],
    is_goal: &impl Fn(&[u64]) -> bool,
) -> u64 {
    let mut state = init.to_vec();
    let mut next = init.to_vec();
    let mut kept = Vec::with_capacity(plan.len());
    let mut i = 0;
    while i < plan.len() && guard.check_now().is_none() {
        state.copy_from_slice(init);
        kept.clear();
        let mut dropped = costs[plan[i] as usize];
        for (j, &o) in plan.iter().enumerate() {
            if j == i {
                continue;
            }
            if j > i && !(ops.pre_ok(&state, o) && ops.neg_ok(&state, o)) {
                dropped += costs[o as usize];
                continue;
            }
            ops.apply(&state, o, &mut next);
            comp.clear(&mut next);
            comp.fill(&mut next);
            std::mem::swap(&mut state, &mut next);
            kept.push(o);
        }
        if dropped > 0 && is_goal(&state) {
            // The step now at `i` is the next one to try.
            std::mem::swap(plan, &mut kept);
        } else {
            i += 1;
        }
    }
    plan.iter().map(|&o| costs[o as usize]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rejection_says_why_the_plan_is_not_taken() {
        let not_cheaper = Rejection::NotCheaper {
            searched: 7,
            model: 9,
            bound: 8,
        };
        assert_eq!(
            not_cheaper.to_string(),
            "the search counted cost 7, the model 9, not below 8"
        );
        let stopped = Rejection::ValidationStopped(StopReason::Cancelled);
        let cancelled = StopReason::Cancelled.message();
        assert_eq!(
            stopped.to_string(),
            format!("its validation stopped: {cancelled}")
        );
        assert_eq!(
            Rejection::Refused("Step 1 (a) fails".into()).to_string(),
            "the model refuses it: Step 1 (a) fails"
        );
    }
}
