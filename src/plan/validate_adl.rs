//! Plan validation for models beyond STRIPS: preconditions and goals with `or`,
//! `not`, `imply`, `exists`, `forall`; effects with `forall` and `when` (conditions read in the
//! state before the step, deletes before adds); derived predicates evaluated in every state by
//! stratified fixpoint (PDDL 2.2; the rules are stratified here and evaluated by
//! [`super::validate_derive`]). Action costs do not change validity. Same report as
//! [`super::validate`].

use super::cost_terms::{object_names, CostTerms};
use super::guard::Guard;
use super::outcome::StopReason;
use super::plan_text::Plan;
use super::trace::Trace;
use super::validate_derive::{Derivation, Fact};
use super::validation::{step_prologue, StepFailure, StepFailureKind, UnsatisfiedGoal, Validation};
use crate::model::formula::{Effect, Formula};
use crate::model::strata::{stratify, Rule};
use crate::model::{Literal, Model, Param, TypeTable};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

struct World<'m> {
    types: TypeTable,
    /// Every object and constant with its type, in declaration order.
    objects: Vec<(&'m str, &'m str)>,
    derivation: Derivation<'m>,
    /// The run's deadline and cancel flag ([`World::bound_by`]), read every [`HALT_EVERY`]
    /// bindings a quantifier tries; once either is reached `halted` is set, every quantifier
    /// returns at once, and the simulation reports the limit instead of what it evaluated.
    stop_at: Option<std::time::Instant>,
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ticks: std::cell::Cell<u32>,
    halted: std::cell::Cell<bool>,
    /// The model and its rules by stratum (lowest first), for the old evaluation the tests compare
    /// with.
    #[cfg(test)]
    model: &'m Model,
    #[cfg(test)]
    strata: Vec<Vec<usize>>,
}

/// How many bindings a quantifier tries between two reads of the clock.
const HALT_EVERY: u32 = 4096;

/// A variable binding: innermost last, looked up from the end (shadowing works).
type Binding<'m> = Vec<(&'m str, &'m str)>;

impl<'m> World<'m> {
    fn new(model: &'m Model) -> Result<World<'m>, String> {
        let mut objects: Vec<(&str, &str)> = Vec::new();
        for o in model.constants.iter().chain(&model.problem.objects) {
            if !objects.iter().any(|(n, _)| *n == o.name) {
                objects.push((&o.name, o.ty_or_object()));
            }
        }
        let strata = stratify(&model.derived, Rule::Pddl).map_err(|e| {
            format!(
                "the derived predicate '{}' depends on its own negation (not stratified)",
                model.derived[e.rule].name
            )
        })?;
        let types = TypeTable::new(&model.types);
        let derivation = Derivation::new(&model.derived, &strata, &objects, &types);
        Ok(World {
            #[cfg(test)]
            model,
            types,
            objects,
            #[cfg(test)]
            strata,
            derivation,
            stop_at: None,
            cancel: None,
            ticks: std::cell::Cell::new(0),
            halted: std::cell::Cell::new(false),
        })
    }

    /// Reads the guard's deadline and cancel flag while evaluating quantifiers.
    fn bound_by(mut self, guard: &Guard) -> World<'m> {
        self.stop_at = guard.deadline();
        self.cancel = guard.cancel_flag();
        self
    }

    /// One binding tried: whether a limit is reached (checked every [`HALT_EVERY`] calls).
    fn halting(&self) -> bool {
        if self.halted.get() {
            return true;
        }
        let t = self.ticks.get() + 1;
        self.ticks.set(t % HALT_EVERY);
        if t < HALT_EVERY {
            return false;
        }
        let late = self.stop_at.is_some_and(|d| std::time::Instant::now() >= d);
        let cancelled = self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        self.halted.set(late || cancelled);
        late || cancelled
    }

    fn fits(&self, ty: &str, types: &[String]) -> bool {
        types.is_empty() || types.iter().any(|t| self.types.is_subtype(ty, t))
    }

