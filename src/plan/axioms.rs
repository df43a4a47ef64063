//! Derived predicates (PDDL 2.2 axioms) in the built-in planner: their bodies normalised into lifted
//! rules `head :- conjunction` (with `normalize.rs`; an existential becomes a free variable of the
//! rule, as in Fast Downward's translator), the rules stratified, and the ground rules evaluated in
//! every state of the search ([`AxiomEval`]).
//!
//! **Derived atoms in the search.** They are state variables like the others, but no action changes
//! them: after each successor is built (and for the initial state) the search clears them and
//! recomputes them from the basic atoms, stratum by stratum, each to its least fixpoint
//! ([`AxiomEval::close`]). A stored state therefore holds its derived atoms, preconditions, goals and
//! `when` conditions read them like any atom (positively or negatively), and two states with the
//! same basic atoms are the same state.
//!
//! **Stratified negation** (PDDL 2.2): a rule's negated derived atoms belong to strictly lower
//! strata, complete before the rule's stratum is evaluated; a predicate defined through its own
//! negation is refused. Fast Downward's axiom evaluator is the model.
//!
//! **In the FF relaxation** (`heuristic.rs`) each ground rule is a zero-cost operator adding its
//! head; negated conditions in bodies, derived ones included, are ignored as every negative
//! precondition is (treated as reachable): an over-approximation, so a relaxed dead end is a real
//! one. Landmarks and h² mutexes are off for a task with rules (`search.rs`).

use super::compile_error::{CompileError, Construct};
use super::grounded::GroundAxiom;
use super::guard::Guard;
use super::normalize::{keep_free_variables, param_scope, Ctx, Scope};
use super::op_tables::Csr;
use super::outcome::StopReason;
use super::task::{split, Atom, LAction, Task, Term};
use crate::model::formula::Derived;
use crate::model::strata::{levels, Dep};
use crate::model::Model;
use std::collections::HashSet;

/// Marks the derived predicates, normalises each rule's body into rules (one per disjunct of its
/// normal form) in `task.axioms`, and stratifies them. Errors name the predicate or the action.
pub(crate) fn normalise(
    task: &mut Task,
    model: &Model,
    fluent: &HashSet<String>,
    init: &HashSet<(String, Vec<u32>)>,
    guard: &Guard,
) -> Result<(), CompileError> {
    for d in &model.derived {
        let p = task.pred(&d.name) as usize;
        if task.derived.len() <= p {
            task.derived.resize(p + 1, false);
        }
        task.derived[p] = true;
    }
    for a in &task.actions {
        let conds = a.cond.iter().flat_map(|c| c.add.iter().chain(&c.del));
        if let Some(x) = a
            .add
            .iter()
            .chain(&a.del)
            .chain(conds)
            .find(|x| task.is_derived(x.pred))
        {
            return Err(CompileError::Invalid(format!(
                "invalid model: action '{}' changes the derived predicate '{}', which only its rules may make true",
                a.name, task.predicates[x.pred as usize]
            )));
        }
    }
    for d in &model.derived {
        rules(task, d, fluent, init, guard)?;
    }
    task.axiom_layer = stratify(task)?;
    Ok(())
}

/// The objects a parameter typed `types` admits.
fn objects_of(task: &Task, types: &[String]) -> Vec<u32> {
    task.objects_fitting(types)
}

/// Pushes the rules of one `:derived` entry.
fn rules(
    task: &mut Task,
    d: &Derived,
    fluent: &HashSet<String>,
    init: &HashSet<(String, Vec<u32>)>,
    guard: &Guard,
) -> Result<(), CompileError> {
    let head = Atom {
        pred: task.pred(&d.name),
        args: (0..d.params.len()).map(Term::Param).collect(),
        src: usize::MAX,
    };
    let candidates: Vec<Vec<u32>> = d
        .params
        .iter()
        .map(|p| objects_of(task, &p.types))
        .collect();
    let n = candidates.len();
    let mut scope: Scope = param_scope(&d.params);
    let mut ctx = Ctx::new(task, fluent, init, guard);
    ctx.fresh = Some(Vec::new());
    ctx.fresh_base = n;
    let variants =
        ctx.dnf(&d.formula, true, &mut scope)
            .map_err(|why| CompileError::CannotNormalise {
                what: Construct::Derived(d.name.clone()),
                why,
            })?;
    let fresh = ctx.fresh.take().unwrap_or_default();
    for mut conj in variants {
        let mut cands = candidates.clone();
        keep_free_variables(&mut conj, &fresh, n, &mut cands);
        let mut rule = LAction::new(d.name.clone(), cands, false, usize::MAX);
        rule.add.push(head.clone());
        split(&conj, &mut rule.pre, &mut rule.neg, &mut rule.eq);
        task.axioms.push(rule);
    }
    Ok(())
}

