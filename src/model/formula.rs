//! What the model holds beyond STRIPS: formulas (`and`, `or`, `not`, `imply`, `exists`, `forall`),
//! effects with `forall` and `when`, derived predicates, action costs and numeric initial facts.
//!
//! Each part lives where it belongs: an action holds its formula preconditions, compound effects
//! and cost beside its plain literals (`Action::preconditions` and `effects` stay the cheap STRIPS
//! views), the problem its goal formulas, numeric facts and metric, the model its functions and
//! derived predicates. Code that does not understand these forms can ask
//! `model::Features` what it would miss.
//! This module knows nothing of JSON or PDDL text: `formula_syntax` reads the strings,
//! `Display` writes them back in canonical form.

use super::{Literal, Param};
use std::fmt;

/// A condition: preconditions, goals, `when` conditions and derived-predicate bodies.
/// Canonical form (what the parsers build): `Not` never wraps a literal (the literal is negated
/// instead) nor another `Not`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Formula {
    Lit(Literal),
    And(Vec<Formula>),
    Or(Vec<Formula>),
    Not(Box<Formula>),
    Imply(Box<Formula>, Box<Formula>),
    Exists(Vec<Param>, Box<Formula>),
    Forall(Vec<Param>, Box<Formula>),
}

/// An effect that is not a plain literal: `forall(x: T): e`, `when(c): e`, or `and(e, ...)` inside them.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Effect {
    Lit(Literal),
    And(Vec<Effect>),
    Forall(Vec<Param>, Box<Effect>),
    When(Formula, Box<Effect>),
}

/// An action's cost: `(increase (total-cost) N)` or `(increase (total-cost) (f args))`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Cost {
    Number(u64),
    /// A static numeric function applied to parameters or constants, e.g. `road_length(from, to)`.
    Term {
        function: String,
        args: Vec<String>,
    },
}

/// `road_length(from: LOCATION, to: LOCATION)`: a numeric function (`total-cost` is implicit).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FunctionDecl {
    pub name: String,
    pub params: Vec<Param>,
}

/// `(:derived (above ?x ?y) FORMULA)`: the predicate (declared among the predicates as well) holds
/// exactly when one of its rules' formulas does.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Derived {
    pub name: String,
    pub params: Vec<Param>,
    pub formula: Formula,
}

/// `road_length(a, b) = 7` in the initial state (`(= (road-length a b) 7)` in PDDL).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct NumericFact {
    pub function: String,
    pub args: Vec<String>,
    pub value: u64,
}

impl super::Action {
    /// Whether the action has nothing beyond STRIPS: no formula, no compound effect, no cost.
    pub fn is_strips(&self) -> bool {
        self.precondition_formulas.is_empty()
            && self.compound_effects.is_empty()
            && self.cost.is_none()
    }
    /// Calls `param` with every quantified variable and `lit` with every literal of the formulas
    /// and compound effects (not the plain literals), mutably.
    fn visit_formulas_mut(
        &mut self,
        param: &mut dyn FnMut(&mut Param),
        lit: &mut dyn FnMut(&mut Literal),
    ) {
        for x in &mut self.precondition_formulas {
            x.visit_mut(param, lit);
        }
        for e in &mut self.compound_effects {
            e.visit_mut(param, lit);
        }
    }
}

impl super::Model {
    /// Calls `f` with every parameter list beyond STRIPS: quantified variables, derived heads,
    /// functions.
    pub fn formula_params_mut(&mut self, f: &mut dyn FnMut(&mut Param)) {
        for x in &mut self.functions {
            x.params.iter_mut().for_each(&mut *f);
        }
        for d in &mut self.derived {
            d.params.iter_mut().for_each(&mut *f);
            d.formula.visit_mut(f, &mut |_| {});
        }
        for a in &mut self.actions {
            a.visit_formulas_mut(f, &mut |_| {});
        }
        self.problem
            .goal_formulas
            .iter_mut()
            .for_each(|x| x.visit_mut(f, &mut |_| {}));
    }
    /// Calls `f` with every argument list beyond STRIPS: literals of formulas, effects, derived
    /// bodies and goals, cost terms and numeric facts. `actions` says whether those of actions and
    /// derived bodies (domain side) are included; the goal's and the numeric facts' always are.
    pub fn formula_args_mut(&mut self, actions: bool, f: &mut dyn FnMut(&mut Vec<String>)) {
        {
            let mut lit = |l: &mut Literal| f(&mut l.args);
            if actions {
                for d in &mut self.derived {
                    d.formula.visit_mut(&mut |_| {}, &mut lit);
                }
                for a in &mut self.actions {
                    a.visit_formulas_mut(&mut |_| {}, &mut lit);
                }
            }
            self.problem
                .goal_formulas
                .iter_mut()
                .for_each(|x| x.visit_mut(&mut |_| {}, &mut lit));
        }
        if actions {
            for a in &mut self.actions {
                if let Some(Cost::Term { args, .. }) = &mut a.cost {
                    f(args);
                }
            }
        }
        for n in &mut self.problem.numeric_init {
            f(&mut n.args);
        }
    }
    /// Calls `f` with every literal beyond STRIPS (formulas, compound effects, derived bodies and
    /// goal formulas) of the domain side (`actions`: actions and derived bodies) and the goal.
    pub fn formula_literals_mut(&mut self, actions: bool, f: &mut dyn FnMut(&mut Literal)) {
        if actions {
            for d in &mut self.derived {
                d.formula.visit_mut(&mut |_| {}, f);
            }
            for a in &mut self.actions {
                a.visit_formulas_mut(&mut |_| {}, f);
            }
        }
        for x in &mut self.problem.goal_formulas {
            x.visit_mut(&mut |_| {}, f);
        }
    }
}

