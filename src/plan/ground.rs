//! Grounding by relaxed reachability from the initial state (as Fast Downward's translator does): a
//! semi-naive fixpoint that joins each action's positive preconditions over the facts reached so far
//! (with per-argument indices), so only relaxed-reachable ground actions are ever built. Static facts
//! (predicates no action changes) are checked at grounding and folded away; equality is resolved here.
//! The rules of derived predicates (`axioms.rs`) are grounded in the same fixpoint, each like an
//! action whose only effect is its head, and charged to the guard as actions are.

use super::estimate::{refuse_free, PerInstance};
use super::grounded::{GroundAxiom, GroundCond, GroundOp, Grounded, UnreachableGoal};
use super::guard::{table_growth, vec_growth, Guard};
use super::outcome::StopReason;
use super::task::{bind, Atom, LAction, Task, Term};
use std::collections::{HashMap, HashSet};

const UNBOUND: u32 = u32::MAX;

struct Joiner<'a> {
    task: &'a Task,
    /// The actions, then the derived predicates' rules: what the fixpoint grounds.
    rules: Vec<&'a LAction>,
    by_pred: Vec<Vec<u32>>,
    by_arg: HashMap<(u32, usize, u32), Vec<u32>>,
    stamp: Vec<u32>,
    facts: Vec<Box<[u32]>>,
    fact_ids: HashMap<Box<[u32]>, u32>,
    pending: HashSet<Box<[u32]>>,
    bindings: Vec<(u32, Box<[u32]>)>,
    /// Per rule, bindings dropped for a cost term without a value.
    undefined_cost: Vec<usize>,
    allowed: Vec<Vec<Vec<bool>>>,
    /// Estimated bytes of one ground instance per action schema.
    per_instance: PerInstance,
    bytes: usize,
    stop: Option<StopReason>,
}

fn key(pred: u32, args: &[u32]) -> Box<[u32]> {
    let mut k = Vec::with_capacity(args.len() + 1);
    k.push(pred);
    k.extend_from_slice(args);
    k.into_boxed_slice()
}

impl<'a> Joiner<'a> {
    /// Hands the tables built so far to [`super::guard::drop_later`] (a stopped run's caller does
    /// not wait for millions of frees).
    fn discard(&mut self) {
        super::guard::drop_later((
            std::mem::take(&mut self.facts),
            std::mem::take(&mut self.fact_ids),
            std::mem::take(&mut self.pending),
            std::mem::take(&mut self.by_arg),
            std::mem::take(&mut self.bindings),
        ));
    }

    /// Adds a fact reached in round `stamp`; `Some(memory limit)` instead when growing the fact
    /// tables would take the process past the bound.
    fn insert_fact(&mut self, k: Box<[u32]>, stamp: u32, guard: &Guard) -> Option<StopReason> {
        if self.fact_ids.contains_key(&k) {
            return None;
        }
        let n = self.facts.len();
        let at_once = table_growth(n, self.fact_ids.capacity(), 24)
            + vec_growth(n, self.facts.capacity(), 16)
            + vec_growth(n, self.stamp.capacity(), 4);
        if at_once > 0 {
            if let Some(stop) = guard.room(at_once) {
                return Some(stop);
            }
        }
        let id = self.facts.len() as u32;
        let pred = k[0];
        self.by_pred[pred as usize].push(id);
        for (pos, &o) in k[1..].iter().enumerate() {
            self.by_arg.entry((pred, pos, o)).or_default().push(id);
        }
        self.bytes += 64 + 12 * k.len();
        self.fact_ids.insert(k.clone(), id);
        self.facts.push(k);
        self.stamp.push(stamp);
        None
    }

    /// All bindings of rule `ai` (an action or a derived predicate's rule) whose positive preconditions use facts of age: before `pivot` older
    /// than round `t`, at `pivot` exactly round `t`, after it at most round `t`.
    fn ground_action(&mut self, ai: usize, pivot: Option<usize>, t: u32, guard: &mut Guard) {
        let a = self.rules[ai];
        let by_pred = &self.by_pred;
        let order = match join_order(a, pivot, |p| by_pred[p as usize].len(), guard) {
            Ok(o) => o,
            Err(stop) => {
                self.stop = Some(stop);
                return;
            }
        };
        let mut bound = vec![false; a.candidates.len()];
        for &i in &order {
            mark(&a.pre[i], &mut bound);
        }
        let free: Vec<usize> = (0..a.candidates.len()).filter(|&p| !bound[p]).collect();
        let mut binding = vec![UNBOUND; a.candidates.len()];
        self.join(a, ai, &order, pivot, t, &free, &mut binding, guard);
    }

