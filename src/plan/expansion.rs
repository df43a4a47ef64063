//! A bound on how far normalising a model beyond STRIPS expands its quantifiers, read from the
//! model before anything is expanded: each `forall`/`exists` multiplies its body by the objects of
//! its variables' types. Normalisation builds every binding (`normalize.rs`), so a quantifier over
//! many variables of many objects would take unbounded time and memory before any limit applies;
//! step 4 refuses such a model first, naming where the quantifier is. An existential of a goal or
//! a rule body (in its positive reading) is not expanded (its variables become free variables of
//! the goal action or rule, bound by grounding) and does not multiply.

use super::compile_error::{Construct, NormalizeError, Part};
use super::construct::Hidden;
use crate::model::formula::{Effect, Formula};
use crate::model::{Model, Param, TypeTable};

/// The most literal instances one entry (a precondition, effect, goal or rule body) may expand to.
pub(crate) const MAX_EXPANSION: f64 = 2_000_000.0;

struct Count<'m> {
    types: TypeTable,
    /// Every object and constant's type.
    objects: Vec<&'m str>,
}

impl Count<'_> {
    fn domain(&self, ps: &[Param]) -> f64 {
        ps.iter()
            .map(|p| {
                self.objects
                    .iter()
                    .filter(|t| {
                        p.types.is_empty() || p.types.iter().any(|x| self.types.is_subtype(t, x))
                    })
                    .count() as f64
            })
            .product()
    }

    fn formula(&self, f: &Formula) -> f64 {
        self.lifting(f, true, false)
    }

    /// The expansion of `f` read `positive`ly; with `lift`, an existential (in that reading) costs
    /// its body only: it becomes free variables (a goal, a rule body), not a disjunction.
    fn lifting(&self, f: &Formula, positive: bool, lift: bool) -> f64 {
        match f {
            Formula::Lit(_) => 1.0,
            Formula::And(v) | Formula::Or(v) => {
                1.0 + v
                    .iter()
                    .map(|x| self.lifting(x, positive, lift))
                    .sum::<f64>()
            }
            Formula::Not(x) => 1.0 + self.lifting(x, !positive, lift),
            Formula::Imply(a, b) => {
                1.0 + self.lifting(a, !positive, lift) + self.lifting(b, positive, lift)
            }
            Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
                let existential = matches!(f, Formula::Exists(..)) == positive;
                let body = self.lifting(x, positive, lift);
                if existential && lift {
                    1.0 + body
                } else {
                    1.0 + self.domain(ps) * body
                }
            }
        }
    }

    fn effect(&self, e: &Effect) -> f64 {
        match e {
            Effect::Lit(_) => 1.0,
            Effect::And(v) => 1.0 + v.iter().map(|x| self.effect(x)).sum::<f64>(),
            Effect::Forall(ps, x) => 1.0 + self.domain(ps) * self.effect(x),
            Effect::When(c, x) => 1.0 + self.formula(c) + self.effect(x),
        }
    }
}

/// Why normalising `model` would expand too far (the first entry past [`MAX_EXPANSION`]), or
/// `None`.
pub(crate) fn refusal(model: &Model) -> Option<NormalizeError> {
    let c = Count {
        types: TypeTable::new(&model.types),
        objects: model
            .constants
            .iter()
            .chain(&model.problem.objects)
            .map(|o| o.ty_or_object())
            .collect(),
    };
    let too_big = |n: f64, what: Part| {
        (n > MAX_EXPANSION).then_some(NormalizeError::TooLarge {
            what,
            combinations: n,
            max: MAX_EXPANSION,
        })
    };
    for (index, a) in model.actions.iter().enumerate() {
        let action = || Construct::Action {
            index,
            name: a.name.clone(),
        };
        for f in &a.precondition_formulas {
            if let Some(why) = too_big(c.formula(f), Part::Precondition(action())) {
                return Some(why);
            }
        }
        for e in &a.compound_effects {
            if let Some(why) = too_big(c.effect(e), Part::Effect(action())) {
                return Some(why);
            }
        }
    }
    for d in &model.derived {
        let rule = Construct::Hidden(Hidden::Rule {
            predicate: d.name.clone(),
        });
        if let Some(why) = too_big(c.lifting(&d.formula, true, true), Part::Whole(rule)) {
            return Some(why);
        }
    }
    for f in &model.problem.goal_formulas {
        let goal = Part::Whole(Construct::Hidden(Hidden::Goal));
        if let Some(why) = too_big(c.lifting(f, true, true), goal) {
            return Some(why);
        }
    }
    None
}
