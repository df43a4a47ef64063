//! The built-in planner's boundary with models beyond STRIPS: which features it refuses (until its
//! grounding handles them).

use crate::model::Model;

/// The features of the model the built-in planner does not handle yet (formulas, conditional and
/// universal effects, derived predicates). Action costs are not among them: the search ignores
/// costs, as the first iteration of Fast Downward's lama-first does.
pub fn unsupported_features(model: &Model) -> Vec<&'static str> {
    let mut f = model.adl.features();
    f.retain(|x| *x != ":action-costs");
    // A formula no requirement names (a plain `and` of literals, as the analysis builds for a
    // derived predicate's rule) still needs the normalising path.
    if f.is_empty() && model.adl.has_formulas() {
        f.push("formulas beyond literals");
    }
    f
}

/// Why the built-in planner refuses the model, or `None` when it handles it.
pub fn refusal(model: &Model) -> Option<String> {
    let f = unsupported_features(model);
    (!f.is_empty()).then(|| {
        format!(
            "the built-in planner does not support {} yet; `--planner fast-downward` (`P` in the TUI) plans this model",
            f.join(", ")
        )
    })
}
