//! The lifted task: the model with names resolved to indices (objects, predicates, parameters), the
//! shared input of grounding, search, validation and analysis.

use super::compile_error::CompileError;
use super::construct::{Construct, Hidden, RuleActions};
use super::cost_terms::CostTerms;
use super::guard::Guard;
use super::outcome::StopReason;
use crate::model::{TypeTable, OBJECT};
use rustc_hash::FxHashMap as HashMap;

/// The name of the auxiliary goal action (never shown in a plan).
pub(crate) const GOAL_ACTION: &str = "__goal";

/// A normalised literal over terms.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum NLit {
    Atom {
        pred: u32,
        args: Vec<Term>,
        negated: bool,
    },
    Eq {
        a: Term,
        b: Term,
        negated: bool,
    },
}

pub(crate) type Conj = Vec<NLit>;

/// An argument of a lifted atom: a parameter of the action, or a fixed object (a constant).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Term {
    Param(usize),
    Obj(u32),
}

/// A lifted atom `pred(args)`; `src` is the literal's index in the action's source list.
#[derive(Clone, Debug)]
pub(crate) struct Atom {
    pub pred: u32,
    pub args: Vec<Term>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Equality {
    pub a: Term,
    pub b: Term,
    pub negated: bool,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct LAction {
    pub name: String,
    /// For each parameter, the objects its type admits (sorted).
    pub candidates: Vec<Vec<u32>>,
    pub pre: Vec<Atom>,
    pub neg: Vec<Atom>,
    pub eq: Vec<Equality>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
    /// Conditional effects (`when`), each read in the state before the step. Empty for STRIPS.
    pub cond: Vec<LCond>,
    /// The auxiliary goal action of a goal beyond literals: applied last, never shown in a plan.
    pub aux: bool,
    /// The model action it was compiled from (its index; `usize::MAX` for the hidden goal action
    /// and a derived predicate's rule): what [`Task::costs`] knows it by.
    pub source: usize,
}

impl LAction {
    /// An action named `name` over these parameter candidates, with no condition or effect yet.
    pub fn new(name: String, candidates: Vec<Vec<u32>>, aux: bool, source: usize) -> LAction {
        LAction {
            name,
            candidates,
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
            cond: Vec::new(),
            aux,
            source,
        }
    }
}

/// A lifted conditional effect: when the conjunction `when` holds, `add` and `del` apply.
#[derive(Clone, Debug)]
pub(crate) struct LCond {
    /// The condition as normalised (to compare conditions); split into `pre`, `neg`, `eq`.
    pub when: Conj,
    pub pre: Vec<Atom>,
    pub neg: Vec<Atom>,
    pub eq: Vec<Equality>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
}

impl LCond {
    pub fn new(when: Conj) -> LCond {
        let mut c = LCond {
            when: Vec::new(),
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
        };
        split(&when, &mut c.pre, &mut c.neg, &mut c.eq);
        c.when = when;
        c
    }
}

/// A ground goal literal; `src` is its index in `problem.goal`.
#[derive(Clone, Debug)]
pub(crate) struct GoalLit {
    pub negated: bool,
    pub pred: u32,
    pub args: Vec<u32>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Task {
    pub objects: Vec<String>,
    pub object_types: Vec<String>,
    pub object_index: HashMap<String, u32>,
    pub types: TypeTable,
    /// Per type name, the objects of that type or a subtype, ascending (`OBJECT` is not kept: it
    /// admits every object).
    pub(super) by_type: HashMap<String, Vec<u32>>,
    pub predicates: Vec<String>,
    pub pred_index: HashMap<String, u32>,
    pub actions: Vec<LAction>,
    /// Ground positive init atoms as (pred, args); negative and equality init literals are dropped
    /// (closed world).
    pub init: Vec<(u32, Vec<u32>)>,
    pub goal: Vec<GoalLit>,
    /// Ground equality goals that are false (`a == b` with distinct objects, or `a != a`): source indices.
    pub false_goals: Vec<usize>,
    /// Predicates that appear in some action effect (added or deleted), and derived predicates.
    pub fluent: Vec<bool>,
    /// The derived predicates' rules (`axioms.rs`): each a lifted rule whose only add is its head;
    /// its candidates are the head's parameters, then the body's free variables. Empty without
    /// `:derived`.
    pub axioms: Vec<LAction>,
    /// Per rule in `axioms`, its stratum (0 = lowest).
    pub axiom_layer: Vec<u32>,
    /// Per predicate, whether it is derived (shorter than `predicates` when the last are not).
    pub derived: Vec<bool>,
    /// Whether the model goes beyond STRIPS (formulas, conditional effects, derived predicates):
    /// then the search's relaxation sees negative literals as facts (`complement.rs`).
    pub beyond_strips: bool,
    /// The actions' costs: an instance whose cost term has no value does not exist (`cost_terms.rs`).
    pub costs: CostTerms,
    /// The actions that are derived rules (the analysis's relaxed model), named by their rule.
    pub rule_actions: RuleActions,
}

/// Why a task was not compiled: the model is refused (the message names where), or a limit (time,
/// memory, cancel) stopped the compilation.
#[derive(Debug)]
pub(crate) enum NotCompiled {
    Refused(String),
    Stopped(StopReason),
}

impl NotCompiled {
    /// A refusal said as the built-in planner says it, unless a limit is reached: a compilation
    /// the guard interrupted fails with some error, and the limit is what stopped it.
    pub(super) fn of(e: CompileError, guard: &Guard) -> NotCompiled {
        NotCompiled::said(guard, || e.to_string())
    }
    /// A refusal said by `say` (for the reader that shows it), unless a limit is reached.
    pub(super) fn said(guard: &Guard, say: impl FnOnce() -> String) -> NotCompiled {
        match guard.stopped() {
            Some(stop) => NotCompiled::Stopped(stop),
            None => NotCompiled::Refused(say()),
        }
    }
    /// The refusal, or the limit's message.
    pub(crate) fn message(&self) -> String {
        match self {
            NotCompiled::Refused(e) => e.clone(),
            NotCompiled::Stopped(stop) => stop.message(),
        }
    }
}

impl Task {
    /// How messages name action `a` of this task: the goal, a derived predicate's rule, or the
    /// model's action.
    pub(crate) fn construct(&self, a: &LAction) -> Construct {
        if a.aux {
            return Construct::Hidden(Hidden::Goal);
        }
        match self.rule_actions.hidden(a.source) {
            Some(h) => Construct::Hidden(h),
            None => Construct::Action {
                index: a.source,
                name: a.name.clone(),
            },
        }
    }

    pub fn pred(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.pred_index.get(name) {
            return i;
        }
        let i = self.predicates.len() as u32;
        self.predicates.push(name.to_string());
        self.pred_index.insert(name.to_string(), i);
        i
    }

    /// Whether predicate `p` is derived (defined by rules, not changed by actions).
    pub fn is_derived(&self, p: u32) -> bool {
        self.derived.get(p as usize).copied().unwrap_or(false)
    }

    /// Whether an object of type `ty` fits a parameter typed `types` (empty = untyped = OBJECT).
    pub fn fits(&self, ty: &str, types: &[String]) -> bool {
        types.is_empty() || types.iter().any(|t| self.types.is_subtype(ty, t))
    }

    /// The objects a parameter typed `types` admits (empty = untyped = OBJECT), ascending: those
    /// that [`Task::fits`] admits, read from the per-type lists.
    pub fn objects_fitting(&self, types: &[String]) -> Vec<u32> {
        if types.is_empty() || types.iter().any(|t| t == OBJECT) {
            return (0..self.objects.len() as u32).collect();
        }
        let mut out: Vec<u32> = Vec::new();
        for t in types {
            out.extend(self.by_type.get(t).into_iter().flatten().copied());
        }
        if types.len() > 1 {
            out.sort_unstable();
            out.dedup();
        }
        out
    }

    /// The type name of an object, for messages.
    pub fn type_of(&self, o: u32) -> &str {
        self.object_types
            .get(o as usize)
            .map(String::as_str)
            .unwrap_or(OBJECT)
    }

    /// `pred(a, b)` text of a ground atom.
    pub fn atom_text(&self, pred: u32, args: &[u32]) -> String {
        let names: Vec<&str> = args
            .iter()
            .map(|&o| self.objects[o as usize].as_str())
            .collect();
        format!("{}({})", self.predicates[pred as usize], names.join(", "))
    }
}

/// `Err` (with the limit) when a limit of the guard is reached: what stops a long compilation
/// (`NotCompiled::of` then reports the limit).
pub(crate) fn stopped(guard: &Guard) -> Result<(), StopReason> {
    match guard.check_now() {
        Some(stop) => Err(stop),
        None => Ok(()),
    }
}

/// Substitutes a binding into lifted terms.
pub(crate) fn bind(args: &[Term], binding: &[u32]) -> Vec<u32> {
    args.iter()
        .map(|t| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        })
        .collect()
}

/// Splits a conjunction into the lifted action's (or condition's) lists.
pub(crate) fn split(c: &Conj, pre: &mut Vec<Atom>, neg: &mut Vec<Atom>, eq: &mut Vec<Equality>) {
    for l in c {
        match l {
            NLit::Atom {
                pred,
                args,
                negated,
            } => {
                let atom = Atom {
                    pred: *pred,
                    args: args.clone(),
                    src: usize::MAX,
                };
                if *negated {
                    neg.push(atom);
                } else {
                    pre.push(atom);
                }
            }
            NLit::Eq { a, b, negated } => eq.push(Equality {
                a: *a,
                b: *b,
                negated: *negated,
                src: usize::MAX,
            }),
        }
    }
}
