//! Landmark orderings beyond the natural ones: greedy-necessary (a landmark's first achievers all
//! need it) and reasonable (Hoffmann, Porteous & Sebastia 2004, approximated as Fast Downward's
//! `lm_reasonable_orders_hps` does): landmark `a` is ordered before `b` when `a` interferes with `b`,
//! i.e. achieving `a` while `b` holds would delete `b`. Two landmarks that interfere with each other
//! get no ordering (neither order helps: in barman, the shaker's contents and its shaken state are
//! achieved again for every cocktail), nor does an ordering that would close a cycle.

use super::mutex::Mutexes;
use super::op_tables::OpTables;

/// What the achievers of a landmark have in common: the preconditions shared by its first
/// achievers, and the add and delete effects shared by all its usable achievers.
#[derive(Default)]
pub(crate) struct Common {
    pre: Vec<u32>,
    add: Vec<u32>,
    del: Vec<u32>,
}

fn intersect(acc: &mut Option<Vec<u32>>, row: &[u32]) {
    match acc {
        Some(a) => a.retain(|v| row.contains(v)),
        None => *acc = Some(row.to_vec()),
    }
}

/// Per landmark, what its achievers have in common. `usable` marks the operators that can apply;
/// `first(o, f)` tells whether `o` can achieve `f` before `f` was ever true.
pub(crate) fn commons(
    facts: &[u32],
    index: &[u32],
    ops: &OpTables,
    usable: &[bool],
    first: &dyn Fn(u32, u32) -> bool,
) -> Vec<Common> {
    let mut pre: Vec<Option<Vec<u32>>> = vec![None; facts.len()];
    let mut add: Vec<Option<Vec<u32>>> = vec![None; facts.len()];
    let mut del: Vec<Option<Vec<u32>>> = vec![None; facts.len()];
    for (o, &ok) in usable.iter().enumerate() {
        if !ok {
            continue;
        }
        for &a in ops.add.row(o) {
            let Some(&l) = index.get(a as usize).filter(|&&l| l != u32::MAX) else {
                continue;
            };
            let l = l as usize;
            intersect(&mut add[l], ops.add.row(o));
            intersect(&mut del[l], ops.del.row(o));
            if first(o as u32, a) {
                intersect(&mut pre[l], ops.pre.row(o));
            }
        }
    }
    (0..facts.len())
        .map(|l| {
            let mut c = Common {
                pre: pre[l].take().unwrap_or_default(),
                add: add[l].take().unwrap_or_default(),
                del: del[l].take().unwrap_or_default(),
            };
            c.add.retain(|&v| v != facts[l]);
            c.pre.retain(|&v| v != facts[l]);
            c
        })
        .collect()
}

/// Per landmark, the landmarks greedy-necessarily ordered before it: the landmark preconditions
/// every first achiever shares.
pub(crate) fn greedy_necessary(index: &[u32], commons: &[Common]) -> Vec<Vec<u32>> {
    commons
        .iter()
        .map(|c| {
            c.pre
                .iter()
                .map(|&x| index[x as usize])
                .filter(|&l| l != u32::MAX)
                .collect()
        })
        .collect()
}

/// Whether `a` (with achievers' commons `c` and greedy-necessary parents `gn`) interferes with `b`.
fn interferes(c: &Common, gn: &[u32], facts: &[u32], a: u32, b: u32, m: &Mutexes) -> bool {
    m.mutex(a, b)
        || c.del.contains(&b)
        || c.add.iter().any(|&e| m.mutex(e, b))
        || gn.iter().any(|&x| m.mutex(facts[x as usize], b))
}

/// Marks in `seen` the landmarks reachable from `to` along `children` (an edge `a -> to` from any
/// of them would close a cycle).
fn reaches(children: &[Vec<u32>], to: u32, seen: &mut [bool], stack: &mut Vec<u32>) {
    seen.fill(false);
    stack.clear();
    stack.push(to);
    seen[to as usize] = true;
    while let Some(v) = stack.pop() {
        for &c in &children[v as usize] {
            if !seen[c as usize] {
                seen[c as usize] = true;
                stack.push(c);
            }
        }
    }
}