/// The stratum of each rule (the model's stratifier, [`crate::model::strata::levels`]): at least
/// that of every derived atom of its body, and above that of every negated one. An error names a
/// predicate defined through its own negation.
fn stratify(task: &Task) -> Result<Vec<u32>, CompileError> {
    let heads: Vec<usize> = task.axioms.iter().map(|a| a.add[0].pred as usize).collect();
    let bodies: Vec<Vec<Dep>> = task
        .axioms
        .iter()
        .map(|a| {
            let pos = a.pre.iter().map(|x| (x, false));
            let neg = a.neg.iter().map(|x| (x, true));
            pos.chain(neg)
                .filter(|(x, _)| task.is_derived(x.pred))
                .map(|(x, strict)| Dep {
                    node: x.pred as usize,
                    strict,
                })
                .collect()
        })
        .collect();
    match levels(&heads, &bodies, task.predicates.len()) {
        Ok(level) => Ok(level.into_iter().map(|l| l as u32).collect()),
        Err(c) => Err(CompileError::Invalid(format!(
            "invalid model: the derived predicate '{}' depends on its own negation (not stratified)",
            task.axioms[c.rule].name
        ))),
    }
}

#[inline]
fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

/// The ground rules as flat tables, sorted by stratum, with the scratch space of one evaluation.
pub(crate) struct AxiomEval {
    /// The bits of the derived variables, cleared before each evaluation.
    derived: Vec<u64>,
    /// Per stratum (lowest first), its rules' index range.
    layers: Vec<(u32, u32)>,
    head: Vec<u32>,
    /// Positive conditions outside the rule's stratum (basic or lower), and negated conditions
    /// (basic or lower): final when the stratum starts.
    outer: Csr,
    neg: Csr,
    /// How many positive conditions are derived atoms of the rule's own stratum.
    inner: Vec<u32>,
    /// Per variable, the rules of its stratum having it as a positive condition.
    watch: Csr,
    counter: Vec<u32>,
    queue: Vec<u32>,
}

const DEAD: u32 = u32::MAX;

impl AxiomEval {
    /// The evaluator of `axioms` over `n_vars` state variables, `is_derived` saying which are
    /// derived.
    pub(crate) fn new(n_vars: usize, axioms: &[GroundAxiom], is_derived: &[bool]) -> AxiomEval {
        let words = n_vars.div_ceil(64).max(1);
        let mut derived = vec![0u64; words];
        for (v, _) in is_derived.iter().enumerate().filter(|(_, &d)| d) {
            derived[v / 64] |= 1 << (v % 64);
        }
        let mut order: Vec<usize> = (0..axioms.len()).collect();
        order.sort_by_key(|&i| axioms[i].layer);
        let mut var_layer = vec![DEAD; n_vars];
        for a in axioms {
            var_layer[a.head as usize] = a.layer;
        }
        let mut layers: Vec<(u32, u32)> = Vec::new();
        for (r, &i) in order.iter().enumerate() {
            let r = r as u32;
            match layers.last_mut() {
                Some(l) if axioms[order[l.0 as usize]].layer == axioms[i].layer => l.1 = r + 1,
                _ => layers.push((r, r + 1)),
            }
        }
        let same = |a: &GroundAxiom, v: u32| var_layer[v as usize] == a.layer;
        let mut watch: Vec<Vec<u32>> = vec![Vec::new(); n_vars];
        for (r, &i) in order.iter().enumerate() {
            for &v in &axioms[i].pre {
                if same(&axioms[i], v) {
                    watch[v as usize].push(r as u32);
                }
            }
        }
        let rows = |f: &dyn Fn(&GroundAxiom) -> Vec<u32>| {
            Csr::from_rows(order.iter().map(|&i| f(&axioms[i])))
        };
        AxiomEval {
            derived,
            layers,
            head: order.iter().map(|&i| axioms[i].head).collect(),
            outer: rows(&|a| a.pre.iter().copied().filter(|&v| !same(a, v)).collect()),
            neg: rows(&|a| a.neg.clone()),
            inner: order
                .iter()
                .map(|&i| {
                    let a = &axioms[i];
                    a.pre.iter().filter(|&&v| same(a, v)).count() as u32
                })
                .collect(),
            watch: Csr::from_rows(watch.into_iter()),
            counter: vec![0; axioms.len()],
            queue: Vec::new(),
        }
    }

    /// Clears the derived atoms of `state`, leaving its basic ones.
    pub(crate) fn clear(&self, state: &mut [u64]) {
        for (w, m) in state.iter_mut().zip(&self.derived) {
            *w &= !m;
        }
    }

    /// Recomputes the derived atoms of `state` from its basic atoms; `Some` when a limit stopped it.
    pub(crate) fn close(&mut self, state: &mut [u64], guard: &mut Guard) -> Option<StopReason> {
        self.clear(state);
        for li in 0..self.layers.len() {
            let (start, end) = self.layers[li];
            self.queue.clear();
            for r in start..end {
                if r.is_multiple_of(1024) {
                    if let Some(stop) = guard.check() {
                        return Some(stop);
                    }
                }
                let ri = r as usize;
                let ok = self.outer.row(ri).iter().all(|&v| holds(state, v))
                    && !self.neg.row(ri).iter().any(|&v| holds(state, v));
                self.counter[ri] = if ok { self.inner[ri] } else { DEAD };
                if self.counter[ri] == 0 {
                    self.fire(state, r);
                }
            }
            let mut steps = 0u32;
            while let Some(v) = self.queue.pop() {
                steps = steps.wrapping_add(1);
                if steps.is_multiple_of(1024) {
                    if let Some(stop) = guard.check() {
                        return Some(stop);
                    }
                }
                for k in 0..self.watch.row(v as usize).len() {
                    let r = self.watch.row(v as usize)[k];
                    let c = &mut self.counter[r as usize];
                    if *c != DEAD && *c > 0 {
                        *c -= 1;
                        if *c == 0 {
                            self.fire(state, r);
                        }
                    }
                }
            }
        }
        None
    }

