//! The built-in planner's boundary with models beyond STRIPS: which features it refuses (until its
//! grounding handles them), and the step-4 findings left when the analysis cannot compile such a
//! model but a planner found a plan for it.

use super::analysis::{invalid_model, plan_findings, Analysis};
use super::{Plan, Validation};
use crate::model::Model;
use std::time::Instant;

/// The features of the model the built-in planner does not handle yet (formulas, conditional and
/// universal effects, derived predicates). Action costs are not among them: the search ignores
/// costs, as the first iteration of Fast Downward's lama-first does.
pub fn unsupported_features(model: &Model) -> Vec<&'static str> {
    let mut f = model.features();
    f.retain(|x| *x != ":action-costs");
    // A formula no requirement names (a plain `and` of literals, as the analysis builds for a
    // derived predicate's rule) still needs the normalising path.
    if f.is_empty() && model.has_formulas() {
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

/// Step 4's analysis of a model beyond STRIPS with a validated plan when the analysis cannot
/// compile its task (`why`: a formula whose normal form explodes): the plan's findings (unused
/// actions, involved-actions rate, verdict), and no reachability analysis, which says so.
pub(crate) fn plan_only_analysis(
    model: &Model,
    plan: &Plan,
    v: &Validation,
    why: &str,
    started: Instant,
) -> Analysis {
    let mut out = invalid_model("", started);
    plan_findings(model, plan, v, &mut out);
    out.verdict_text = format!("{} (no reachability analysis: {why})", out.verdict.text());
    out.seconds = started.elapsed().as_secs_f64();
    out
}
