//! The paper's Table II metrics for one run (`report.json`), computed from the run state.

use super::event::Step;
use super::state::RunState;
use super::step4_findings::{DeadEffectFinding, Step4Findings, UnreachableFinding, SCOPE};
use crate::plan::Verdict;
use serde::Serialize;
use std::collections::BTreeMap;

/// The `schema_version` of `report.json` (raised when a field changes meaning or goes away).
pub const REPORT_SCHEMA_VERSION: u32 = 1;

/// One run's row of Table II, plus the error counts per Table I kind.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RunReport {
    /// The version of this layout ([`REPORT_SCHEMA_VERSION`]), the first key of `report.json`.
    /// Every field is present in every outcome, `null` when it is not known.
    pub schema_version: u32,
    pub goal: String,
    pub scenario: Option<String>,
    /// The provider and model the session's LLM calls went to; `null` when no LLM was called (a
    /// model opened from a file, a run stopped before its first call).
    pub provider: Option<String>,
    pub model: Option<String>,
    /// True when the LLM calls were the offline demo provider's scripted replay, not a live model.
    pub scripted_replay: bool,
    pub action_count: usize,
    pub step1_seconds: f64,
    pub step2_seconds: f64,
    /// All correction calls of step 3 (and step-4 reachability and behaviour feedback calls).
    pub step3_seconds: f64,
    pub step3_mean_iteration_seconds: Option<f64>,
    pub step4_seconds: f64,
    pub initial_error_count: Option<usize>,
    pub correction_iterations: usize,
    /// Zero errors within the iteration limit.
    pub completed: bool,
    /// What step 4 proved about the current model's goal: `true` a plan that validates, `false` a
    /// proof that none exists, `null` unknown (a limit or an error stopped step 4 first, or it has
    /// not run on this model; `step4_status` says which).
    pub goal_reachable: Option<bool>,
    /// How step 4 on the current model ended (`solved`, `unsolvable`, `timeout`, `memory-limit`,
    /// `cancelled`, `unsupported`, `error`); `null` when it has not run on this model.
    pub step4_status: Option<crate::plan::Status>,
    pub plan_length: Option<usize>,
    /// The plan's cost on the model (`{"value", "kind"}`, kind `unit` or `general`), with the plan.
    pub plan_cost: Option<crate::plan::PlanCost>,
    /// With improvement (the TUI's default, `run --improve`): every validated plan step 4 found in
    /// order, which one is the plan, and how the improvement ended (as `plan --improve`'s
    /// `improvement`); `null` without improvement or without a plan.
    pub plan_improvement: Option<crate::plan::Improvement>,
    pub involved_actions_rate: Option<f64>,
    pub unused_actions: Vec<String>,
    /// Of `unused_actions`, those that can be applied (the plan just does not need them); `null`
    /// when step 4 has not run on the final model.
    pub reachable_unused_actions: Option<Vec<String>>,
    /// Actions that can never be applied in this problem, each with the analysis's reason and
    /// suggestion; `null` when step 4 has not run on the final model.
    pub unreachable_actions: Option<Vec<UnreachableFinding>>,
    /// Conditional effects that never fire, each with its finding and suggestion; `null` when
    /// step 4 has not run on the final model.
    pub dead_conditional_effects: Option<Vec<DeadEffectFinding>>,
    /// That the step-4 findings hold for this problem file only; `null` when step 4 has not run on
    /// the final model.
    pub findings_scope: Option<String>,
    pub verdict: Option<String>,
    /// The behaviour test suite (`--tests`) on the final model: `{"suite", "cases", "passed",
    /// "failed", "unknown"}` (and `"error"` when the suite could not be run); `null` without a
    /// suite or when step 4 has not run on the final model.
    pub behaviour: Option<super::behaviour_check::BehaviourSummary>,
    /// The behavioural diff of the final model against the reference domain (`--reference`):
    /// `{"domain", "problem", "verdict", "agreement", "witnesses", "message"}`; `null` without a
    /// reference or when step 4 has not run on the final model.
    pub reference: Option<super::behaviour_check::ReferenceCheck>,
    pub final_error_count: Option<usize>,
    pub final_warning_count: Option<usize>,
    /// Table I kinds of the initial model's errors.
    pub initial_errors_by_kind: BTreeMap<String, usize>,
    /// Table I kinds over every proposal of the run.
    pub errors_by_kind: BTreeMap<String, usize>,
    pub error_count_per_iteration: Vec<usize>,
    /// The tokens the providers reported (a lower bound when `llm_calls_without_usage` > 0).
    pub input_tokens: u64,
    pub output_tokens: u64,
    /// Answered LLM calls whose provider reported no token counts.
    pub llm_calls_without_usage: usize,
    /// (input, output) tokens summed per step: plan, model, correct, feedback.
    pub tokens_by_step: BTreeMap<String, (u64, u64)>,
    pub llm_calls: usize,
    pub reason: String,
}

