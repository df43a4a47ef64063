//! The ground task the search, the heuristics and the analysis read: reachable facts, ground
//! actions over state variables ([`GroundOp`], [`GroundCond`]) and the ground rules of derived
//! predicates ([`GroundAxiom`]).

use super::construct::Hidden;
use std::collections::HashMap;

/// One ground action of the search task, over state variables (indices of fluent facts).
#[derive(Clone, Debug)]
pub(crate) struct GroundOp {
    /// Index into `Grounded::bindings`.
    pub binding: u32,
    pub pre: Vec<u32>,
    pub neg: Vec<u32>,
    pub add: Vec<u32>,
    pub del: Vec<u32>,
    /// Conditional effects (empty for STRIPS).
    pub cond: Vec<GroundCond>,
}

/// A ground rule of a derived predicate: `head` holds when every `pre` holds and no `neg` does
/// (state variables; static conditions folded away). `layer` is its stratum.
#[derive(Clone, Debug)]
pub(crate) struct GroundAxiom {
    pub head: u32,
    pub pre: Vec<u32>,
    pub neg: Vec<u32>,
    pub layer: u32,
}

/// A ground conditional effect: fires when `pre` hold and no `neg` holds in the state before the step.
#[derive(Clone, Debug)]
pub(crate) struct GroundCond {
    pub pre: Vec<u32>,
    pub neg: Vec<u32>,
    pub add: Vec<u32>,
    pub del: Vec<u32>,
}

#[derive(Debug, Default)]
pub(crate) struct Grounded {
    /// Every relaxed-reachable fact as `[pred, args...]`.
    pub facts: Vec<Box<[u32]>>,
    pub fact_ids: HashMap<Box<[u32]>, u32>,
    /// Every relaxed-reachable ground action: (action index, arguments).
    pub bindings: Vec<(u32, Box<[u32]>)>,
    /// Reachable ground instances per action schema.
    pub instances: Vec<usize>,
    /// Per action schema, the bindings whose preconditions were reached but whose cost term has
    /// no value (so the instance does not exist: `cost_terms.rs`).
    pub undefined_cost: Vec<usize>,
    /// Search task: fluent facts become state variables.
    pub var_fact: Vec<u32>,
    pub ops: Vec<GroundOp>,
    pub init: Vec<u32>,
    pub goal_pos: Vec<u32>,
    pub goal_neg: Vec<u32>,
    /// Whether some ground action has a conditional effect.
    pub has_cond: bool,
    /// The ground rules of the derived predicates (empty without them).
    pub axioms: Vec<GroundAxiom>,
    /// Per state variable, whether it is a derived atom (empty without derived predicates).
    pub derived_var: Vec<bool>,
    /// Why the goal is unreachable already in the relaxation (or statically false); empty when
    /// it is not.
    pub unsolvable: Vec<UnreachableGoal>,
}

/// A goal the grounding proves cannot hold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum UnreachableGoal {
    /// A goal atom (as text) that no action reaches even when delete effects are ignored.
    Atom(String),
    /// The goal as a whole: the fact of its hidden goal action (a goal beyond literals).
    Formula,
    /// A negated goal atom (as text) of the initial state that no action deletes.
    NeverFalse(String),
    /// Goal entry `i`, an equality that is false.
    FalseEquality(usize),
}

impl std::fmt::Display for UnreachableGoal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            UnreachableGoal::Atom(text) => write!(
                f,
                "goal {text} is not reachable even when delete effects are ignored"
            ),
            UnreachableGoal::Formula => write!(
                f,
                "{} is not reachable even when delete effects are ignored",
                Hidden::Goal
            ),
            UnreachableGoal::NeverFalse(text) => write!(
                f,
                "goal not {text} can never hold: {text} is in the initial state and no action deletes it"
            ),
            UnreachableGoal::FalseEquality(i) => {
                write!(f, "goal entry {i} is an equality that is false")
            }
        }
    }
}