    /// The facts that may match precondition `idx` under `binding`: the shortest index list of a
    /// bound argument position (or all facts of its predicate); `None` when a bound position has
    /// no fact at all.
    fn candidates(&self, atom: &Atom, binding: &[u32]) -> Option<Vec<u32>> {
        let mut list: &[u32] = &self.by_pred[atom.pred as usize];
        for (pos, term) in atom.args.iter().enumerate() {
            let o = match *term {
                Term::Obj(o) => o,
                Term::Param(p) if binding[p] != UNBOUND => binding[p],
                _ => continue,
            };
            match self.by_arg.get(&(atom.pred, pos, o)) {
                Some(l) if l.len() < list.len() => list = l,
                Some(_) => {}
                None => return None,
            }
        }
        Some(list.to_vec())
    }

    /// Joins the preconditions in `order`, each against the facts of its age (see
    /// [`Joiner::ground_action`]), then binds the `free` parameters. Depth-first with an explicit
    /// stack of levels, one per precondition: an action may have thousands (a `forall` over many
    /// objects), more than a thread's stack holds as recursion.
    #[allow(clippy::too_many_arguments)]
    fn join(
        &mut self,
        a: &'a LAction,
        ai: usize,
        order: &[usize],
        pivot: Option<usize>,
        t: u32,
        free: &[usize],
        binding: &mut Vec<u32>,
        guard: &mut Guard,
    ) {
        struct Level {
            list: Vec<u32>,
            pos: usize,
            /// The parameters this level's current fact bound.
            newly: Vec<usize>,
        }
        if order.is_empty() {
            self.free_params(a, ai, free, 0, binding, guard);
            return;
        }
        let level = |j: &Self, k: usize, binding: &[u32]| {
            j.candidates(&a.pre[order[k]], binding).map(|list| Level {
                list,
                pos: 0,
                newly: Vec::new(),
            })
        };
        let Some(first) = level(self, 0, binding) else {
            return;
        };
        let mut levels = vec![first];
        while !levels.is_empty() {
            if self.stop.is_some() {
                return;
            }
            let k = levels.len() - 1;
            let lv = &mut levels[k];
            for &p in &lv.newly {
                binding[p] = UNBOUND;
            }
            lv.newly.clear();
            let Some(&f) = lv.list.get(lv.pos) else {
                levels.pop();
                continue;
            };
            lv.pos += 1;
            if let Some(m) = guard.check() {
                self.stop = Some(m);
                return;
            }
            let idx = order[k];
            let atom = &a.pre[idx];
            let s = self.stamp[f as usize];
            let age_ok = match pivot {
                Some(p) if idx == p => s == t,
                Some(p) if idx < p => s < t,
                _ => s <= t,
            };
            let fact = &self.facts[f as usize];
            if !age_ok || fact.len() != atom.args.len() + 1 {
                continue;
            }
            let mut ok = true;
            for (pos, term) in atom.args.iter().enumerate() {
                let o = fact[pos + 1];
                ok = match *term {
                    Term::Obj(c) => c == o,
                    Term::Param(p) if binding[p] == UNBOUND => {
                        let fits = self.allowed[ai][p][o as usize];
                        if fits {
                            binding[p] = o;
                            lv.newly.push(p);
                        }
                        fits
                    }
                    Term::Param(p) => binding[p] == o,
                };
                if !ok {
                    break;
                }
            }
            if !ok {
                continue;
            }
            if k + 1 == order.len() {
                self.free_params(a, ai, free, 0, binding, guard);
            } else if let Some(next) = level(self, k + 1, binding) {
                levels.push(next);
            }
        }
    }

    fn free_params(
        &mut self,
        a: &'a LAction,
        ai: usize,
        free: &[usize],
        k: usize,
        binding: &mut Vec<u32>,
        guard: &mut Guard,
    ) {
        if k == free.len() {
            self.emit(a, ai, binding, guard);
            return;
        }
        if k == 0 {
            if let Some(m) = refuse_free(self.task, a, free, self.bytes, guard) {
                self.stop = Some(m);
                return;
            }
        }
        let p = free[k];
        for &o in &a.candidates[p] {
            binding[p] = o;
            self.free_params(a, ai, free, k + 1, binding, guard);
            if self.stop.is_some() {
                break;
            }
        }
        binding[p] = UNBOUND;
    }

