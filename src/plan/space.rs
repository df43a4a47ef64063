//! A model's ground state space to explore step by step: the initial state, the ground actions that
//! apply in a state, their successor states, the goal test, and every state's true atoms by name.
//! What the behavioural comparison walks; built from the same compilation and grounding as the
//! planner, so a state reachable by the model's actions is a state of this space.
//!
//! **Derived predicates.** A model with `:derived` rules has its derived atoms in every state this
//! space builds (the initial state, each successor): they are recomputed from the basic atoms by
//! the planner's own evaluator (`axioms.rs`: stratified, negation as failure, each stratum to its
//! least fixpoint), so preconditions, the goal test and the true atoms by name read them like any
//! atom. Every ground rule is kept, also those no action or goal reads, since a comparison reads
//! every derived atom. Without derived predicates nothing of this is built or run.

use super::axioms::AxiomEval;
use super::compile::{compile, Purpose};
use super::ground;
use super::grounded::Grounded;
use super::guard::Guard;
use super::limits::Limits;
use super::task::{NotCompiled, Task, GOAL_ACTION};
use crate::model::{Features, Model};
use rustc_hash::FxHashMap as HashMap;
use std::cell::RefCell;
use std::time::Instant;

/// A state: one bit per state variable (fluent fact) of the space.
pub type State = Box<[u64]>;

/// Why a space was not built: the model is refused (what it uses and where), or a limit stopped it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpaceError {
    Refused(String),
    Stopped(String),
}

impl std::fmt::Display for SpaceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpaceError::Refused(m) | SpaceError::Stopped(m) => f.write_str(m),
        }
    }
}

/// The ground state space of one model's problem.
pub struct Space {
    task: Task,
    g: Grounded,
    words: usize,
    /// Ground actions shown to a user (the hidden goal action left out).
    visible: Vec<u32>,
    /// The hidden goal action's instances (a goal beyond literals), and its fact's state variable.
    goal_ops: Vec<u32>,
    goal_var: Option<u32>,
    /// The ground action `(schema, args)` by name: the schema as the index of the first compiled
    /// action of its name.
    by_name: HashMap<(u32, Box<[u32]>), u32>,
    /// Per ground action, the next variant of the same action and arguments (`NONE`: the last):
    /// an action whose precondition is a disjunction is compiled into one action per disjunct,
    /// and is one action here, applying when a variant does. `None` when no action has variants.
    variants: Option<Vec<u32>>,
    /// Facts true in every state: the static facts of the initial state.
    static_facts: Vec<u32>,
    /// The evaluator of the derived predicates' rules (`None` without them); its scratch space
    /// changes while a state is closed, the space itself does not.
    axioms: Option<RefCell<AxiomEval>>,
}

/// The limits a state's derived atoms are computed under: none. One evaluation is bounded by the
/// number of ground rules; the exploration that asks for states checks its own time limit.
static NO_LIMITS: Limits = Limits {
    timeout: None,
    max_memory_bytes: None,
    cancel: None,
};

const NONE: u32 = u32::MAX;

#[inline]
fn holds(s: &[u64], v: u32) -> bool {
    s[(v / 64) as usize] >> (v % 64) & 1 == 1
}

#[inline]
fn set(s: &mut [u64], v: u32, on: bool) {
    let (w, b) = ((v / 64) as usize, v % 64);
    if on {
        s[w] |= 1 << b;
    } else {
        s[w] &= !(1 << b);
    }
}

