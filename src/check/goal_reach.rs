//! `unreachable-goal-predicate` inside goal formulas: a goal entry that is a formula is reported
//! when it cannot hold without a literal that never holds — a predicate no effect adds (plain,
//! `forall`/`when`, or a derived rule) and that the initial state does not give it, or the negation
//! of one no effect deletes that the initial state gives.
//!
//! The rule is conservative, so that it never reports a goal that can hold:
//! - A literal is *impossible* only when it is false in every state whatever its quantified
//!   variables are bound to: a positive literal whose predicate nothing adds and no initial fact
//!   matches (its constants compared, its variables matching anything); a negative literal over
//!   constants only whose predicate nothing deletes and whose atom is in the initial state; an
//!   equality of two different constants (an inequality of one constant with itself). A literal
//!   over an undeclared predicate is left to missing-predicate.
//! - `and` is impossible when one part is; `or` only when every part is (an `or` with a part that
//!   can hold is fine); `not`, `imply` push the negation inwards (`imply(a, b)` is `or(not a, b)`).
//! - A quantifier is impossible when its body is, unless a quantified type has no object (then
//!   `forall` holds vacuously and an empty `exists` is not a predicate's fault): never reported.
//! - Correlations between literals are ignored (`and(p(x), not p(x))` is not found): this only
//!   misses findings, it never adds one.

use super::index::Index;
use super::messages;
use crate::diagnostic::Diagnostic;
use crate::model::formula::Formula;
use crate::model::{Literal, Model, Param};

struct Reach<'a, 'm> {
    model: &'m Model,
    ix: &'a Index<'m>,
    /// The quantified variables in scope.
    scope: Vec<&'m Param>,
    /// The impossible literals the formula cannot do without: (predicate, negated).
    culprits: Vec<(String, bool)>,
}

impl<'m> Reach<'_, 'm> {
    /// Whether the literal, with its negation flipped when `!positive`, can never hold.
    fn literal_impossible(&self, l: &Literal, positive: bool) -> bool {
        let negated = l.negated == positive;
        let is_var = |a: &String| self.scope.iter().any(|p| &p.name == a);
        let ground = !l.args.iter().any(is_var);
        if l.is_equality() {
            return ground && l.args.len() == 2 && (l.args[0] == l.args[1]) == negated;
        }
        if !self.ix.predicates.contains_key(l.predicate.as_str()) {
            return false;
        }
        let usage = self.ix.usage.get(l.predicate.as_str());
        if negated {
            let deleted = usage.is_some_and(|u| u.in_del_effect);
            ground && !deleted && self.ix.in_init(l)
        } else {
            let added = usage.is_some_and(|u| u.in_add_effect);
            !added && !self.matches_init(l, &is_var)
        }
    }

    /// Whether some initial fact of the literal's predicate matches it (variables match anything).
    fn matches_init(&self, l: &Literal, is_var: &dyn Fn(&String) -> bool) -> bool {
        self.model.problem.init.iter().any(|f| {
            !f.negated
                && f.predicate == l.predicate
                && f.args.len() == l.args.len()
                && f.args.iter().zip(&l.args).all(|(a, b)| is_var(b) || a == b)
        })
    }

    /// Whether every type of the quantified variables has an object (or constant).
    fn inhabited(&self, ps: &[Param]) -> bool {
        let objects = self
            .model
            .problem
            .objects
            .iter()
            .chain(&self.model.constants);
        let all: Vec<_> = objects.collect();
        ps.iter().all(|p| {
            p.types.iter().all(|t| self.ix.types.contains(t))
                && all.iter().any(|o| {
                    p.types.is_empty() || self.ix.types.fits(&[o.ty_or_object()], &p.types)
                })
        })
    }

    /// Whether the formula (negated when `!positive`) can never hold; records the culprits.
    fn impossible(&mut self, f: &'m Formula, positive: bool) -> bool {
        match f {
            Formula::Lit(l) => {
                let no = self.literal_impossible(l, positive);
                if no {
                    self.culprits
                        .push((l.predicate.clone(), l.negated == positive));
                }
                no
            }
            Formula::And(v) | Formula::Or(v) => {
                // A conjunction (an `and`, or a negated `or`) needs every part.
                let conjunction = matches!(f, Formula::And(_)) == positive;
                if conjunction {
                    v.iter().any(|g| self.impossible_alone(g, positive))
                } else {
                    let mark = self.culprits.len();
                    let all = v.iter().all(|g| self.impossible(g, positive));
                    if !all {
                        self.culprits.truncate(mark);
                    }
                    all
                }
            }
            Formula::Not(g) => self.impossible(g, !positive),
            Formula::Imply(a, b) => {
                if positive {
                    let mark = self.culprits.len();
                    let all = self.impossible(a, false) && self.impossible(b, true);
                    if !all {
                        self.culprits.truncate(mark);
                    }
                    all
                } else {
                    self.impossible_alone(a, true) || self.impossible_alone(b, false)
                }
            }
            Formula::Exists(ps, g) | Formula::Forall(ps, g) => {
                if !self.inhabited(ps) {
                    return false;
                }
                let n = self.scope.len();
                self.scope.extend(ps.iter());
                let no = self.impossible(g, positive);
                self.scope.truncate(n);
                no
            }
        }
    }

    /// `impossible`, keeping the culprits only when it is.
    fn impossible_alone(&mut self, f: &'m Formula, positive: bool) -> bool {
        let mark = self.culprits.len();
        let no = self.impossible(f, positive);
        if !no {
            self.culprits.truncate(mark);
        }
        no
    }
}

/// The goal's formula entries that cannot hold, each reported once at its entry.
pub(crate) fn check_goal_formulas(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let literals = model.problem.goal.len();
    for (j, f) in model.problem.goal_formulas.iter().enumerate() {
        let mut r = Reach {
            model,
            ix,
            scope: Vec::new(),
            culprits: Vec::new(),
        };
        if r.impossible_alone(f, true) {
            let mut culprits = r.culprits;
            culprits.dedup();
            out.push(messages::unreachable_goal_in_formula(
                model.adl_pointer("/problem/goal", literals, j),
                &culprits,
            ));
        }
    }
}
