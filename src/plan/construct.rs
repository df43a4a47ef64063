//! What a message names: an action of the model, the model as a whole, a `:derived` entry, or one
//! of the actions a compiled task holds that its model does not show (the goal pseudo-action of a
//! goal beyond literals, a derived predicate's rule as an action of the analysis's relaxed model),
//! which are named in the user's terms ("the goal", "the rule of derived predicate 'd'"), never by
//! their hidden names.

use crate::model::Model;
use std::fmt;

/// An action of a compiled task that its model does not show.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Hidden {
    /// The goal pseudo-action of a goal beyond literals (and the fact it adds).
    Goal,
    /// The rule of this derived predicate, as a relaxed action or a ground rule.
    Rule { predicate: String },
}

impl fmt::Display for Hidden {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Hidden::Goal => f.write_str("the goal"),
            Hidden::Rule { predicate } => {
                write!(f, "the rule of derived predicate '{predicate}'")
            }
        }
    }
}

/// The part of the model a refusal or a limit names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Construct {
    /// The model as a whole (a quantifier that would expand past the bound).
    Model,
    /// Action `index` of the compiled model, by its name there.
    Action { index: usize, name: String },
    /// The `:derived` entry of this predicate.
    Derived(String),
    /// An action the model does not show.
    Hidden(Hidden),
}

impl fmt::Display for Construct {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Construct::Model => f.write_str("this model"),
            Construct::Action { name, .. } => write!(f, "action '{name}'"),
            Construct::Derived(name) => write!(f, "the derived predicate '{name}'"),
            Construct::Hidden(h) => h.fmt(f),
        }
    }
}

impl Construct {
    /// The construct of the relaxed model of `model` (`relaxed_model.rs`: its derived rules as
    /// actions after the model's own) in `model`'s terms: such an action is its rule.
    pub(crate) fn of_relaxed(self, model: &Model) -> Construct {
        match self {
            Construct::Action { index, name } => match RuleActions::of(model).hidden(index) {
                Some(h) => Construct::Hidden(h),
                None => Construct::Action { index, name },
            },
            c => c,
        }
    }
}

/// Which actions of a compiled model are derived rules: those from action `first` on, rule `k`
/// of `predicates[k]` (the analysis's relaxed model). None by default.
#[derive(Clone, Debug, Default)]
pub(crate) struct RuleActions {
    first: usize,
    predicates: Vec<String>,
}

impl RuleActions {
    /// The rule actions of `model`'s relaxed model.
    pub(crate) fn of(model: &Model) -> RuleActions {
        RuleActions {
            first: model.actions.len(),
            predicates: model.derived.iter().map(|d| d.name.clone()).collect(),
        }
    }

    /// The rule that model action `index` stands for, if it is one.
    pub(crate) fn hidden(&self, index: usize) -> Option<Hidden> {
        let k = index.checked_sub(self.first)?;
        self.predicates.get(k).map(|p| Hidden::Rule {
            predicate: p.clone(),
        })
    }
}

/// A model with one action, `move`, and one derived predicate, `above`: its relaxed model's
/// action 1 is the rule of `above`.
#[cfg(test)]
pub(crate) fn one_action_one_rule() -> Model {
    let mut model = Model::default();
    model.actions.push(crate::model::Action {
        name: "move".into(),
        ..Default::default()
    });
    model.derived.push(crate::model::formula::Derived {
        name: "above".into(),
        params: Vec::new(),
        formula: crate::model::Formula::And(Vec::new()),
    });
    model
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The relaxed model's actions after the model's own are its rules, named by their predicate;
    /// the model's actions keep their names.
    #[test]
    fn a_hidden_action_is_named_in_the_users_terms() {
        let model = one_action_one_rule();
        let action = |index: usize, name: &str| Construct::Action {
            index,
            name: name.into(),
        };
        assert_eq!(
            action(0, "move").of_relaxed(&model).to_string(),
            "action 'move'"
        );
        assert_eq!(
            action(1, "__rule 0").of_relaxed(&model).to_string(),
            "the rule of derived predicate 'above'"
        );
        assert_eq!(action(2, "x").of_relaxed(&model), action(2, "x"));
        assert_eq!(Construct::Hidden(Hidden::Goal).to_string(), "the goal");
        assert_eq!(RuleActions::default().hidden(0), None);
    }
}
