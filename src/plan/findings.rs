//! The findings of the reachability analysis as `Diagnostic`s, shared by its drivers: an
//! unreachable action with its reasons, a predicate never true or never required, a plan's unused
//! actions and verdict, and the analysis of a model that cannot be analysed.

use super::analysis_report::{Analysis, Reason, ReasonKind, UnreachableAction, Verdict};
use super::plan_text::Plan;
use super::validation::Validation;
use crate::diagnostic::{Code, Diagnostic};
use crate::model::Model;
use crate::model::Param;
use std::time::Instant;

/// The analysis of a model that cannot be compiled (or could not be analysed at all).
pub(crate) fn invalid_model(why: &str, started: Instant) -> Analysis {
    Analysis {
        verdict: Verdict::InvalidModel,
        verdict_text: format!("{}: {why}", Verdict::InvalidModel.text()),
        unreachable_actions: Vec::new(),
        unreachable_goals: Vec::new(),
        never_produced: Vec::new(),
        never_required: Vec::new(),
        dead_conditional_effects: Vec::new(),
        unused_actions: Vec::new(),
        involved_actions_rate: None,
        plan: None,
        reachable_facts: 0,
        reachable_ground_actions: 0,
        diagnostics: Vec::new(),
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// Why an action whose preconditions can hold has no instance: its cost term has no value for
/// any of those bindings (such an instance does not exist: `cost_terms.rs`).
pub(crate) fn undefined_cost_reason(model: &Model, ai: usize) -> Reason {
    let cost = model.actions[ai]
        .cost
        .as_ref()
        .map_or(String::new(), ToString::to_string);
    Reason {
        kind: ReasonKind::UndefinedCost,
        path: model.action_pointer(ai, "cost"),
        precondition: None,
        predicate: None,
        message: format!(
            "its preconditions can hold, but for none of those arguments does the initial state \
             give its cost {cost} a value, and an instance without a cost value does not exist \
             (as in Fast Downward)"
        ),
    }
}

/// The plan of an analysis with its validation, when there is one.
pub(crate) type Validated<'a> = Option<(&'a Plan, &'a Validation)>;

/// The verdict once the findings are in: an unreachable goal, else relaxed reachability without a
/// plan, else the plan's findings; with its text and the analysis's time.
pub(crate) fn conclude(model: &Model, plan: Validated, out: &mut Analysis, started: Instant) {
    match plan {
        _ if !out.unreachable_goals.is_empty() => out.verdict = Verdict::GoalUnreachable,
        None => out.verdict = Verdict::RelaxedReachable,
        Some((plan, v)) => plan_findings(model, plan, v, out),
    }
    out.verdict_text = out.verdict.text().to_string();
    out.seconds = started.elapsed().as_secs_f64();
}

pub(crate) fn plan_findings(model: &Model, plan: &Plan, v: &Validation, out: &mut Analysis) {
    out.plan = Some(v.summary());
    if let Some(f) = &v.failure {
        out.diagnostics.push(Diagnostic::new(
            Code::InvalidPlan,
            f.path.clone().unwrap_or_default(),
            format!(
                "The plan fails at step {} {}: {}.",
                f.step, f.text, f.message
            ),
            "Check the action's preconditions against the effects of the steps before it.",
        ));
    } else if !v.valid {
        out.diagnostics.push(Diagnostic::new(
            Code::InvalidPlan,
            v.unsatisfied_goals
                .first()
                .map(|g| g.path.clone())
                .unwrap_or_default(),
            v.summary(),
            "Check that the actions' effects produce the goal literals.",
        ));
    }
    let used = plan.actions_used();
    let mut involved = 0;
    for (ai, a) in model.actions.iter().enumerate() {
        if used.iter().any(|u| u.eq_ignore_ascii_case(&a.name)) {
            involved += 1;
        } else {
            out.unused_actions.push(a.name.clone());
            out.diagnostics.push(Diagnostic::new(
                Code::UnusedAction,
                model.pointer("/actions", ai),
                format!("The action '{}' is not involved in the plan that solves this problem.", a.name),
                format!("Check whether '{}' is needed: if the task requires it, adjust the problem or the preconditions/effects so that the plan must use it; otherwise remove it.", a.name),
            ));
        }
    }
    if !model.actions.is_empty() {
        out.involved_actions_rate = Some(involved as f64 / model.actions.len() as f64);
    }
    out.verdict = if !v.valid {
        Verdict::InvalidPlan
    } else if out.unused_actions.is_empty() {
        Verdict::Valid
    } else {
        Verdict::UnusedActions
    };
}

/// The finding of a predicate that is never true: nothing produces it (`adl`: neither an effect nor a
/// derived rule, and the requirers may be conditions too) and the initial state does not hold it.
pub(crate) fn never_produced(name: &str, path: String, required: bool, adl: bool) -> Diagnostic {
    let (producers, requirers) = if adl {
        (
            "no action has it in its effects, no derived rule defines it",
            "a precondition, a condition or the goal",
        )
    } else {
        (
            "no action has it in its effects",
            "a precondition or the goal",
        )
    };
    let used = if required {
        format!("it is required by {requirers}, so those can never hold")
    } else {
        "nothing requires it either".to_string()
    };
    Diagnostic::new(
        Code::NeverProducedPredicate,
        path,
        format!("The predicate '{name}' is never true: {producers} and the initial state does not contain it; {used}."),
        format!("Add '{name}' to the effects of the action that should make it true, or add the needed '{name}' facts to the initial state, or remove '{name}' if it is not necessary."),
    )
}

/// The finding of a predicate something produces (`adl`: an effect or a derived rule) that nothing
/// requires.
pub(crate) fn never_required(name: &str, path: String, adl: bool) -> Diagnostic {
    let (producer, requirers) = if adl {
        (
            "an action effect or a derived rule",
            "no precondition, condition or goal requires it",
        )
    } else {
        (
            "an action effect",
            "no precondition and no goal requires it",
        )
    };
    Diagnostic::new(
        Code::NeverRequiredPredicate,
        path,
        format!("The predicate '{name}' is produced by {producer} but {requirers}."),
        format!("Either use '{name}' in the precondition of an action that depends on it or in the goal, or remove it from the effects if it is not necessary."),
    )
}

/// The reason of an action schema whose parameter `p` has a type without objects.
pub(crate) fn no_objects_reason(model: &Model, ai: usize, p: &Param) -> Reason {
    let ty = if p.types.is_empty() {
        crate::model::OBJECT.to_string()
    } else {
        p.types.join(" or ")
    };
    Reason {
        kind: ReasonKind::NoObjects,
        path: model.action_pointer(ai, "signature"),
        precondition: None,
        predicate: None,
        message: format!(
            "no object or constant has type {ty}, which parameter '{}' requires",
            p.name
        ),
    }
}

/// What to do about action schema `action` blocked first by `r`: the one table of suggestions.
/// Beyond STRIPS (`beyond`) a precondition may be a formula, so the wording speaks of changing it
/// where a STRIPS model's speaks of removing one literal.
pub(crate) fn suggestion(r: &Reason, action: &str, beyond: bool) -> String {
    use ReasonKind::*;
    let pred = r.predicate.as_deref().unwrap_or("");
    match (r.kind, beyond) {
        (NeverProduced | ProducedOnlyByUnreachable, false) => format!(
            "Either add '{pred}' to the effects of an action that should make it true, or add the needed '{pred}' facts to the initial state, or remove this precondition from '{action}' if it is not necessary."
        ),
        (NeverProduced | ProducedOnlyByUnreachable, true) => format!(
            "Either add '{pred}' to the effects of an action that should make it true, or add the needed '{pred}' facts to the initial state, or change the precondition of '{action}' if it is not necessary."
        ),
        (WrongTypesInInit | NoMatchingFact, false) => format!(
            "Make the initial state (or an action effect) use '{pred}' with objects of the types the action '{action}' expects, or change the parameter types of '{action}'."
        ),
        (NotInInit | NoMatchingFact, true) => format!(
            "Make the initial state (or an action effect) provide '{pred}' with the objects the action '{action}' needs, or change its precondition or parameter types."
        ),
        (NeverDeleted, true) => format!(
            "Add an action that deletes '{pred}', or remove the negated precondition from '{action}'."
        ),
        (NoObjects, _) => "Add an object of the required type to the problem, or change the parameter's type to one that has objects.".to_string(),
        (Contradiction, _) => format!("Remove the contradicting precondition from '{action}'."),
        _ => format!("Check that the preconditions of '{action}' can hold at the same time, and that some action produces the facts they need."),
    }
}

/// The finding of an action schema that can never be applied, for `reasons`.
pub(crate) fn unreachable_action(
    name: &str,
    index: usize,
    path: String,
    reasons: Vec<Reason>,
    suggestion: String,
) -> (Diagnostic, UnreachableAction) {
    let text: Vec<&str> = reasons.iter().map(|r| r.message.as_str()).collect();
    let d = Diagnostic::new(
        Code::UnreachableAction,
        path.clone(),
        format!(
            "The action '{name}' can never be applied in this problem: {}.",
            text.join("; ")
        ),
        suggestion,
    );
    let u = UnreachableAction {
        action: name.to_string(),
        index,
        path,
        reasons,
    };
    (d, u)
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
