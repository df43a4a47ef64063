//! The evaluation of a model's formulas in a state, for the simulation beyond STRIPS: the
//! objects with their types, preconditions and goals with `or`, `not`, `imply`, `exists`,
//! `forall`; effects with `forall` and `when` (conditions read in the state before the step); the
//! state closed under the derived predicates (PDDL 2.2, stratified here, evaluated by
//! [`super::derive`]); quantifiers bounded by the run's deadline and cancel flag.

use super::derive::{Derivation, Fact};
use crate::model::formula::{Effect, Formula};
use crate::model::strata::{stratify, Rule};
use crate::model::{Literal, Model, Param, TypeTable};
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use rustc_hash::FxHashSet as HashSet;

/// Why a model's formulas cannot be evaluated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the derived predicate '{name}' depends on its own negation (not stratified)")]
pub(super) struct NotStratified {
    /// The derived predicate.
    pub(super) name: String,
}

/// A model's objects, types and derived rules: what evaluating its formulas in a state reads.
pub(super) struct World<'m> {
    types: TypeTable,
    /// Every object and constant with its type, in declaration order.
    pub(super) objects: Vec<(&'m str, &'m str)>,
    derivation: Derivation<'m>,
    /// The run's deadline and cancel flag ([`World::bound_by`]), read every [`HALT_EVERY`]
    /// bindings a quantifier tries; once either is reached `halted` is set, every quantifier
    /// returns at once, and the simulation reports the limit instead of what it evaluated.
    stop_at: Option<std::time::Instant>,
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ticks: std::cell::Cell<u32>,
    pub(super) halted: std::cell::Cell<bool>,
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
pub(super) type Binding<'m> = Vec<(&'m str, &'m str)>;

impl<'m> World<'m> {
    /// The model's objects and its derived rules compiled by stratum; an error when the rules
    /// are not stratified.
    pub(super) fn new(model: &'m Model) -> Result<World<'m>, NotStratified> {
        let mut objects: Vec<(&str, &str)> = Vec::new();
        for o in model.constants.iter().chain(&model.problem.objects) {
            if !objects.iter().any(|(n, _)| *n == o.name) {
                objects.push((&o.name, o.ty_or_object()));
            }
        }
        let strata = stratify(&model.derived, Rule::Pddl).map_err(|e| NotStratified {
            name: model.derived[e.rule].name.clone(),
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
    pub(super) fn bound_by(mut self, guard: &Guard) -> World<'m> {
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

    pub(super) fn fits(&self, ty: &str, types: &[String]) -> bool {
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

    pub(super) fn holds(&self, l: &'m Literal, b: &Binding<'m>, s: &HashSet<Fact<'m>>) -> bool {
        let fact = self.ground(l, b);
        let truth = if l.is_equality() {
            fact.1.len() == 2 && fact.1[0] == fact.1[1]
        } else {
            s.contains(&fact)
        };
        truth != l.negated
    }

    pub(super) fn eval(&self, f: &'m Formula, b: &mut Binding<'m>, s: &HashSet<Fact<'m>>) -> bool {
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
    pub(super) fn close(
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
    pub(super) fn effect(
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
pub(super) const FACT_BYTES: usize = 112;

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

    pub(super) fn effect_literal(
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
