//! Disjunctive landmarks as Richter, Helmert and Westphal's `lm_rhw` finds them: where the first
//! achievers of a fact landmark share no precondition of some predicate but each needs one, the
//! set of those preconditions (two to four facts, none true initially, none a fact landmark itself,
//! none in another such set) is a landmark: one of them holds before the landmark is first
//! achieved. In gripper, a ball at its goal room needs it carried in the left or the right gripper
//! first, which makes picking a ball up progress for the landmark heuristic.

use super::grounded::Grounded;
use super::op_tables::OpTables;
use rustc_hash::FxHashSet;

/// The most facts of one disjunctive landmark (as in Fast Downward).
const MAX_SIZE: usize = 4;

/// Not grouped: a fact that joins no disjunction (a complement, a derived atom).
pub(crate) const UNGROUPED: u32 = u32::MAX;

/// The predicate of each of the `n` task variables, [`UNGROUPED`] where `ungrouped(v)` (a
/// complement, a derived atom) or beyond the task's facts.
pub(crate) fn groups(g: &Grounded, n: usize, ungrouped: impl Fn(usize) -> bool) -> Vec<u32> {
    (0..n)
        .map(|v| match g.var_fact.get(v) {
            Some(&f) if !ungrouped(v) => g.facts[f as usize][0],
            _ => UNGROUPED,
        })
        .collect()
}