    fn emit(&mut self, a: &LAction, ai: usize, binding: &[u32], guard: &mut Guard) {
        if let Some(m) = guard.check().or_else(|| guard.memory(self.bytes)) {
            self.stop = Some(m);
            return;
        }
        let term = |t: &Term| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        };
        for e in &a.eq {
            if (term(&e.a) == term(&e.b)) == e.negated {
                return;
            }
        }
        for n in &a.neg {
            let args = bind(&n.args, binding);
            if !self.task.fluent[n.pred as usize] && self.fact_ids.contains_key(&key(n.pred, &args))
            {
                return;
            }
            // `p(x)` and `not p(x)` together: never applicable.
            let same = |p: &Atom| p.pred == n.pred && bind(&p.args, binding) == args;
            if a.pre.iter().any(same) {
                return;
            }
        }
        // An instance whose cost term has no value does not exist (as in Fast Downward).
        if self.task.costs.cost(a.source, binding).is_err() {
            self.undefined_cost[ai] += 1;
            return;
        }
        // Conditional adds count as reachable with the action (an over-approximation).
        for e in a.add.iter().chain(a.cond.iter().flat_map(|c| &c.add)) {
            // One action may add millions of atoms (a `forall` effect over many objects).
            if let Some(m) = guard.check().or_else(|| guard.memory(self.bytes)) {
                self.stop = Some(m);
                return;
            }
            let k = key(e.pred, &bind(&e.args, binding));
            if !self.fact_ids.contains_key(&k) {
                let len = k.len();
                let at_once = table_growth(self.pending.len(), self.pending.capacity(), 16);
                if at_once > 0 {
                    if let Some(m) = guard.room(at_once) {
                        self.stop = Some(m);
                        return;
                    }
                }
                if self.pending.insert(k) {
                    self.bytes += 48 + 4 * len;
                }
            }
        }
        self.bytes += self.per_instance.bytes[ai];
        self.bindings.push((ai as u32, binding.into()));
    }
}

/// The order in which the join reads the positive preconditions of `a`: the pivot first, then
/// repeatedly the precondition with the most arguments bound by those before it (a constant counts
/// as bound), of those the one whose predicate has the fewest facts (`facts`), of those the last.
/// A priority queue whose entries are refreshed as parameters become bound: O((n + arguments)
/// log n) for n preconditions, not quadratic, and under the guard.
fn join_order(
    a: &LAction,
    pivot: Option<usize>,
    facts: impl Fn(u32) -> usize,
    guard: &mut Guard,
) -> Result<Vec<usize>, StopReason> {
    use std::cmp::Reverse;
    if let Some(stop) = guard.check() {
        return Err(stop);
    }
    let n = a.pre.len();
    // Per parameter, the preconditions it occurs in (once per occurrence).
    let mut uses: Vec<Vec<u32>> = vec![Vec::new(); a.candidates.len()];
    let mut count = vec![0usize; n];
    for (i, atom) in a.pre.iter().enumerate() {
        for t in &atom.args {
            match *t {
                Term::Param(p) => uses[p].push(i as u32),
                Term::Obj(_) => count[i] += 1,
            }
        }
    }
    let size: Vec<usize> = a.pre.iter().map(|x| facts(x.pred)).collect();
    let mut done = vec![false; n];
    let mut bound = vec![false; a.candidates.len()];
    let mut heap: std::collections::BinaryHeap<(usize, Reverse<usize>, usize)> =
        (0..n).map(|i| (count[i], Reverse(size[i]), i)).collect();
    let mut order = Vec::with_capacity(n);
    let mut take = |i: usize,
                    order: &mut Vec<usize>,
                    heap: &mut std::collections::BinaryHeap<_>,
                    count: &mut [usize],
                    done: &mut [bool]| {
        done[i] = true;
        order.push(i);
        for t in &a.pre[i].args {
            let Term::Param(p) = *t else { continue };
            if std::mem::replace(&mut bound[p], true) {
                continue;
            }
            for &j in &uses[p] {
                let j = j as usize;
                if !done[j] {
                    count[j] += 1;
                    heap.push((count[j], Reverse(size[j]), j));
                }
            }
        }
    };
    if let Some(p) = pivot {
        take(p, &mut order, &mut heap, &mut count, &mut done);
    }
    while let Some((c, _, i)) = heap.pop() {
        if done[i] || c != count[i] {
            continue;
        }
        if let Some(stop) = guard.check() {
            return Err(stop);
        }
        take(i, &mut order, &mut heap, &mut count, &mut done);
    }
    Ok(order)
}

