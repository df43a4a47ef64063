//! The STRIPS fast path of the simulation: a step's precondition and effects read on the compiled
//! task's action (numbered atoms, equalities between parameters), the state a hash set of atom keys
//! `[pred, args...]` looked up through one scratch buffer (no allocation per precondition).

use super::simulation::{Record, Semantics, Unmet};
use crate::model::{Action, Literal, Model, Param};
use crate::plan::cost_terms::CostTerms;
use crate::plan::guard::Guard;
use crate::plan::outcome::StopReason;
use crate::plan::plan_text::PlanStep;
use crate::plan::task::{Task, Term};
use crate::plan::trace::Trace;
use crate::plan::validation::UnsatisfiedGoal;
use rustc_hash::FxHashSet;

/// A STRIPS model's states on its task.
pub(super) struct GroundTask<'m, 't> {
    model: &'m Model,
    task: &'t Task,
    state: FxHashSet<Vec<u32>>,
    /// The key being looked up.
    buf: Vec<u32>,
}

impl<'m, 't> GroundTask<'m, 't> {
    /// The task's initial state.
    pub(super) fn new(model: &'m Model, task: &'t Task) -> GroundTask<'m, 't> {
        GroundTask {
            model,
            task,
            state: task.init.iter().map(|(p, a)| key(*p, a)).collect(),
            buf: Vec::new(),
        }
    }

    fn text(&self, k: &[u32]) -> String {
        self.task.atom_text(k[0], &k[1..])
    }
}

impl<'m> Semantics<'m> for GroundTask<'m, '_> {
    type Object = u32;
    type Bound = u32;

    fn costs(&self) -> &CostTerms {
        &self.task.costs
    }

    /// An exact match first, then any case.
    fn object(&self, arg: &str) -> Option<u32> {
        let task = self.task;
        task.object_index.get(arg).copied().or_else(|| {
            (0..task.objects.len() as u32)
                .find(|&o| task.objects[o as usize].eq_ignore_ascii_case(arg))
        })
    }

    fn type_error(&self, o: u32, types: &[String]) -> Option<String> {
        let ty = self.task.type_of(o);
        (!self.task.fits(ty, types)).then(|| ty.to_string())
    }

    fn bound(_: &'m Param, o: u32) -> u32 {
        o
    }

    fn start(&self) -> (Trace, usize) {
        let trace = Trace::start(self.state.iter().map(|k| self.text(k)));
        let bytes = trace.initial_bytes();
        (trace, bytes)
    }

    fn unmet(
        &mut self,
        ai: usize,
        step: &PlanStep,
        binding: &mut Vec<u32>,
        _: &mut Record,
        _: &mut Guard,
    ) -> Result<Option<Unmet>, StopReason> {
        let la = &self.task.actions[ai];
        let (state, buf) = (&self.state, &mut self.buf);
        let term = |t: &Term| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        };
        let failed = la
            .eq
            .iter()
            .find(|e| (term(&e.a) == term(&e.b)) == e.negated)
            .map(|e| e.src)
            .or_else(|| {
                la.pre
                    .iter()
                    .find(|a| !state.contains(ground_key(buf, a.pred, &a.args, binding)))
                    .map(|a| a.src)
            })
            .or_else(|| {
                la.neg
                    .iter()
                    .find(|a| state.contains(ground_key(buf, a.pred, &a.args, binding)))
                    .map(|a| a.src)
            });
        Ok(failed.map(|src| {
            let model = self.model;
            let action = &model.actions[ai];
            let lit = &action.preconditions[src];
            let ground = ground_text(lit, action, &step.args);
            Unmet {
                message: format!(
                    "precondition {ground} (written {lit}) does not hold in the state before this \
                     step"
                ),
                literal: ground,
                path: model.literal_pointer(ai, "preconditions", src),
            }
        }))
    }

    fn apply(
        &mut self,
        ai: usize,
        binding: &mut Vec<u32>,
        record: &mut Record,
        _: &mut Guard,
    ) -> Result<(), StopReason> {
        let la = &self.task.actions[ai];
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for d in &la.del {
            let k = ground_key(&mut self.buf, d.pred, &d.args, binding);
            if self.state.remove(k) && record.keep {
                removed.push(self.task.atom_text(k[0], &k[1..]));
            }
        }
        for a in &la.add {
            let k = ground_key(&mut self.buf, a.pred, &a.args, binding);
            if !self.state.contains(k) {
                if record.keep {
                    added.push(self.task.atom_text(k[0], &k[1..]));
                }
                self.state.insert(k.to_vec());
            }
        }
        record.step(added, removed);
        Ok(())
    }

    fn goals_false(
        &mut self,
        _: &mut Record,
        _: &mut Guard,
    ) -> Result<Vec<UnsatisfiedGoal>, StopReason> {
        let (model, task) = (self.model, self.task);
        let unsatisfied = |i: usize| UnsatisfiedGoal {
            index: i,
            path: model.pointer("/problem/goal", i),
            literal: model.problem.goal[i].to_string(),
        };
        let mut goals: Vec<UnsatisfiedGoal> = task
            .goal
            .iter()
            .filter(|g| self.state.contains(key(g.pred, &g.args).as_slice()) == g.negated)
            .map(|g| unsatisfied(g.src))
            .chain(task.false_goals.iter().map(|&i| unsatisfied(i)))
            .collect();
        goals.sort_by_key(|g| g.index);
        Ok(goals)
    }
}

/// The state key `[pred, args...]` of a ground atom.
fn key(pred: u32, args: &[u32]) -> Vec<u32> {
    let mut k = Vec::with_capacity(args.len() + 1);
    k.push(pred);
    k.extend_from_slice(args);
    k
}

/// The state key of `pred(args)` under `binding`, written into `buf`.
fn ground_key<'b>(buf: &'b mut Vec<u32>, pred: u32, args: &[Term], binding: &[u32]) -> &'b [u32] {
    buf.clear();
    buf.push(pred);
    buf.extend(args.iter().map(|t| match *t {
        Term::Param(i) => binding[i],
        Term::Obj(o) => o,
    }));
    buf
}

/// The literal with parameters replaced by the step's arguments, e.g. `at(ball1, rooma)`.
fn ground_text(lit: &Literal, action: &Action, args: &[String]) -> String {
    let mut l = lit.clone();
    for a in &mut l.args {
        if let Some(i) = action.params.iter().position(|p| &p.name == a) {
            *a = args[i].clone();
        }
    }
    l.to_string()
}
