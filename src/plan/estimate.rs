//! The memory estimate of grounding: the bytes one ground action takes, an upper bound on each
//! action schema's ground instances (for messages), and the refusal of a schema whose instances
//! provably cannot fit. Nothing is refused before grounding: the grounding refuses a schema when one
//! reached binding of its constrained parameters already implies more instances than the bound holds
//! (its free parameters multiply out, see [`refuse_free`]); everything else is held by the estimate
//! of what was actually grounded and by the process's resident memory (see `Guard`).

use super::construct::{Construct, Hidden};
use super::guard::Guard;
use super::outcome::{StopReason, TooManyInstances};
use super::task::{Atom, LAction, LCond, Task, Term};
use std::collections::HashMap;

/// Estimated bytes of one ground action over its lifetime, allocator overhead included: its binding
/// (boxed, in the joiner and the grounding), its four lists of state variables (four small heap
/// blocks) and their copies in the search's flat tables. Measured: `scripts/peak-rss.sh`.
/// Conditional effects are not counted here (see [`PerInstance`]).
pub(crate) fn instance_bytes(a: &LAction) -> usize {
    let atoms = a.pre.len() + a.neg.len() + a.add.len() + a.del.len();
    64 + 4 * a.candidates.len() + 4 * (24 + 32) + 12 * atoms
}

/// Estimated bytes of one ground conditional effect: four lists (four small heap blocks) and their
/// atoms, as for an action.
fn cond_bytes(c: &LCond) -> f64 {
    (4 * (24 + 32) + 12 * (c.pre.len() + c.neg.len() + c.add.len() + c.del.len())) as f64
}

/// The bytes charged for each ground instance of each action schema while grounding: the action
/// itself, and its conditional effects weighted by the chance that their static conditions hold.
/// A lifted conditional effect whose condition has a static atom (`(connected ?to c)` of a `forall`
/// over cells) survives grounding only where that atom is in the initial state; most are dropped,
/// so charging each of them in full would refuse tasks that fit. The chance is the atom's share of
/// its possible instances (initial facts over the product of its arguments' object counts): an
/// expectation, not a bound — the resident memory is the bound.
pub(crate) struct PerInstance {
    pub bytes: Vec<usize>,
}

impl PerInstance {
    pub(crate) fn new(task: &Task) -> PerInstance {
        let mut facts = vec![0f64; task.predicates.len()];
        for (p, _) in &task.init {
            if !task.fluent.get(*p as usize).is_none_or(|&f| f) {
                facts[*p as usize] += 1.0;
            }
        }
        let n_obj = task.objects.len().max(1) as f64;
        // Indexed as the grounding's rules: the actions, then the derived predicates' rules.
        let bytes = task
            .actions
            .iter()
            .chain(&task.axioms)
            .map(|a| {
                let share = |x: &Atom| -> f64 {
                    let mut space = 1f64;
                    for t in &x.args {
                        space *= match *t {
                            Term::Obj(_) => 1.0,
                            Term::Param(p) => a.candidates[p].len().max(1) as f64,
                        };
                    }
                    // An atom over constants only is either there or not: the grounding decides.
                    if x.args.iter().all(|t| matches!(t, Term::Obj(_))) {
                        space = n_obj.min(space.max(1.0));
                    }
                    (facts[x.pred as usize] / space).min(1.0)
                };
                let conds: f64 = a
                    .cond
                    .iter()
                    .map(|c| {
                        let p: f64 = c
                            .pre
                            .iter()
                            .filter(|x| !task.fluent[x.pred as usize])
                            .map(share)
                            .fold(1.0, f64::min);
                        p * cond_bytes(c)
                    })
                    .sum();
                instance_bytes(a) + conds.ceil() as usize
            })
            .collect();
        PerInstance { bytes }
    }
}

/// A memory limit when the binding the grounding just reached for action `a` implies more ground
/// instances than the bound holds, given the `stored` bytes so far. Its `free` parameters (those no
/// positive precondition binds) take every object of their types, except those an equality or a
/// negative precondition may exclude, so each binding of the others has at least the product of
/// their object counts as instances: a lower bound, so only what cannot fit is refused.
pub(crate) fn refuse_free(
    task: &Task,
    a: &LAction,
    free: &[usize],
    stored: usize,
    guard: &Guard,
) -> Option<StopReason> {
    let limit = guard.memory_limit()?;
    let constrained = |p: usize| {
        let mentions = |x: &Atom| x.args.contains(&Term::Param(p));
        a.neg.iter().any(mentions)
            || a.eq
                .iter()
                .any(|e| e.a == Term::Param(p) || e.b == Term::Param(p))
    };
    let at_least: f64 = free
        .iter()
        .filter(|&&p| !constrained(p))
        .map(|&p| a.candidates[p].len() as f64)
        .product();
    let each = instance_bytes(a);
    if at_least * each as f64 + stored as f64 <= limit as f64 {
        return None;
    }
    let ai = task.actions.iter().position(|x| std::ptr::eq(x, a));
    let upper = ai.map(|i| estimate(task)[i]).unwrap_or(at_least);
    let counts: Vec<String> = a.candidates.iter().map(|c| c.len().to_string()).collect();
    // Not an action: a derived predicate's rule (named by its predicate).
    let what = match ai {
        Some(_) => task.construct(a),
        None => Construct::Hidden(Hidden::Rule {
            predicate: a.name.clone(),
        }),
    };
    Some(StopReason::TooManyInstances(Box::new(TooManyInstances {
        what,
        at_least,
        upper,
        params: a.candidates.len(),
        objects: counts.join(" x "),
        each,
        bytes: super::guard::human((at_least * each as f64).min(usize::MAX as f64) as usize),
        limit: super::guard::human(limit),
    })))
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