impl Formula {
    /// Negation in canonical form: a literal flips, `not(not(f))` is `f`.
    pub fn negate(self) -> Formula {
        match self {
            Formula::Lit(l) => Formula::Lit(Literal {
                negated: !l.negated,
                ..l
            }),
            Formula::Not(f) => *f,
            f => Formula::Not(Box::new(f)),
        }
    }
    /// Calls `visit` with every literal and the variables quantified around it (innermost last).
    pub fn walk<'f>(
        &'f self,
        bound: &mut Vec<&'f Param>,
        visit: &mut dyn FnMut(&'f Literal, &[&'f Param]),
    ) {
        match self {
            Formula::Lit(l) => visit(l, bound),
            Formula::And(v) | Formula::Or(v) => v.iter().for_each(|f| f.walk(bound, visit)),
            Formula::Not(f) => f.walk(bound, visit),
            Formula::Imply(a, b) => {
                a.walk(bound, visit);
                b.walk(bound, visit);
            }
            Formula::Exists(ps, f) | Formula::Forall(ps, f) => {
                let n = bound.len();
                bound.extend(ps.iter());
                f.walk(bound, visit);
                bound.truncate(n);
            }
        }
    }
}

impl Formula {
    /// Calls `param` with every quantified variable and `lit` with every literal, mutably.
    pub fn visit_mut(
        &mut self,
        param: &mut dyn FnMut(&mut Param),
        lit: &mut dyn FnMut(&mut Literal),
    ) {
        match self {
            Formula::Lit(l) => lit(l),
            Formula::And(v) | Formula::Or(v) => v.iter_mut().for_each(|f| f.visit_mut(param, lit)),
            Formula::Not(f) => f.visit_mut(param, lit),
            Formula::Imply(a, b) => {
                a.visit_mut(param, lit);
                b.visit_mut(param, lit);
            }
            Formula::Exists(ps, f) | Formula::Forall(ps, f) => {
                ps.iter_mut().for_each(&mut *param);
                f.visit_mut(param, lit);
            }
        }
    }
}

impl Effect {
    /// Calls `param` with every quantified variable and `lit` with every literal (effects and
    /// `when` conditions), mutably.
    pub fn visit_mut(
        &mut self,
        param: &mut dyn FnMut(&mut Param),
        lit: &mut dyn FnMut(&mut Literal),
    ) {
        match self {
            Effect::Lit(l) => lit(l),
            Effect::And(v) => v.iter_mut().for_each(|e| e.visit_mut(param, lit)),
            Effect::Forall(ps, e) => {
                ps.iter_mut().for_each(&mut *param);
                e.visit_mut(param, lit);
            }
            Effect::When(c, e) => {
                c.visit_mut(param, lit);
                e.visit_mut(param, lit);
            }
        }
    }

    /// Calls `visit` with every effect literal (`true`) and every `when` condition literal
    /// (`false`), with the variables quantified around it.
    pub fn walk<'f>(
        &'f self,
        bound: &mut Vec<&'f Param>,
        visit: &mut dyn FnMut(&'f Literal, bool, &[&'f Param]),
    ) {
        match self {
            Effect::Lit(l) => visit(l, true, bound),
            Effect::And(v) => v.iter().for_each(|e| e.walk(bound, visit)),
            Effect::Forall(ps, e) => {
                let n = bound.len();
                bound.extend(ps.iter());
                e.walk(bound, visit);
                bound.truncate(n);
            }
            Effect::When(c, e) => {
                c.walk(bound, &mut |l, b| visit(l, false, b));
                e.walk(bound, visit);
            }
        }
    }
}

// ---- canonical text forms ----

fn list<T: fmt::Display>(f: &mut fmt::Formatter<'_>, head: &str, items: &[T]) -> fmt::Result {
    write!(f, "{head}(")?;
    for (i, x) in items.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{x}")?;
    }
    f.write_str(")")
}

fn quantifier(f: &mut fmt::Formatter<'_>, head: &str, ps: &[Param]) -> fmt::Result {
    list(f, head, ps)?;
    f.write_str(": ")
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Formula::Lit(l) => write!(f, "{l}"),
            Formula::And(v) => list(f, "and", v),
            Formula::Or(v) => list(f, "or", v),
            Formula::Not(x) => write!(f, "not({x})"),
            Formula::Imply(a, b) => write!(f, "imply({a}, {b})"),
            Formula::Exists(ps, x) => {
                quantifier(f, "exists", ps)?;
                write!(f, "{x}")
            }
            Formula::Forall(ps, x) => {
                quantifier(f, "forall", ps)?;
                write!(f, "{x}")
            }
        }
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Effect::Lit(l) => write!(f, "{l}"),
            Effect::And(v) => list(f, "and", v),
            Effect::Forall(ps, e) => {
                quantifier(f, "forall", ps)?;
                write!(f, "{e}")
            }
            Effect::When(c, e) => write!(f, "when({c}): {e}"),
        }
    }
}

impl fmt::Display for Cost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cost::Number(n) => write!(f, "{n}"),
            Cost::Term { function, args } => write!(f, "{function}({})", args.join(", ")),
        }
    }
}

impl fmt::Display for FunctionDecl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        list(f, &self.name, &self.params)
    }
}

impl fmt::Display for NumericFact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}({}) = {}",
            self.function,
            self.args.join(", "),
            self.value
        )
    }
}

impl Derived {
    /// The head, e.g. `above(x: BLOCK, y: BLOCK)`.
    pub fn signature(&self) -> String {
        FunctionDecl {
            name: self.name.clone(),
            params: self.params.clone(),
        }
        .to_string()
    }
}