    #[inline]
    fn fire(&mut self, state: &mut [u64], r: u32) {
        let h = self.head[r as usize];
        if !holds(state, h) {
            state[(h / 64) as usize] |= 1 << (h % 64);
            self.queue.push(h);
        }
    }
}

/// Keeps only the ground rules whose head some action, conditional effect, goal or kept rule reads
/// (as Fast Downward's translator keeps only the necessary derived atoms): the others cannot
/// change what the search sees.
pub(crate) fn prune(g: &mut super::grounded::Grounded) {
    let n = g.derived_var.len();
    let mut needed = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let need = |v: u32, needed: &mut Vec<bool>, stack: &mut Vec<u32>| {
        if g.derived_var[v as usize] && !needed[v as usize] {
            needed[v as usize] = true;
            stack.push(v);
        }
    };
    for op in &g.ops {
        let conds = op.cond.iter().flat_map(|c| c.pre.iter().chain(&c.neg));
        for &v in op.pre.iter().chain(&op.neg).chain(conds) {
            need(v, &mut needed, &mut stack);
        }
    }
    for &v in g.goal_pos.iter().chain(&g.goal_neg) {
        need(v, &mut needed, &mut stack);
    }
    let mut by_head: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (i, a) in g.axioms.iter().enumerate() {
        by_head[a.head as usize].push(i as u32);
    }
    while let Some(v) = stack.pop() {
        for &i in &by_head[v as usize] {
            let a = &g.axioms[i as usize];
            for &u in a.pre.iter().chain(&a.neg) {
                need(u, &mut needed, &mut stack);
            }
        }
    }
    g.axioms.retain(|a| needed[a.head as usize]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::limits::Limits;
    use std::time::Instant;

    fn rule(head: u32, pre: &[u32], neg: &[u32], layer: u32) -> GroundAxiom {
        GroundAxiom {
            head,
            pre: pre.to_vec(),
            neg: neg.to_vec(),
            layer,
        }
    }

    /// Variables: 0, 1 basic; 2..=4 a chain in stratum 0 (`2 :- 0`, `3 :- 2`, `4 :- 3, 1`, and
    /// `2 :- 4`, a cycle); 5 in stratum 1 (`5 :- not 4`).
    fn eval() -> AxiomEval {
        let axioms = [
            rule(5, &[], &[4], 1),
            rule(4, &[3, 1], &[], 0),
            rule(2, &[0], &[], 0),
            rule(3, &[2], &[], 0),
            rule(2, &[4], &[], 0),
        ];
        let derived = [false, false, true, true, true, true];
        AxiomEval::new(6, &axioms, &derived)
    }

    fn closed(bits: &[u32]) -> Vec<u32> {
        let limits = Limits::default();
        let mut guard = Guard::new(&limits, Instant::now());
        let mut s = vec![0u64];
        for &b in bits {
            s[0] |= 1 << b;
        }
        // Stale derived bits are cleared first.
        s[0] |= 1 << 3;
        assert!(eval().close(&mut s, &mut guard).is_none());
        (0..6).filter(|&v| holds(&s, v)).collect()
    }

    #[test]
    fn strata_are_evaluated_lowest_first_each_to_its_fixpoint() {
        // Nothing basic: the chain stays false and its negation holds in the stratum above.
        assert_eq!(closed(&[]), [5]);
        // 0 alone: 2 and 3 follow, 4 needs 1 as well, so 5 still holds.
        assert_eq!(closed(&[0]), [0, 2, 3, 5]);
        // 0 and 1: the whole chain, and 5 is false (read after stratum 0 is complete).
        assert_eq!(closed(&[0, 1]), [0, 1, 2, 3, 4]);
        // 1 alone: the cycle 2 -> 3 -> 4 -> 2 has no support (least fixpoint).
        assert_eq!(closed(&[1]), [1, 5]);
    }

    #[test]
    fn a_cancelled_run_stops_the_evaluation() {
        let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let limits = Limits {
            cancel: Some(cancel),
            ..Limits::default()
        };
        let mut guard = Guard::new(&limits, Instant::now());
        // Enough rules that the evaluation reaches a check of the guard.
        let axioms: Vec<GroundAxiom> = (0..70_000).map(|_| rule(1, &[0], &[], 0)).collect();
        let mut ax = AxiomEval::new(2, &axioms, &[false, true]);
        let mut s = vec![1u64];
        assert_eq!(ax.close(&mut s, &mut guard), Some(StopReason::Cancelled));
    }
}