fn mark(atom: &Atom, bound: &mut [bool]) {
    for t in &atom.args {
        if let Term::Param(p) = t {
            bound[*p] = true;
        }
    }
}

/// Computes the relaxed-reachable facts and ground actions, then the search task over fluent facts.
/// Refuses an action schema as soon as a reached binding implies more instances than the memory bound
/// holds (see [`refuse_free`]); the grounding's estimated size is charged to the guard as it grows,
/// and stays charged afterwards.
pub(crate) fn ground(task: &Task, guard: &mut Guard) -> Result<Grounded, StopReason> {
    ground_rules(task, guard, true)
}

/// [`ground`], keeping every ground rule of the derived predicates (also those whose head no
/// action, goal or kept rule reads): what a state space that shows every derived atom needs.
pub(crate) fn ground_every_rule(task: &Task, guard: &mut Guard) -> Result<Grounded, StopReason> {
    ground_rules(task, guard, false)
}

/// [`ground`], the rules nothing reads pruned when `prune`.
fn ground_rules(task: &Task, guard: &mut Guard, prune: bool) -> Result<Grounded, StopReason> {
    let n_obj = task.objects.len();
    let rules: Vec<&LAction> = task.actions.iter().chain(&task.axioms).collect();
    let n_rules = rules.len();
    let allowed_bytes = rules
        .iter()
        .map(|a| a.candidates.len() * n_obj)
        .sum::<usize>();
    if let Some(stop) = guard.memory(allowed_bytes) {
        return Err(stop);
    }
    let allowed = rules
        .iter()
        .map(|a| {
            a.candidates
                .iter()
                .map(|c| {
                    let mut m = vec![false; n_obj];
                    for &o in c {
                        m[o as usize] = true;
                    }
                    m
                })
                .collect()
        })
        .collect();
    let mut j = Joiner {
        task,
        rules,
        by_pred: vec![Vec::new(); task.predicates.len()],
        by_arg: HashMap::new(),
        stamp: Vec::new(),
        facts: Vec::new(),
        fact_ids: HashMap::new(),
        pending: HashSet::new(),
        bindings: Vec::new(),
        undefined_cost: vec![0; n_rules],
        allowed,
        per_instance: PerInstance::new(task),
        bytes: 0,
        stop: None,
    };
    if let Err(stop) = fixpoint(task, &mut j, guard) {
        j.discard();
        return Err(stop);
    }
    let bytes = j.bytes;
    let g = build_task(task, j, guard, prune)?;
    // Each binding was charged for its ground action too; all of it is kept for the whole run.
    guard.hold(bytes);
    if let Some(stop) = guard.check_resident().or_else(|| guard.memory(0)) {
        return Err(stop);
    }
    Ok(g)
}

/// The semi-naive fixpoint of [`ground`]: every round grounds the rules against the facts new in
/// the round before, until no fact is new.
fn fixpoint(task: &Task, j: &mut Joiner, guard: &mut Guard) -> Result<(), StopReason> {
    for (p, args) in &task.init {
        if let Some(stop) = j.insert_fact(key(*p, args), 0, guard) {
            return Err(stop);
        }
    }
    let mut t = 0u32;
    loop {
        let delta: HashSet<u32> = j
            .facts
            .iter()
            .zip(&j.stamp)
            .filter(|(_, &s)| s == t)
            .map(|(k, _)| k[0])
            .collect();
        for ai in 0..j.rules.len() {
            let a = j.rules[ai];
            if a.pre.is_empty() {
                if t == 0 {
                    j.ground_action(ai, None, t, guard);
                }
            } else {
                for p in 0..a.pre.len() {
                    if j.stop.is_some() {
                        break;
                    }
                    if delta.contains(&a.pre[p].pred) {
                        j.ground_action(ai, Some(p), t, guard);
                    }
                }
            }
            if let Some(m) = j.stop.take() {
                return Err(m);
            }
        }
        if j.pending.is_empty() {
            break;
        }
        if let Some(stop) = guard.room(j.pending.len() * 16) {
            return Err(stop);
        }
        let mut new: Vec<Box<[u32]>> = j.pending.drain().collect();
        new.sort();
        let mut new = new.into_iter();
        for k in new.by_ref() {
            let stop = guard
                .check()
                .or_else(|| guard.memory(j.bytes))
                .or_else(|| j.insert_fact(k, t + 1, guard));
            if let Some(stop) = stop {
                super::guard::drop_later(new.collect::<Vec<_>>());
                return Err(stop);
            }
        }
        t += 1;
    }
    Ok(())
}