/// The disjunctive landmarks (each a sorted set of state variables) of the fact landmarks `facts`
/// (`index` maps a variable to its landmark or `u32::MAX`). `usable` marks the operators that can
/// apply, `first(o, f)` whether `o` can achieve `f` before `f` was ever true, `group[v]` the
/// predicate of variable `v` (or [`UNGROUPED`]), `init[v]` whether it holds initially.
pub(crate) fn find(
    facts: &[u32],
    index: &[u32],
    ops: &OpTables,
    usable: &[bool],
    first: &dyn Fn(u32, u32) -> bool,
    group: &[u32],
    init: &[bool],
) -> Vec<Vec<u32>> {
    let mut achievers: Vec<Vec<u32>> = vec![Vec::new(); facts.len()];
    for (o, &ok) in usable.iter().enumerate() {
        if !ok {
            continue;
        }
        for &a in ops.add.row(o) {
            let l = index.get(a as usize).copied().unwrap_or(u32::MAX);
            if l != u32::MAX && !init[a as usize] && first(o as u32, a) {
                achievers[l as usize].push(o as u32);
            }
        }
    }
    let joins = |v: u32| {
        let v = v as usize;
        group.get(v).is_some_and(|&g| g != UNGROUPED) && !init[v] && index[v] == u32::MAX
    };
    let mut taken: FxHashSet<u32> = FxHashSet::default();
    let mut out = Vec::new();
    // Per achiever, its joining preconditions as (predicate, variable), sorted.
    let mut pres: Vec<Vec<(u32, u32)>> = Vec::new();
    for ach in achievers.iter().filter(|a| a.len() > 1) {
        pres.clear();
        pres.extend(ach.iter().map(|&o| {
            let mut p: Vec<(u32, u32)> = ops
                .pre
                .row(o as usize)
                .iter()
                .filter(|&&v| joins(v))
                .map(|&v| (group[v as usize], v))
                .collect();
            p.sort_unstable();
            p.dedup();
            p
        }));
        let mut preds: Vec<u32> = pres[0].iter().map(|&(g, _)| g).collect();
        preds.dedup();
        for g in preds {
            if !pres.iter().all(|p| p.iter().any(|&(x, _)| x == g)) {
                continue;
            }
            let mut set: Vec<u32> = pres
                .iter()
                .flat_map(|p| p.iter().filter(|&&(x, _)| x == g).map(|&(_, v)| v))
                .collect();
            set.sort_unstable();
            set.dedup();
            if set.len() < 2 || set.len() > MAX_SIZE || set.iter().any(|v| taken.contains(v)) {
                continue;
            }
            taken.extend(set.iter().copied());
            out.push(set);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::landmarks::Landmarks;
    use crate::plan::op_tables::Csr;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::of(rows)
    }

    #[test]
    fn a_precondition_of_one_predicate_in_every_achiever_is_a_disjunctive_landmark() {
        // Gripper in small: facts 0 at-robby A (init), 1 at-robby B, 2 ball at A (init),
        // 3 carry left, 4 carry right, 5 ball at B (the goal). op0/op1 pick with left/right,
        // op2/op3 drop with left/right in B, op4 moves.
        let pre = csr(&[&[0, 2], &[0, 2], &[1, 3], &[1, 4], &[0]]);
        let add = csr(&[&[3], &[4], &[5], &[5], &[1]]);
        let del = csr(&[&[2], &[2], &[3], &[4], &[0]]);
        let ops = OpTables::of(&pre, &add, &del);
        // Predicates: at-robby 0, at 1, carry 2.
        let group = [0, 0, 1, 2, 2, 1];
        let l = Landmarks::compute(6, &ops, None, &[0, 2], &[5], &group, || false).unwrap();
        let costs = l.costs(&ops, |_| 1);
        let bits = |state: &[u32]| vec![state.iter().fold(0u64, |s, &v| s | 1 << v)];
        let status = |parent: Option<(&[u64], &[u32])>, state: &[u32]| {
            let mut out = vec![0u64; 2 * l.words];
            match parent {
                None => l.initial(&bits(state), &mut out),
                Some((p, ps)) => l.progress(p, &bits(ps), &bits(state), &mut out),
            }
            out
        };
        // Future: at-robby B, the goal, and carry left or right.
        let s0 = status(None, &[0, 2]);
        assert_eq!(l.count(&s0), 3);
        assert_eq!(l.cost(&s0, &costs), 3);
        // Picking the ball up with either gripper is progress.
        for carry in [3, 4] {
            let s1 = status(Some((&s0, &[0, 2])), &[0, carry]);
            assert_eq!(l.count(&s1), 2, "carry {carry}");
            // Dropping it again keeps the disjunctive landmark reached.
            assert_eq!(l.count(&status(Some((&s1, &[0, carry])), &[0, 2])), 2);
        }
        // Without predicates there is no disjunction.
        let plain = Landmarks::compute(6, &ops, None, &[0, 2], &[5], &[], || false).unwrap();
        let mut out = vec![0u64; 2 * plain.words];
        plain.initial(&[0b101], &mut out);
        assert_eq!(plain.count(&out), 2);
    }

    #[test]
    fn sets_true_initially_or_too_large_are_left_out() {
        // The goal 9 has five achievers, each needing one fact of predicate 1 (facts 1..=5): too
        // many for one disjunction. Goal 8's two achievers need 6 or 0, and 0 holds initially.
        let pre = csr(&[&[1], &[2], &[3], &[4], &[5], &[6], &[0]]);
        let add = csr(&[&[9], &[9], &[9], &[9], &[9], &[8], &[8]]);
        let none: &[u32] = &[];
        let del = csr(&[none; 7]);
        let feed = OpTables::of(&pre, &add, &del);
        let group = [1, 1, 1, 1, 1, 1, 1, 0, 0, 0];
        let mut init = vec![false; 10];
        init[0] = true;
        let index: Vec<u32> = (0..10)
            .map(|v| match v {
                8 => 0,
                9 => 1,
                _ => u32::MAX,
            })
            .collect();
        let found = find(
            &[8, 9],
            &index,
            &feed,
            &[true; 7],
            &|_, _| true,
            &group,
            &init,
        );
        assert!(found.is_empty(), "{found:?}");
        // With four achievers of 9, its four facts are a landmark.
        let usable = [true, true, true, true, false, true, true];
        let found = find(&[8, 9], &index, &feed, &usable, &|_, _| true, &group, &init);
        assert_eq!(found, vec![vec![1, 2, 3, 4]]);
    }
}