impl Space {
    /// Compiles and grounds `model` exactly as written, under `limits`; with derived predicates,
    /// every state it builds holds its derived atoms.
    pub fn new(model: &Model, limits: &Limits) -> Result<Space, SpaceError> {
        let mut guard = Guard::new(limits, Instant::now());
        let features = Features::of(model);
        let task = compile(model, &features, Purpose::Validation, &guard).map_err(|e| match e {
            NotCompiled::Refused(m) => SpaceError::Refused(m),
            NotCompiled::Stopped(s) => SpaceError::Stopped(s.into_outcome().message()),
        })?;
        let g = ground::ground_every_rule(&task, &mut guard)
            .map_err(|s| SpaceError::Stopped(s.into_outcome().message()))?;
        let words = g.var_fact.len().div_ceil(64).max(1);
        let mut visible = Vec::new();
        let mut goal_ops = Vec::new();
        let mut by_name = HashMap::default();
        let mut first: HashMap<&str, u32> = HashMap::default();
        let schema: Vec<u32> = (0..task.actions.len() as u32)
            .map(|a| *first.entry(&task.actions[a as usize].name).or_insert(a))
            .collect();
        let mut variants = vec![NONE; g.ops.len()];
        let mut last: HashMap<u32, u32> = HashMap::default();
        for (i, op) in g.ops.iter().enumerate() {
            let (a, args) = &g.bindings[op.binding as usize];
            let i = i as u32;
            if task.actions[*a as usize].aux {
                goal_ops.push(i);
                continue;
            }
            match by_name.entry((schema[*a as usize], args.clone())) {
                std::collections::hash_map::Entry::Occupied(head) => {
                    let tail = last.entry(*head.get()).or_insert(*head.get());
                    variants[*tail as usize] = i;
                    *tail = i;
                }
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(i);
                    visible.push(i);
                }
            }
        }
        let variants = (!last.is_empty()).then_some(variants);
        let goal_var = task
            .pred_index
            .get(GOAL_ACTION)
            .and_then(|&p| g.fact_ids.get(&[p][..]))
            .and_then(|&f| g.var_fact.iter().position(|&x| x == f))
            .map(|v| v as u32);
        let static_facts = (0..g.facts.len() as u32)
            .filter(|&f| !task.fluent[g.facts[f as usize][0] as usize])
            .collect();
        let axioms = (!g.axioms.is_empty())
            .then(|| RefCell::new(AxiomEval::new(g.var_fact.len(), &g.axioms, &g.derived_var)));
        Ok(Space {
            task,
            g,
            words,
            visible,
            goal_ops,
            goal_var,
            by_name,
            variants,
            static_facts,
            axioms,
        })
    }

    pub fn initial(&self) -> State {
        let mut s = vec![0u64; self.words].into_boxed_slice();
        for &v in &self.g.init {
            set(&mut s, v, true);
        }
        self.derive(&mut s);
        s
    }

    /// Recomputes the derived atoms of `s` from its basic ones (nothing without derived
    /// predicates).
    #[inline]
    fn derive(&self, s: &mut [u64]) {
        if let Some(ax) = &self.axioms {
            let mut guard = Guard::new(&NO_LIMITS, Instant::now());
            // Without limits the evaluation is never stopped.
            let _ = ax.borrow_mut().close(s, &mut guard);
        }
    }

    /// Whether ground action `op` applies in `s` (one of its variants does).
    pub fn applies(&self, s: &[u64], op: u32) -> bool {
        self.variant_applies(s, op) || self.other_variant(s, op).is_some()
    }

    /// Whether the compiled ground action `op` itself applies in `s`.
    #[inline]
    fn variant_applies(&self, s: &[u64], op: u32) -> bool {
        let o = &self.g.ops[op as usize];
        o.pre.iter().all(|&v| holds(s, v)) && !o.neg.iter().any(|&v| holds(s, v))
    }

    /// The first variant after `op` of the same action and arguments that applies in `s`.
    fn other_variant(&self, s: &[u64], op: u32) -> Option<u32> {
        let next = self.variants.as_ref()?;
        let mut v = next[op as usize];
        while v != NONE {
            if self.variant_applies(s, v) {
                return Some(v);
            }
            v = next[v as usize];
        }
        None
    }

    /// The ground actions that apply in `s`, in a fixed order.
    pub fn applicable(&self, s: &[u64], out: &mut Vec<u32>) {
        out.clear();
        out.extend(
            self.visible
                .iter()
                .copied()
                .filter(|&op| self.applies(s, op)),
        );
    }

    /// The state after `op` in `s` (conditional effects read in `s`; an atom both added and
    /// deleted is added), its derived atoms recomputed.
    pub fn apply(&self, s: &[u64], op: u32) -> State {
        // A variant's effects are folded by its own precondition: the one that applies is taken.
        let op = match &self.variants {
            Some(_) if !self.variant_applies(s, op) => self.other_variant(s, op).unwrap_or(op),
            _ => op,
        };
        let o = &self.g.ops[op as usize];
        let mut n: State = s.into();
        let fires: Vec<_> = o
            .cond
            .iter()
            .filter(|c| c.pre.iter().all(|&v| holds(s, v)) && !c.neg.iter().any(|&v| holds(s, v)))
            .collect();
        for &v in o.del.iter().chain(fires.iter().flat_map(|c| c.del.iter())) {
            set(&mut n, v, false);
        }
        for &v in o.add.iter().chain(fires.iter().flat_map(|c| c.add.iter())) {
            set(&mut n, v, true);
        }
        self.derive(&mut n);
        n
    }

    /// Whether the goal holds in `s`.
    pub fn goal_holds(&self, s: &[u64]) -> bool {
        if !self.g.unsolvable.is_empty() {
            return false;
        }
        let lits = self
            .g
            .goal_pos
            .iter()
            .filter(|&&v| Some(v) != self.goal_var)
            .all(|&v| holds(s, v))
            && !self.g.goal_neg.iter().any(|&v| holds(s, v));
        lits && (self.goal_var.is_none() || self.goal_ops.iter().any(|&op| self.applies(s, op)))
    }

    /// The ground action `action(args)` by name, if it is an action of this space (an instance
    /// the grounding never reaches applies in no reachable state and is not one): its first
    /// variant, which stands for all.
    pub fn find_op(&self, action: &str, args: &[&str]) -> Option<u32> {
        let a = self.task.actions.iter().position(|a| a.name == action)? as u32;
        let args: Option<Box<[u32]>> = args
            .iter()
            .map(|x| self.task.object_index.get(*x).copied())
            .collect();
        self.by_name.get(&(a, args?)).copied()
    }

    /// A ground action's schema name and arguments.
    pub fn op_name(&self, op: u32) -> (&str, Vec<&str>) {
        let (a, args) = &self.g.bindings[self.g.ops[op as usize].binding as usize];
        (
            &self.task.actions[*a as usize].name,
            args.iter()
                .map(|&o| self.task.objects[o as usize].as_str())
                .collect(),
        )
    }

    /// How many ground actions the space has (hidden ones counted): the range of its actions' ids.
    pub fn op_count(&self) -> usize {
        self.g.ops.len()
    }

    /// How many facts the space knows (static and fluent): the range of the fact ids [`Space::for_true_fluents`] and
    /// [`Space::static_facts`] give.
    pub fn facts(&self) -> usize {
        self.g.facts.len()
    }

    /// A fact's predicate and arguments.
    pub fn fact_name(&self, f: u32) -> (&str, Vec<&str>) {
        let k = &self.g.facts[f as usize];
        (
            &self.task.predicates[k[0] as usize],
            k[1..]
                .iter()
                .map(|&o| self.task.objects[o as usize].as_str())
                .collect(),
        )
    }

    /// Calls `f` with every fluent fact true in `s` (the hidden goal fact left out), ascending.
    pub fn for_true_fluents(&self, s: &[u64], mut f: impl FnMut(u32)) {
        for (w, &word) in s.iter().enumerate() {
            let mut x = word;
            while x != 0 {
                let v = (w * 64) as u32 + x.trailing_zeros();
                x &= x - 1;
                if Some(v) != self.goal_var {
                    f(self.g.var_fact[v as usize]);
                }
            }
        }
    }

    /// The facts true in every state: the static facts of the initial state.
    pub fn static_facts(&self) -> &[u32] {
        &self.static_facts
    }

    /// Why the goal can never hold, when grounding already shows it.
    pub fn goal_unreachable(&self) -> Option<String> {
        let why: Vec<String> = self.g.unsolvable.iter().map(ToString::to_string).collect();
        (!why.is_empty()).then(|| why.join("; "))
    }
}

#[cfg(test)]
mod tests;