fn build_task(
    task: &Task,
    j: Joiner,
    guard: &mut Guard,
    prune: bool,
) -> Result<Grounded, StopReason> {
    let mut g = Grounded {
        instances: vec![0; task.actions.len()],
        undefined_cost: j.undefined_cost[..task.actions.len()].to_vec(),
        ..Grounded::default()
    };
    let mut var_of = vec![u32::MAX; j.facts.len()];
    for (f, k) in j.facts.iter().enumerate() {
        if task.fluent[k[0] as usize] {
            var_of[f] = g.var_fact.len() as u32;
            g.var_fact.push(f as u32);
        }
    }
    let lookup = |pred: u32, args: &[u32]| -> Option<u32> {
        j.fact_ids
            .get(&key(pred, args))
            .map(|&f| var_of[f as usize])
            .filter(|&v| v != u32::MAX)
    };
    let n_actions = task.actions.len();
    for (bi, (ai, args)) in j.bindings.iter().enumerate() {
        if let Some(stop) = guard.check() {
            return Err(stop);
        }
        let a = j.rules[*ai as usize];
        let vars = |atoms: &[Atom]| -> Vec<u32> {
            let mut v: Vec<u32> = atoms
                .iter()
                .filter(|x| task.fluent[x.pred as usize])
                .filter_map(|x| lookup(x.pred, &bind(&x.args, args)))
                .collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        let pre = vars(&a.pre);
        let neg = vars(&a.neg);
        if neg.iter().any(|n| pre.binary_search(n).is_ok()) {
            continue;
        }
        if *ai as usize >= n_actions {
            let k = *ai as usize - n_actions;
            let head = vars(&a.add);
            if let Some(&h) = head.first() {
                if pre.binary_search(&h).is_err() && neg.binary_search(&h).is_err() {
                    let layer = task.axiom_layer[k];
                    g.axioms.push(GroundAxiom {
                        head: h,
                        pre,
                        neg,
                        layer,
                    });
                }
            }
            continue;
        }
        g.instances[*ai as usize] += 1;
        let mut add = vars(&a.add);
        let mut del = vars(&a.del);
        let mut cond = Vec::new();
        for c in &a.cond {
            let Some(gc) = ground_cond(task, c, args, &j, &lookup, &vars) else {
                continue;
            };
            if gc.pre.iter().all(|v| pre.binary_search(v).is_ok())
                && gc.neg.iter().all(|v| neg.binary_search(v).is_ok())
            {
                add.extend(gc.add);
                del.extend(gc.del);
            } else {
                cond.push(gc);
            }
        }
        add.sort_unstable();
        add.dedup();
        del.sort_unstable();
        del.dedup();
        del.retain(|d| add.binary_search(d).is_err());
        g.has_cond |= !cond.is_empty();
        g.ops.push(GroundOp {
            binding: bi as u32,
            pre,
            neg,
            add,
            del,
            cond,
        });
    }
    if !task.axioms.is_empty() {
        g.derived_var = g
            .var_fact
            .iter()
            .map(|&f| task.is_derived(j.facts[f as usize][0]))
            .collect();
    }
    for (p, args) in &task.init {
        if let Some(v) = lookup(*p, args) {
            g.init.push(v);
        }
    }
    g.init.sort_unstable();
    g.init.dedup();
    for gl in &task.goal {
        // The hidden goal action's fact stands for the goal formula: never shown by its name.
        let text = || task.atom_text(gl.pred, &gl.args);
        let hidden = task.predicates[gl.pred as usize] == super::task::GOAL_ACTION;
        let present = j.fact_ids.get(&key(gl.pred, &gl.args)).copied();
        let fluent = task.fluent[gl.pred as usize];
        match (gl.negated, present, fluent) {
            (false, None, _) if hidden => g.unsolvable.push(UnreachableGoal::Formula),
            (false, None, _) => g.unsolvable.push(UnreachableGoal::Atom(text())),
            (false, Some(_), false) | (true, None, _) => {}
            (true, Some(_), false) => g.unsolvable.push(UnreachableGoal::NeverFalse(text())),
            (false, Some(f), true) => g.goal_pos.push(var_of[f as usize]),
            (true, Some(f), true) => g.goal_neg.push(var_of[f as usize]),
        }
    }
    for &i in &task.false_goals {
        g.unsolvable.push(UnreachableGoal::FalseEquality(i));
    }
    if prune && !g.axioms.is_empty() {
        super::axioms::prune(&mut g);
    }
    g.facts = j.facts;
    g.fact_ids = j.fact_ids;
    g.bindings = j.bindings;
    Ok(g)
}

/// Grounds a conditional effect for one binding: equalities and static atoms evaluated, fluent
/// atoms as state variables; `None` when its condition can never hold.
fn ground_cond(
    task: &Task,
    c: &super::task::LCond,
    args: &[u32],
    j: &Joiner,
    lookup: &dyn Fn(u32, &[u32]) -> Option<u32>,
    vars: &dyn Fn(&[Atom]) -> Vec<u32>,
) -> Option<GroundCond> {
    let term = |t: &Term| match *t {
        Term::Param(i) => args[i],
        Term::Obj(o) => o,
    };
    if c.eq.iter().any(|e| (term(&e.a) == term(&e.b)) == e.negated) {
        return None;
    }
    let mut pre = Vec::new();
    for x in &c.pre {
        let a = bind(&x.args, args);
        if !task.fluent[x.pred as usize] {
            j.fact_ids.get(&key(x.pred, &a))?;
        } else {
            pre.push(lookup(x.pred, &a)?);
        }
    }
    let mut neg = Vec::new();
    for x in &c.neg {
        let a = bind(&x.args, args);
        if !task.fluent[x.pred as usize] {
            if j.fact_ids.contains_key(&key(x.pred, &a)) {
                return None;
            }
        } else if let Some(v) = lookup(x.pred, &a) {
            neg.push(v);
        }
    }
    pre.sort_unstable();
    pre.dedup();
    neg.sort_unstable();
    neg.dedup();
    if neg.iter().any(|n| pre.binary_search(n).is_ok()) {
        return None;
    }
    Some(GroundCond {
        pre,
        neg,
        add: vars(&c.add),
        del: vars(&c.del),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::limits::Limits;

    /// The order as it was first written (quadratic): the rule [`join_order`] must keep.
    fn reference(a: &LAction, pivot: Option<usize>, facts: &dyn Fn(u32) -> usize) -> Vec<usize> {
        let n = a.pre.len();
        let mut order = Vec::with_capacity(n);
        let mut bound = vec![false; a.candidates.len()];
        if let Some(p) = pivot {
            order.push(p);
            mark(&a.pre[p], &mut bound);
        }
        while order.len() < n {
            let next = (0..n)
                .filter(|i| !order.contains(i))
                .max_by_key(|&i| {
                    let b = a.pre[i]
                        .args
                        .iter()
                        .filter(|t| match t {
                            Term::Param(p) => bound[*p],
                            Term::Obj(_) => true,
                        })
                        .count();
                    (b, usize::MAX - facts(a.pre[i].pred))
                })
                .unwrap_or(0);
            order.push(next);
            mark(&a.pre[next], &mut bound);
        }
        order
    }

    #[test]
    fn the_join_order_is_the_greedy_rule_on_random_actions() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rand = |m: usize| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % m as u64) as usize
        };
        let limits = Limits::default();
        let mut guard = Guard::new(&limits, std::time::Instant::now());
        for _ in 0..500 {
            let params = 1 + rand(6);
            let pre: Vec<Atom> = (0..rand(12))
                .map(|i| Atom {
                    pred: rand(4) as u32,
                    args: (0..rand(4))
                        .map(|_| {
                            if rand(4) == 0 {
                                Term::Obj(rand(3) as u32)
                            } else {
                                Term::Param(rand(params))
                            }
                        })
                        .collect(),
                    src: i,
                })
                .collect();
            let a = LAction {
                pre,
                ..LAction::new("a".into(), vec![vec![0, 1, 2]; params], false, 0)
            };
            let sizes = [rand(3), rand(3), rand(3), rand(3)];
            let facts = |p: u32| sizes[p as usize];
            let pivots = std::iter::once(None).chain((0..a.pre.len()).map(Some));
            for pivot in pivots {
                let got = join_order(&a, pivot, facts, &mut guard).unwrap();
                assert_eq!(
                    got,
                    reference(&a, pivot, &facts),
                    "{:?} pivot {pivot:?}",
                    a.pre
                );
            }
        }
    }
}
