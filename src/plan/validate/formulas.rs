//! The simulation beyond STRIPS: a step's precondition literals and formulas tested, and its
//! effects (literals, `forall`, `when`) collected, in the state before the step closed under the
//! derived predicates; the goal tested in the final state, closed the same way. The state is a set
//! of atoms named as the model names them; formulas are evaluated by [`World`]. Action costs do
//! not change validity.

use super::derive::Fact;
use super::simulation::{Record, Semantics, Unmet};
use super::world::{Binding, NotStratified, World, FACT_BYTES};
use crate::model::{Model, Param};
use crate::plan::cost_terms::{object_names, CostTerms};
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use crate::plan::plan_text::PlanStep;
use crate::plan::trace::Trace;
use crate::plan::validation::UnsatisfiedGoal;
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// A model's states read through its formulas.
pub(super) struct Formulas<'m> {
    model: &'m Model,
    world: World<'m>,
    /// Every object by its name in lower case.
    lower: HashMap<String, &'m str>,
    costs: CostTerms,
    /// The current state's basic atoms.
    state: HashSet<Fact<'m>>,
    /// The state before the current step with its derived atoms, as its effects read it.
    full: HashSet<Fact<'m>>,
}

impl<'m> Formulas<'m> {
    /// The model's initial state; quantifiers stop at the guard's deadline and cancel flag.
    pub(super) fn new(model: &'m Model, guard: &Guard) -> Result<Formulas<'m>, NotStratified> {
        let world = World::new(model)?.bound_by(guard);
        let lower = (world.objects.iter())
            .map(|(n, _)| (n.to_ascii_lowercase(), *n))
            .collect();
        let state = (model.problem.init.iter())
            .filter(|l| !l.negated && !l.is_equality())
            .map(|l| {
                (
                    l.predicate.as_str(),
                    l.args.iter().map(String::as_str).collect(),
                )
            })
            .collect();
        Ok(Formulas {
            model,
            world,
            lower,
            costs: CostTerms::new(model, &object_names(model)),
            state,
            full: HashSet::default(),
        })
    }

    /// The current state closed under the derived predicates, whose derived atoms the trace
    /// records for a model that has some.
    fn closed(&self, record: &mut Record, guard: &Guard) -> Result<HashSet<Fact<'m>>, StopReason> {
        let full = self.world.close(&self.state, guard)?;
        if !self.model.derived.is_empty() {
            record.derived(full.difference(&self.state).map(atom_text));
        }
        Ok(full)
    }
}

impl<'m> Semantics<'m> for Formulas<'m> {
    type Object = &'m str;
    type Bound = (&'m str, &'m str);

    fn costs(&self) -> &CostTerms {
        &self.costs
    }

    fn object(&self, arg: &str) -> Option<&'m str> {
        self.lower.get(&arg.to_ascii_lowercase()).copied()
    }

    fn type_error(&self, o: &'m str, types: &[String]) -> Option<String> {
        let objects = &self.world.objects;
        let ty = objects.iter().find(|(n, _)| *n == o).map_or("", |x| x.1);
        (!self.world.fits(ty, types)).then(|| ty.to_string())
    }

    fn bound(p: &'m Param, o: &'m str) -> (&'m str, &'m str) {
        (p.name.as_str(), o)
    }

    /// The initial state's atoms; the state itself is charged at each step ([`FACT_BYTES`]).
    fn start(&self) -> (Trace, usize) {
        (Trace::start(self.state.iter().map(atom_text)), 0)
    }

    fn unmet(
        &mut self,
        ai: usize,
        step: &PlanStep,
        b: &mut Binding<'m>,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<Option<Unmet>, StopReason> {
        self.full = self.closed(record, guard)?;
        let (model, w, full) = (self.model, &self.world, &self.full);
        let a = &model.actions[ai];
        let list = model.action_pointer(ai, "preconditions");
        let literal_fail = a
            .preconditions
            .iter()
            .position(|l| !w.holds(l, b, full))
            .map(|j| {
                (
                    a.preconditions[j].to_string(),
                    model.literal_pointer(ai, "preconditions", j),
                )
            });
        let formula_fail = || {
            a.precondition_formulas
                .iter()
                .position(|f| !w.eval(f, &mut b.clone(), full))
                .map(|j| {
                    let at = model.adl_pointer(&list, a.preconditions.len(), j);
                    (a.precondition_formulas[j].to_string(), at)
                })
        };
        let failed = literal_fail.or_else(formula_fail);
        if w.halted.get() {
            return Err(halted(guard));
        }
        Ok(failed.map(|(literal, path)| Unmet {
            message: format!(
                "precondition {literal} does not hold in the state before this step (with {})",
                step.args.join(", ")
            ),
            literal,
            path,
        }))
    }

    fn apply(
        &mut self,
        ai: usize,
        b: &mut Binding<'m>,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<(), StopReason> {
        let a = &self.model.actions[ai];
        let w = &self.world;
        let mut changes = (Vec::new(), Vec::new());
        for l in &a.effects {
            w.effect_literal(l, b, &mut changes);
        }
        let held = record.bytes + self.state.len() * FACT_BYTES;
        for e in &a.compound_effects {
            w.effect(e, b, &self.full, &mut changes, held, guard)?;
        }
        if w.halted.get() {
            return Err(halted(guard));
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for d in &changes.0 {
            if self.state.remove(d) && record.keep {
                removed.push(atom_text(d));
            }
        }
        for a in changes.1 {
            if record.keep && !self.state.contains(&a) {
                added.push(atom_text(&a));
            }
            self.state.insert(a);
        }
        record.step(added, removed);
        Ok(())
    }

    fn goals_false(
        &mut self,
        record: &mut Record,
        guard: &mut Guard,
    ) -> Result<Vec<UnsatisfiedGoal>, StopReason> {
        let full = self.closed(record, guard)?;
        let (model, w) = (self.model, &self.world);
        let goal = &model.problem.goal;
        let mut goals = Vec::new();
        for (j, l) in goal.iter().enumerate() {
            if !w.holds(l, &Vec::new(), &full) {
                goals.push(UnsatisfiedGoal {
                    index: j,
                    path: model.pointer("/problem/goal", j),
                    literal: l.to_string(),
                });
            }
        }
        for (j, f) in model.problem.goal_formulas.iter().enumerate() {
            if !w.eval(f, &mut Vec::new(), &full) {
                goals.push(UnsatisfiedGoal {
                    index: goal.len() + j,
                    path: model.adl_pointer("/problem/goal", goal.len(), j),
                    literal: f.to_string(),
                });
            }
        }
        if w.halted.get() {
            return Err(halted(guard));
        }
        Ok(goals)
    }
}

fn atom_text((p, a): &Fact) -> String {
    format!("{p}({})", a.join(", "))
}

/// The limit that halted a quantifier's evaluation, as the guard reads it.
fn halted(guard: &Guard) -> StopReason {
    guard
        .check_now()
        .unwrap_or_else(|| StopReason::TimeLimit("the time limit was reached".to_string()))
}
