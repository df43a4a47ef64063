//! What a model uses beyond STRIPS, classified once ([`Features::of`]): the one answer every
//! strategy reads (the planner's compilation and refusals, the validator's fast path, the
//! analysis, the PDDL requirements).

use super::formula::{Effect, Formula};
use super::Model;

/// The parts of a model beyond STRIPS, each as a flag.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// `or`, `not` of a formula or `imply` (`:disjunctive-preconditions`).
    pub disjunctive: bool,
    /// An existential in its positive reading (`:existential-preconditions`).
    pub existential: bool,
    /// A universal in its positive reading (`:universal-preconditions`).
    pub universal: bool,
    /// A `when` or `forall` effect (`:conditional-effects`).
    pub conditional_effects: bool,
    /// Derived predicates (`:derived-predicates`).
    pub derived: bool,
    /// Action costs, numeric functions or the total-cost metric (`:action-costs`).
    pub costs: bool,
    /// A precondition, effect or goal entry beyond a plain literal (even a plain `and`), or a
    /// derived predicate: what needs normalising before grounding.
    pub formulas: bool,
}

impl Features {
    /// Classifies the model (one walk over its formulas).
    pub fn of(model: &Model) -> Features {
        let p = &model.problem;
        let mut f = Features {
            derived: !model.derived.is_empty(),
            costs: !model.functions.is_empty()
                || !p.numeric_init.is_empty()
                || p.minimize_total_cost,
            formulas: !model.derived.is_empty() || !p.goal_formulas.is_empty(),
            ..Features::default()
        };
        for a in &model.actions {
            a.precondition_formulas
                .iter()
                .for_each(|x| f.formula(x, true));
            a.compound_effects.iter().for_each(|e| f.effect(e));
            f.costs |= a.cost.is_some();
            f.formulas |= !a.precondition_formulas.is_empty() || !a.compound_effects.is_empty();
        }
        p.goal_formulas.iter().for_each(|x| f.formula(x, true));
        for d in &model.derived {
            f.formula(&d.formula, true);
        }
        f
    }

    /// Nothing beyond STRIPS: no formula, no cost.
    pub fn is_strips(&self) -> bool {
        !self.formulas && !self.costs
    }

    /// The features used, named as PDDL requirements, in a fixed order.
    pub fn requirements(&self) -> Vec<&'static str> {
        let flags = [
            (self.disjunctive, ":disjunctive-preconditions"),
            (self.existential, ":existential-preconditions"),
            (self.universal, ":universal-preconditions"),
            (self.conditional_effects, ":conditional-effects"),
            (self.derived, ":derived-predicates"),
            (self.costs, ":action-costs"),
        ];
        flags
            .into_iter()
            .filter_map(|(on, name)| on.then_some(name))
            .collect()
    }

    /// `positive`: whether the formula occurs un-negated (a negated `forall` is an `exists`).
    fn formula(&mut self, x: &Formula, positive: bool) {
        match x {
            Formula::Lit(_) => {}
            Formula::And(v) => v.iter().for_each(|y| self.formula(y, positive)),
            Formula::Or(v) => {
                self.disjunctive = true;
                v.iter().for_each(|y| self.formula(y, positive));
            }
            Formula::Not(y) => {
                self.disjunctive = true;
                self.formula(y, !positive);
            }
            Formula::Imply(a, b) => {
                self.disjunctive = true;
                self.formula(a, !positive);
                self.formula(b, positive);
            }
            Formula::Exists(_, y) | Formula::Forall(_, y) => {
                let exists = matches!(x, Formula::Exists(..)) == positive;
                if exists {
                    self.existential = true;
                } else {
                    self.universal = true;
                }
                self.formula(y, positive);
            }
        }
    }

    fn effect(&mut self, e: &Effect) {
        match e {
            Effect::Lit(_) => {}
            Effect::And(v) => v.iter().for_each(|y| self.effect(y)),
            Effect::Forall(_, y) => {
                self.conditional_effects = true;
                self.effect(y);
            }
            Effect::When(c, y) => {
                self.conditional_effects = true;
                self.formula(c, true);
                self.effect(y);
            }
        }
    }
}

impl Model {
    /// Whether the model uses anything beyond STRIPS.
    pub fn is_strips(&self) -> bool {
        Features::of(self).is_strips()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Literal;

    fn lit(p: &str) -> Formula {
        Formula::Lit(Literal {
            negated: false,
            predicate: p.into(),
            args: Vec::new(),
        })
    }

    #[test]
    fn a_model_is_classified_by_what_it_uses() {
        let mut m = Model::default();
        assert!(Features::of(&m).is_strips());
        assert!(Features::of(&m).requirements().is_empty());
        m.problem.minimize_total_cost = true;
        let f = Features::of(&m);
        assert!(!f.is_strips() && !f.formulas);
        assert_eq!(f.requirements(), [":action-costs"]);
        m.problem.minimize_total_cost = false;
        // A plain `and` is a formula that no requirement names.
        m.problem.goal_formulas.push(Formula::And(vec![lit("p")]));
        let f = Features::of(&m);
        assert!(f.formulas && !f.is_strips() && f.requirements().is_empty());
        // A negated `forall` is an existential; `not` counts as disjunctive.
        m.problem.goal_formulas = vec![Formula::Not(Box::new(Formula::Forall(
            Vec::new(),
            Box::new(lit("p")),
        )))];
        assert_eq!(
            Features::of(&m).requirements(),
            [":disjunctive-preconditions", ":existential-preconditions"]
        );
    }

    #[test]
    fn a_compound_effect_is_a_conditional_effect() {
        let mut m = Model::default();
        let mut a = crate::model::Action::default();
        a.compound_effects.push(Effect::When(
            lit("p"),
            Box::new(Effect::Lit(Literal {
                negated: false,
                predicate: "q".into(),
                args: Vec::new(),
            })),
        ));
        m.actions.push(a);
        let f = Features::of(&m);
        assert!(!f.is_strips() && !m.actions[0].is_strips());
        assert!(f.formulas && f.conditional_effects);
        assert_eq!(f.requirements(), [":conditional-effects"]);
    }
}
