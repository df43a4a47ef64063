//! The model the analysis of a model beyond STRIPS compiles (action names made distinct, each
//! derived rule a relaxed action of its own; messages name those by their rule, `construct.rs`).

use crate::model::{Action, Literal, Model};

/// The name of derived rule `k`'s relaxed action (never shown: messages name it by its rule,
/// `construct.rs`).
pub(crate) fn rule_name(k: usize) -> String {
    format!("__rule {k}")
}

/// Whether the task the built-in planner's search compiled for `model` is the one the analysis
/// would compile: no derived predicates (their rules become actions here) and distinct action
/// names (variants are mapped back to their action by name).
pub(crate) fn search_task_fits(model: &Model) -> bool {
    model.derived.is_empty() && distinct_names(model)
}

pub(crate) fn distinct_names(model: &Model) -> bool {
    let mut seen = std::collections::HashSet::new();
    model.actions.iter().all(|a| seen.insert(a.name.as_str()))
}

/// The model the analysis compiles: action names made distinct, and each derived rule an action
/// whose precondition is its body and whose effect is its head (negation in a body then holds, as
/// negated conditions do in the relaxation).
pub(crate) fn relaxed_model(model: &Model) -> Model {
    let mut m = model.clone();
    if !distinct_names(model) {
        for i in 0..m.actions.len() {
            if m.actions[..i].iter().any(|a| a.name == m.actions[i].name) {
                m.actions[i].name = format!("{} (action {})", m.actions[i].name, i + 1);
            }
        }
    }
    for (k, d) in std::mem::take(&mut m.derived).into_iter().enumerate() {
        let names: Vec<&str> = d.params.iter().map(|p| p.name.as_str()).collect();
        m.actions.push(Action {
            name: rule_name(k),
            params: d.params.clone(),
            effects: vec![Literal::pos(d.name.clone(), &names)],
            precondition_formulas: vec![d.formula],
            ..Action::default()
        });
    }
    m
}