    /// Every assignment of objects to `ps` (respecting their types), each passed to `f` until it
    /// returns `Some`.
    fn each_binding<T>(
        &self,
        ps: &'m [Param],
        b: &mut Binding<'m>,
        f: &mut dyn FnMut(&mut Binding<'m>) -> Option<T>,
    ) -> Option<T> {
        let Some((p, rest)) = ps.split_first() else {
            return f(b);
        };
        for &(name, ty) in &self.objects {
            if self.halting() {
                return None;
            }
            if self.fits(ty, &p.types) {
                b.push((&p.name, name));
                let r = self.each_binding(rest, b, f);
                b.pop();
                if r.is_some() {
                    return r;
                }
            }
        }
        None
    }

    /// Whether some binding of `ps` makes `g` hold. The literals of a conjunctive body are checked
    /// as soon as the variables of `ps` they use are bound, and a false one prunes every extension
    /// of the binding (pizza-overcooked p05's goal: 8 variables, about 4e8 bindings).
    fn exists(
        &self,
        ps: &'m [Param],
        g: &'m Formula,
        b: &mut Binding<'m>,
        s: &HashSet<Fact<'m>>,
    ) -> bool {
        let body: &[Formula] = match g {
            Formula::And(v) => v,
            other => std::slice::from_ref(other),
        };
        // Each literal with the number of variables of `ps` that must be bound to read it.
        let lits: Vec<(usize, &'m Literal)> = body
            .iter()
            .filter_map(|x| match x {
                Formula::Lit(l) => Some(l),
                _ => None,
            })
            .map(|l| {
                let need = ps
                    .iter()
                    .rposition(|p| l.args.contains(&p.name))
                    .map_or(0, |k| k + 1);
                (need, l)
            })
            .collect();
        if lits.iter().any(|&(n, l)| n == 0 && !self.holds(l, b, s)) {
            return false;
        }
        let candidates: Vec<Vec<&'m str>> = ps
            .iter()
            .map(|p| {
                self.objects
                    .iter()
                    .filter(|(_, ty)| self.fits(ty, &p.types))
                    .map(|&(name, _)| name)
                    .collect()
            })
            .collect();
        self.exists_from(ps, 0, &candidates, &lits, g, b, s)
    }

    #[allow(clippy::too_many_arguments)]
    fn exists_from(
        &self,
        ps: &'m [Param],
        k: usize,
        candidates: &[Vec<&'m str>],
        lits: &[(usize, &'m Literal)],
        g: &'m Formula,
        b: &mut Binding<'m>,
        s: &HashSet<Fact<'m>>,
    ) -> bool {
        if k == ps.len() {
            return self.eval(g, b, s);
        }
        for &o in &candidates[k] {
            if self.halting() {
                return false;
            }
            b.push((&ps[k].name, o));
            let ok = lits.iter().all(|&(n, l)| n != k + 1 || self.holds(l, b, s))
                && self.exists_from(ps, k + 1, candidates, lits, g, b, s);
            b.pop();
            if ok {
                return true;
            }
        }
        false
    }

    fn ground(&self, l: &'m Literal, b: &Binding<'m>) -> Fact<'m> {
        let args = l
            .args
            .iter()
            .map(|a| {
                b.iter()
                    .rev()
                    .find(|(v, _)| *v == a)
                    .map_or(a.as_str(), |(_, o)| *o)
            })
            .collect();
        (l.predicate.as_str(), args)
    }

    fn holds(&self, l: &'m Literal, b: &Binding<'m>, s: &HashSet<Fact<'m>>) -> bool {
        let fact = self.ground(l, b);
        let truth = if l.is_equality() {
            fact.1.len() == 2 && fact.1[0] == fact.1[1]
        } else {
            s.contains(&fact)
        };
        truth != l.negated
    }

    fn eval(&self, f: &'m Formula, b: &mut Binding<'m>, s: &HashSet<Fact<'m>>) -> bool {
        match f {
            Formula::Lit(l) => self.holds(l, b, s),
            Formula::And(v) => v.iter().all(|g| self.eval(g, b, s)),
            Formula::Or(v) => v.iter().any(|g| self.eval(g, b, s)),
            Formula::Not(g) => !self.eval(g, b, s),
            Formula::Imply(x, y) => !self.eval(x, b, s) || self.eval(y, b, s),
            Formula::Exists(ps, g) => self.exists(ps, g, b, s),
            Formula::Forall(ps, g) => self
                .each_binding(ps, b, &mut |b| (!self.eval(g, b, s)).then_some(()))
                .is_none(),
        }
    }

    /// The state with its derived facts added.
    fn close(
        &self,
        basic: &HashSet<Fact<'m>>,
        guard: &Guard,
    ) -> Result<HashSet<Fact<'m>>, StopReason> {
        let derived = self
            .derivation
            .close(basic.iter().map(|(p, a)| (*p, a.as_slice())), guard)?;
        let mut s = basic.clone();
        s.extend(derived);
        Ok(s)
    }

    /// Collects the effect's deletes and adds, conditions read in `s` (the state before the step),
    /// under the guard: each change collected is charged [`FACT_BYTES`] (twice for an add) on top
    /// of `held` (a
    /// `forall` effect over pairs of 1,300 objects collects 1.7 million).
    fn effect(
        &self,
        e: &'m Effect,
        b: &mut Binding<'m>,
        s: &HashSet<Fact<'m>>,
        out: &mut (Vec<Fact<'m>>, Vec<Fact<'m>>),
        held: usize,
        guard: &mut Guard,
    ) -> Result<(), StopReason> {
        match e {
            Effect::Lit(l) if l.is_equality() => {}
            Effect::Lit(l) => {
                // An add is kept twice at the end of the step: collected, and in the state.
                let bytes = held + (out.0.len() + 2 * out.1.len()) * FACT_BYTES;
                if let Some(stop) = guard.check().or_else(|| guard.memory(bytes)) {
                    return Err(stop);
                }
                if l.negated {
                    out.0.push(self.ground(l, b));
                } else {
                    out.1.push(self.ground(l, b));
                }
            }
            Effect::And(v) => {
                for x in v {
                    self.effect(x, b, s, out, held, guard)?;
                }
            }
            Effect::Forall(ps, x) => {
                let stop =
                    self.each_binding(ps, b, &mut |b| self.effect(x, b, s, out, held, guard).err());
                if let Some(stop) = stop {
                    return Err(stop);
                }
            }
            Effect::When(c, x) => {
                if self.eval(c, b, s) {
                    self.effect(x, b, s, out, held, guard)?;
                }
            }
        }
        Ok(())
    }
}

/// Estimated bytes of one ground atom collected or kept in the state (a name, a vector of argument
/// names, the hash set's share).
const FACT_BYTES: usize = 112;

fn atom_text((p, a): &Fact) -> String {
    format!("{p}({})", a.join(", "))
}

/// Records in the trace the derived atoms of the state `basic` (closed: `full`), for a model with
/// derived predicates; returns the bytes they take.
fn trace_derived(
    model: &Model,
    trace: &mut Trace,
    basic: &HashSet<Fact>,
    full: &HashSet<Fact>,
) -> usize {
    if model.derived.is_empty() {
        return 0;
    }
    trace.push_derived(full.difference(basic).map(atom_text))
}

/// Simulates `plan` on a model beyond STRIPS, under the guard's limits.
pub(crate) fn validate_adl<'m>(
    model: &'m Model,
    plan: &Plan,
    guard: &mut Guard,
    keep_trace: bool,
) -> Result<Validation, StopReason> {
    let mut v = Validation::default();
    let w = match World::new(model) {
        Ok(w) => w.bound_by(guard),
        Err(e) => {
            v.model_error = Some(e);
            return Ok(v);
        }
    };
    let lower: HashMap<String, &str> = w
        .objects
        .iter()
        .map(|(n, _)| (n.to_ascii_lowercase(), *n))
        .collect();
    let mut state: HashSet<Fact> = model
        .problem
        .init
        .iter()
        .filter(|l| !l.negated && !l.is_equality())
        .map(|l| {
            (
                l.predicate.as_str(),
                l.args.iter().map(String::as_str).collect(),
            )
        })
        .collect();
    if keep_trace {
        v.trace = Trace::start(state.iter().map(atom_text));
    }
    let costs = CostTerms::new(model, &object_names(model));
    let mut bytes = 0usize;
    for (i, step) in plan.steps.iter().enumerate() {
        if let Some(stop) = guard.check_now().or_else(|| guard.memory(bytes)) {
            return Err(stop);
        }
        let mut b: Binding = Vec::new();
        let object = |arg: &str| lower.get(&arg.to_ascii_lowercase()).copied();
        let type_error = |o: &str, types: &[String]| {
            let ty = w.objects.iter().find(|(n, _)| *n == o).map_or("", |x| x.1);
            (!w.fits(ty, types)).then(|| ty.to_string())
        };
        let make = |p: &'m Param, o: &'m str| (p.name.as_str(), o);
        let ai = match step_prologue(model, &costs, i, step, object, type_error, make, &mut b) {
            Ok(ai) => ai,
            Err(f) => return Ok(v.failed(*f)),
        };
        let a = &model.actions[ai];
        let full = w.close(&state, guard)?;
        if keep_trace {
            bytes += trace_derived(model, &mut v.trace, &state, &full);
        }
        let list = model.action_pointer(ai, "preconditions");
        let literal_fail = a
            .preconditions
            .iter()
            .position(|l| !w.holds(l, &b, &full))
            .map(|j| {
                (
                    a.preconditions[j].to_string(),
                    model.literal_pointer(ai, "preconditions", j),
                )
            });
        let formula_fail = || {
            a.precondition_formulas
                .iter()
                .position(|f| !w.eval(f, &mut b.clone(), &full))
                .map(|j| {
                    let at = model.adl_pointer(&list, a.preconditions.len(), j);
                    (a.precondition_formulas[j].to_string(), at)
                })
        };
        let failed = literal_fail.or_else(formula_fail);
        if w.halted.get() {
            return Err(halted(guard));
        }
        if let Some((text, path)) = failed {
            let msg = format!(
                "precondition {text} does not hold in the state before this step (with {})",
                step.args.join(", ")
            );
            v.failure = Some(StepFailure::at(
                i,
                step,
                StepFailureKind::PreconditionFalse,
                Some(text),
                Some(path),
                msg,
            ));
            return Ok(v);
        }
        let mut changes = (Vec::new(), Vec::new());
        for l in &a.effects {
            w.effect_literal(l, &b, &mut changes);
        }
        let held = bytes + state.len() * FACT_BYTES;
        for e in &a.compound_effects {
            w.effect(e, &mut b, &full, &mut changes, held, guard)?;
        }
        if w.halted.get() {
            return Err(halted(guard));
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for d in &changes.0 {
            if state.remove(d) && keep_trace {
                removed.push(atom_text(d));
            }
        }
        for a in changes.1 {
            if keep_trace && !state.contains(&a) {
                added.push(atom_text(&a));
            }
            state.insert(a);
        }
        v.steps_applied += 1;
        if keep_trace {
            bytes += v.trace.push(added, removed);
        }
    }
    let full = w.close(&state, guard)?;
    if keep_trace {
        trace_derived(model, &mut v.trace, &state, &full);
    }
    let goal = &model.problem.goal;
    for (j, l) in goal.iter().enumerate() {
        if !w.holds(l, &Vec::new(), &full) {
            v.unsatisfied_goals.push(UnsatisfiedGoal {
                index: j,
                path: model.pointer("/problem/goal", j),
                literal: l.to_string(),
            });
        }
    }
    for (j, f) in model.problem.goal_formulas.iter().enumerate() {
        if !w.eval(f, &mut Vec::new(), &full) {
            v.unsatisfied_goals.push(UnsatisfiedGoal {
                index: goal.len() + j,
                path: model.adl_pointer("/problem/goal", goal.len(), j),
                literal: f.to_string(),
            });
        }
    }
    if w.halted.get() {
        return Err(halted(guard));
    }
    v.valid = v.unsatisfied_goals.is_empty();
    Ok(v)
}

/// The limit that halted a quantifier's evaluation, as the guard reads it.
fn halted(guard: &Guard) -> StopReason {
    guard
        .check_now()
        .unwrap_or_else(|| StopReason::TimeLimit("the time limit was reached".to_string()))
}

impl<'m> World<'m> {
    /// The straightforward evaluation `close` replaced, kept to cross-check it: every binding of
    /// every rule's parameters tried in passes (stratum by stratum, each to its fixpoint); a fact
    /// derived in a pass is read by the rest of that pass at once.
    #[cfg(test)]
    fn close_naive(
        &self,
        basic: &HashSet<Fact<'m>>,
        guard: &Guard,
    ) -> Result<HashSet<Fact<'m>>, StopReason> {
        let model: &'m Model = self.model;
        let mut s = basic.clone();
        for stratum in &self.strata {
            // Every candidate fact of the stratum's rules, once: (rule, its binding).
            let mut candidates: Vec<(usize, Binding<'m>)> = Vec::new();
            for &r in stratum {
                let rule = &model.derived[r];
                self.each_binding(&rule.params, &mut Vec::new(), &mut |b| {
                    candidates.push((r, b.clone()));
                    None::<()>
                });
            }
            loop {
                if let Some(stop) = guard.check_now() {
                    return Err(stop);
                }
                let mut changed = false;
                for (r, b) in &mut candidates {
                    let rule = &model.derived[*r];
                    let fact: Fact<'m> = (&rule.name, b.iter().map(|(_, o)| *o).collect());
                    if !s.contains(&fact) && self.eval(&rule.formula, b, &s) {
                        s.insert(fact);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        Ok(s)
    }

    fn effect_literal(
        &self,
        l: &'m Literal,
        b: &Binding<'m>,
        out: &mut (Vec<Fact<'m>>, Vec<Fact<'m>>),
    ) {
        if l.is_equality() {
            return;
        }
        let f = self.ground(l, b);
        if l.negated {
            out.0.push(f);
        } else {
            out.1.push(f);
        }
    }
}

#[cfg(test)]
mod tests;
