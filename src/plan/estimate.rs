//! The memory estimate of grounding: the bytes one ground action takes, an upper bound on each
//! action schema's ground instances before grounding, and the refusal of a schema that cannot fit.

use super::task::{Atom, LAction, Task, Term};
use super::StopReason;
use std::collections::HashMap;

/// Estimated bytes of one ground action over its lifetime, allocator overhead included: its binding
/// (boxed, in the joiner and the grounding), its four lists of state variables (four small heap
/// blocks) and their copies in the search's flat tables. Measured: `scripts/peak-rss.sh`.
pub(crate) fn instance_bytes(a: &LAction) -> usize {
    let conds: usize = a
        .cond
        .iter()
        .map(|c| 24 + c.pre.len() + c.neg.len() + c.add.len() + c.del.len())
        .sum();
    let atoms = a.pre.len() + a.neg.len() + a.add.len() + a.del.len() + conds;
    64 + 4 * a.candidates.len() + 4 * (24 + 32) + 12 * atoms
}

/// An upper bound on the ground instances of each action schema, before grounding: the product of
/// its parameters' object counts, where a static precondition (a predicate no action changes) binds
/// the parameters it introduces to at most as many combinations as it has initial facts, or, when
/// another of its arguments is already bound, to at most the most facts sharing one object there.
/// The static preconditions are taken greedily, the one that multiplies the bound least first.
pub(crate) fn estimate(task: &Task) -> Vec<f64> {
    let n_pred = task.predicates.len();
    let mut facts = vec![0usize; n_pred];
    let mut per_object: HashMap<(u32, usize, u32), usize> = HashMap::new();
    for (p, args) in &task.init {
        if task.fluent.get(*p as usize).is_none_or(|&f| f) {
            continue;
        }
        facts[*p as usize] += 1;
        for (pos, &o) in args.iter().enumerate() {
            *per_object.entry((*p, pos, o)).or_default() += 1;
        }
    }
    let mut degree: HashMap<(u32, usize), usize> = HashMap::new();
    for (&(p, pos, _), &n) in &per_object {
        let d = degree.entry((p, pos)).or_default();
        *d = (*d).max(n);
    }
    task.actions
        .iter()
        .map(|a| {
            let mut covered = vec![false; a.candidates.len()];
            let mut statics: Vec<&Atom> = a
                .pre
                .iter()
                .filter(|x| !task.fluent[x.pred as usize])
                .collect();
            // What taking `atom` now multiplies the bound by.
            let factor = |atom: &Atom, covered: &[bool]| -> f64 {
                let mut fresh = 1f64;
                let mut fresh_params: Vec<usize> = Vec::new();
                let mut fan = facts[atom.pred as usize] as f64;
                for (pos, t) in atom.args.iter().enumerate() {
                    let bound_here = match *t {
                        Term::Obj(_) => true,
                        Term::Param(p) => covered[p] || fresh_params.contains(&p),
                    };
                    if bound_here {
                        let d = degree.get(&(atom.pred, pos)).copied().unwrap_or(0);
                        fan = fan.min(d as f64);
                    }
                    if let Term::Param(p) = *t {
                        if !covered[p] && !fresh_params.contains(&p) {
                            fresh_params.push(p);
                            fresh *= a.candidates[p].len() as f64;
                        }
                    }
                }
                if fresh_params.is_empty() {
                    fan.min(1.0)
                } else {
                    fresh.min(fan)
                }
            };
            let mut bound = 1f64;
            while !statics.is_empty() {
                let (i, f) = statics
                    .iter()
                    .enumerate()
                    .map(|(i, x)| (i, factor(x, &covered)))
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .unwrap_or((0, 1.0));
                let atom = statics.swap_remove(i);
                bound *= f;
                for t in &atom.args {
                    if let Term::Param(p) = *t {
                        covered[p] = true;
                    }
                }
            }
            for (p, c) in a.candidates.iter().enumerate() {
                if !covered[p] {
                    bound *= c.len() as f64;
                }
            }
            bound
        })
        .collect()
}

/// A memory limit naming the first action schema whose estimated instances alone exceed `limit`.
pub(crate) fn refuse_oversized(task: &Task, limit: usize) -> Option<StopReason> {
    let bounds = estimate(task);
    let (a, n) = task
        .actions
        .iter()
        .zip(bounds)
        .find(|(a, n)| n * instance_bytes(a) as f64 > limit as f64)?;
    let counts: Vec<String> = a.candidates.iter().map(|c| c.len().to_string()).collect();
    Some(StopReason::MemoryLimit(format!(
        "action '{}' would have about {n:.1e} ground instances ({} parameters over {} objects, after \
         static preconditions), about {} at {} bytes each: more than the memory limit of {}; \
         give its parameters narrower types or fewer objects",
        a.name,
        a.candidates.len(),
        counts.join(" x "),
        super::guard::human((n * instance_bytes(a) as f64).min(usize::MAX as f64) as usize),
        instance_bytes(a),
        super::guard::human(limit),
    )))
}