fn by_kind<'a>(
    diags: impl Iterator<Item = &'a crate::diagnostic::Diagnostic>,
) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for d in diags.filter(|d| d.is_error()) {
        *m.entry(d.kind().to_string()).or_insert(0) += 1;
    }
    m
}

impl RunReport {
    pub fn of(s: &RunState) -> RunReport {
        let secs = s.step_seconds();
        let get = |k: Step| secs.get(&k).copied().unwrap_or(0.0);
        let corrections: Vec<f64> = s
            .calls
            .iter()
            .filter(|c| {
                matches!(
                    c.step,
                    Some(Step::Correct | Step::Feedback | Step::Behaviour)
                )
            })
            .map(|c| c.seconds)
            .collect();
        let (input_tokens, output_tokens) = s.tokens();
        let plan = s.plan_for_current();
        let grouped = plan.map(Step4Findings::of);
        RunReport {
            schema_version: REPORT_SCHEMA_VERSION,
            goal: s.goal.clone(),
            scenario: s.scenario.clone(),
            provider: (!s.calls.is_empty()).then(|| s.provider_name().to_string()),
            model: (!s.calls.is_empty()).then(|| s.model_name.clone()),
            scripted_replay: s.is_demo() && !s.calls.is_empty(),
            action_count: s.current.as_ref().map_or(0, |c| c.model.actions.len()),
            step1_seconds: get(Step::Plan),
            step2_seconds: get(Step::Model),
            step3_seconds: corrections.iter().sum(),
            step3_mean_iteration_seconds: (!corrections.is_empty())
                .then(|| corrections.iter().sum::<f64>() / corrections.len() as f64),
            step4_seconds: plan.map_or(0.0, |p| p.seconds),
            initial_error_count: s.initial_errors,
            correction_iterations: s.iterations,
            completed: s.finished.as_ref().is_some_and(|(c, _)| *c),
            goal_reachable: plan.and_then(|p| p.goal_reachable),
            step4_status: plan.map(|p| p.status),
            plan_length: plan
                .filter(|p| p.status == crate::plan::Status::Solved)
                .map(|p| p.plan.len()),
            plan_cost: s.plan_cost(),
            plan_improvement: plan
                .filter(|p| p.status == crate::plan::Status::Solved)
                .and_then(|p| p.improvement.clone()),
            involved_actions_rate: plan.and_then(|p| p.involved_actions_rate),
            unused_actions: plan.map(|p| p.unused_actions.clone()).unwrap_or_default(),
            reachable_unused_actions: grouped.as_ref().map(|g| g.reachable_unused.clone()),
            unreachable_actions: grouped.as_ref().map(|g| g.unreachable.clone()),
            dead_conditional_effects: grouped.map(|g| g.dead_effects),
            findings_scope: plan.map(|_| SCOPE.to_string()),
            verdict: plan.map(|p| p.verdict.map_or("", Verdict::word).to_string()),
            behaviour: plan.and_then(|p| p.behaviour.as_deref().cloned()),
            reference: plan.and_then(|p| p.reference.as_deref().cloned()),
            final_error_count: s.current.as_ref().map(|c| c.errors()),
            final_warning_count: s.current.as_ref().map(|c| c.diagnostics.len() - c.errors()),
            initial_errors_by_kind: by_kind(s.initial_diagnostics.iter()),
            errors_by_kind: by_kind(s.timeline.iter().flat_map(|i| i.diagnostics.iter())),
            error_count_per_iteration: s.timeline.iter().map(|i| i.errors).collect(),
            input_tokens,
            output_tokens,
            llm_calls_without_usage: s.calls_without_usage(),
            tokens_by_step: {
                let mut m: BTreeMap<String, (u64, u64)> = BTreeMap::new();
                for c in &s.calls {
                    if let Some(step) = c.step {
                        let name = serde_json::to_value(step)
                            .ok()
                            .and_then(|v| v.as_str().map(str::to_string))
                            .unwrap_or_default();
                        let e = m.entry(name).or_default();
                        e.0 = e.0.saturating_add(c.input_tokens.unwrap_or(0));
                        e.1 = e.1.saturating_add(c.output_tokens.unwrap_or(0));
                    }
                }
                m
            },
            llm_calls: s.calls.len(),
            reason: s
                .finished
                .as_ref()
                .map(|(_, r)| r.clone())
                .unwrap_or_default(),
        }
    }
}