/// Per landmark `a`, the landmarks `b` reasonably ordered after it. Candidates for `b`: every
/// landmark when `b` is a goal; otherwise the natural predecessors of the landmarks `b` is
/// greedy-necessarily ordered before. `natural` and `gn` are per landmark, its predecessors.
#[allow(clippy::too_many_arguments)]
pub(crate) fn reasonable(
    natural: &[Vec<u32>],
    gn: &[Vec<u32>],
    facts: &[u32],
    is_goal: &[bool],
    in_init: &[bool],
    commons: &[Common],
    m: &Mutexes,
    mut stop: impl FnMut() -> bool,
) -> Vec<Vec<u32>> {
    let k = facts.len();
    let mut children: Vec<Vec<u32>> = vec![Vec::new(); k];
    let mut gn_children: Vec<Vec<u32>> = vec![Vec::new(); k];
    for l in 0..k {
        for &p in natural[l].iter().chain(&gn[l]) {
            children[p as usize].push(l as u32);
        }
        for &p in &gn[l] {
            gn_children[p as usize].push(l as u32);
        }
    }
    let mut out: Vec<Vec<u32>> = vec![Vec::new(); k];
    let mut seen = vec![false; k];
    let mut stack = Vec::new();
    let mut candidate = vec![false; k];
    for b in 0..k {
        if in_init[b] || stop() {
            continue;
        }
        if is_goal[b] {
            candidate.fill(true);
        } else {
            candidate.fill(false);
            for &c in &gn_children[b] {
                for &q in natural[c as usize].iter().chain(&gn[c as usize]) {
                    candidate[q as usize] = true;
                }
            }
        }
        // Landmarks after `b`: ordering them before `b` would close a cycle.
        reaches(&children, b as u32, &mut seen, &mut stack);
        for a in 0..k {
            if a == b || !candidate[a] || seen[a] || natural[b].contains(&(a as u32)) {
                continue;
            }
            // Mutual interference (and so mutex landmarks) gives no preferable order.
            if interferes(&commons[a], &gn[a], facts, facts[a], facts[b], m)
                && !interferes(&commons[b], &gn[b], facts, facts[b], facts[a], m)
            {
                out[a].push(b as u32);
                children[a].push(b as u32);
                // Edges into `b` do not change what `b` reaches, so `seen` stays exact.
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::op_tables::Csr;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }

    #[test]
    fn mutex_goals_get_no_ordering() {
        // A token at 0, 1 or 2: op0 moves 0 -> 1, op1 moves 1 -> 2. Landmarks 1 and 2 (both
        // "goals" here) are mutex, so each interferes with the other: no ordering.
        let pre = csr(&[&[0], &[1]]);
        let add = csr(&[&[1], &[2]]);
        let del = csr(&[&[0], &[1]]);
        let ops = OpTables::of(&pre, &add, &del);
        let m = Mutexes::compute(3, &pre, &add, &del, 2, &[0], || false).expect("mutexes");
        let facts = [1, 2];
        let index = [u32::MAX, 0, 1];
        let cm = commons(&facts, &index, &ops, &[true, true], &|_, _| true);
        let gn = greedy_necessary(&index, &cm);
        assert_eq!(gn[1], vec![0], "every achiever of 2 needs 1");
        let orders = |children: &[Vec<u32>], gn: &[Vec<u32>]| {
            let all = [true, true];
            reasonable(children, gn, &facts, &all, &[false, false], &cm, &m, || {
                false
            })
        };
        let r = orders(&[vec![], vec![0]], &gn);
        assert!(
            r.iter().all(Vec::is_empty),
            "1 -> 2 is natural, 2 -> 1 a cycle"
        );
        let r = orders(&[vec![], vec![]], &[vec![], vec![]]);
        assert!(r.iter().all(Vec::is_empty), "mutual interference: no order");
    }
}
