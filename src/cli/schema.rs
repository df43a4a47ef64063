//! The JSON documents `check`, `plan`, `validate` and `analyze` print with `--format json`: one
//! struct per command, `schema_version` first, every field present in every outcome. A value that is
//! not known (a limit stopped the work, the input could not be used, the planner does not say) is
//! `null`, never a default that reads as a finding: a list is `[]` only when it is known to be empty.
//! docs/cli.md "JSON output" documents each field; `tests/cli/json_schema.rs` holds the two together.

use pddl_forge::check::fixes::Applied;
use pddl_forge::diagnostic::{Counts, Diagnostic};
use pddl_forge::plan::{
    Analysis, DeadEffect, GoalFinding, Outcome, PlanCost, PlanReport, StatedCost, Status,
    Step4Report, StepFailure, Trace, UnreachableAction, UnsatisfiedGoal, Validation, Verdict,
};
use serde::Serialize;

/// The version of every document here; raised when a field changes meaning or goes away.
pub const SCHEMA_VERSION: u32 = 1;

/// `check --format json`.
#[derive(Serialize)]
pub struct CheckJson<'a> {
    pub schema_version: u32,
    /// The diagnostics of the model (after the repairs, with `--fix`).
    pub diagnostics: &'a [Diagnostic],
    pub counts: Counts,
    /// The fixes `--fix` applied, in order (`[]`: none applied); `null` without `--fix`, or when
    /// the model could not be read.
    pub edits: Option<&'a [Applied]>,
}

impl<'a> CheckJson<'a> {
    pub fn new(diagnostics: &'a [Diagnostic], edits: Option<&'a [Applied]>) -> CheckJson<'a> {
        CheckJson {
            schema_version: SCHEMA_VERSION,
            diagnostics,
            counts: Counts::of(diagnostics),
            edits,
        }
    }
}

/// One planner run, as `plan` prints it at the top level and `analyze` under `planner`.
#[derive(Serialize)]
pub struct PlannerJson {
    /// `built-in` or `fast-downward`.
    pub planner: String,
    pub status: Status,
    pub message: String,
    /// Wall-clock seconds of the run; `null` when no run started (the input was unusable).
    pub seconds: Option<f64>,
    /// States the search expanded and generated; `null` when not known.
    pub expanded: Option<usize>,
    pub generated: Option<usize>,
    /// Ground facts and actions of the built-in planner's grounding; `null` for Fast Downward
    /// (it does not say) or when no grounding finished.
    pub facts: Option<usize>,
    pub ground_actions: Option<usize>,
    /// The cost line of Fast Downward's plan file; `null` when there is none.
    pub stated_cost: Option<StatedCostJson>,
    /// The end of Fast Downward's output; `null` for the built-in planner.
    pub log: Option<String>,
}

/// The cost a plan file states: `; cost = 7 (general cost)`.
#[derive(Serialize)]
pub struct StatedCostJson {
    pub value: u64,
    /// `unit` or `general`; `null` when the line does not say.
    pub kind: Option<pddl_forge::plan::CostKind>,
    pub line: usize,
}

impl From<StatedCost> for StatedCostJson {
    fn from(c: StatedCost) -> Self {
        StatedCostJson {
            value: c.value,
            kind: c.kind,
            line: c.line,
        }
    }
}

const FAST_DOWNWARD: &str = "fast-downward";

impl PlannerJson {
    /// A run that happened. The built-in planner's counts are what it counted until it ended (0
    /// states when it never searched), and its facts and actions are known once grounding ended;
    /// Fast Downward's states are read from its log (unknown when the log does not say them) and it
    /// gives no ground counts.
    fn of_run(
        planner: &str,
        outcome: &Outcome,
        seconds: f64,
        (expanded, generated, facts, ground_actions): (usize, usize, usize, usize),
        stated_cost: Option<StatedCost>,
        log: &str,
    ) -> PlannerJson {
        let fd = planner == FAST_DOWNWARD;
        let ended = matches!(outcome, Outcome::Solved(_) | Outcome::Unsolvable(_));
        let grounded = !fd && (ended || facts > 0 || ground_actions > 0);
        let counted = !fd || ended || expanded > 0 || generated > 0;
        let known = |n: usize, k: bool| k.then_some(n);
        PlannerJson {
            planner: planner.to_string(),
            status: outcome.status(),
            message: outcome.message(),
            seconds: Some(seconds),
            expanded: known(expanded, counted),
            generated: known(generated, counted),
            facts: known(facts, grounded),
            ground_actions: known(ground_actions, grounded),
            stated_cost: stated_cost.map(Into::into),
            log: fd.then(|| log.to_string()),
        }
    }

    pub fn of_report(r: &PlanReport) -> PlannerJson {
        PlannerJson::of_run(
            &r.planner,
            &r.outcome,
            r.seconds,
            (r.expanded, r.generated, r.facts, r.ground_actions),
            r.stated_cost,
            &r.log,
        )
    }

    pub fn of_step4(r: &Step4Report) -> PlannerJson {
        PlannerJson::of_run(
            &r.planner,
            &r.outcome,
            r.planner_seconds,
            (r.expanded, r.generated, r.facts, r.ground_actions),
            r.stated_cost,
            &r.log,
        )
    }

    /// No run: the input could not be used (status `error`, the reason as message).
    pub fn unusable(planner: &str, message: &str) -> PlannerJson {
        PlannerJson {
            planner: planner.to_string(),
            status: Status::Error,
            message: message.to_string(),
            seconds: None,
            expanded: None,
            generated: None,
            facts: None,
            ground_actions: None,
            stated_cost: None,
            log: None,
        }
    }
}

fn step_texts(outcome: &Outcome) -> Vec<String> {
    outcome
        .plan()
        .map(|p| p.steps.iter().map(ToString::to_string).collect())
        .unwrap_or_default()
}

/// `plan --format json`.
#[derive(Serialize)]
pub struct PlanJson {
    pub schema_version: u32,
    #[serde(flatten)]
    pub run: PlannerJson,
    /// The plan, one `(action arg ...)` per step; `[]` when there is none.
    pub plan: Vec<String>,
    /// The plan validated on the model (only then is `status` `solved`).
    pub validated: bool,
    /// The plan's cost on the model; `null` without a validated plan.
    pub cost: Option<PlanCost>,
    /// With `--improve` and a validated plan: every plan found and how the improvement ended.
    pub improvement: Option<pddl_forge::plan::Improvement>,
}

impl PlanJson {
    pub fn with(mut self, improvement: Option<pddl_forge::plan::Improvement>) -> PlanJson {
        self.improvement = improvement;
        self
    }

    pub fn new(report: &PlanReport, cost: Option<PlanCost>) -> PlanJson {
        let validated = report.outcome.status() == Status::Solved;
        PlanJson {
            schema_version: SCHEMA_VERSION,
            run: PlannerJson::of_report(report),
            plan: step_texts(&report.outcome),
            validated,
            cost: cost.filter(|_| validated),
            improvement: None,
        }
    }

    pub fn unusable(planner: &str, message: &str) -> PlanJson {
        PlanJson {
            schema_version: SCHEMA_VERSION,
            run: PlannerJson::unusable(planner, message),
            plan: Vec::new(),
            validated: false,
            cost: None,
            improvement: None,
        }
    }
}

/// `validate --format json`.
#[derive(Serialize)]
pub struct ValidateJson {
    pub schema_version: u32,
    /// Every step applied, every goal holds at the end, and a stated cost is the plan's cost;
    /// `null` when the plan could not be checked (`error` says why).
    pub valid: Option<bool>,
    /// Steps applied before the first that fails (all of them for a plan that applies).
    pub steps_applied: Option<usize>,
    /// The first step that cannot be applied; `null` when every step applies (or unknown).
    pub failure: Option<FailureJson>,
    /// Goal literals false at the end; `null` when the plan stopped before its end (or unknown).
    pub unsatisfied_goals: Option<Vec<UnsatisfiedGoal>>,
    /// The plan's cost on the model, once every step applied; else `null`.
    pub cost: Option<PlanCost>,
    /// The cost the plan file states; `null` when it states none.
    pub stated_cost: Option<StatedCostJson>,
    /// The stated cost is not the plan's cost (the plan is then invalid); `null` when unknown.
    pub cost_mismatch: Option<bool>,
    /// The states the plan passes through (initial atoms, each step's change, derived atoms);
    /// `null` when the plan could not be checked.
    pub trace: Option<TraceJson>,
    /// What stopped the simulation before its verdict (`timeout`, `memory-limit`, `cancelled`)
    /// and its message; `null` when it ran to its verdict.
    pub stopped: Option<Status>,
    pub stop_message: Option<String>,
    /// Why the plan could not be checked (unusable task or plan file, a model that cannot be
    /// simulated); `null` when it was.
    pub error: Option<String>,
}

/// A step that fails: which one (1-based), as written, why (`kind`), the ground precondition that
/// is false and its JSON pointer when there is one (else `null`).
#[derive(Serialize)]
pub struct FailureJson {
    pub step: usize,
    pub text: String,
    pub kind: String,
    pub literal: Option<String>,
    pub path: Option<String>,
    pub message: String,
}

impl From<&StepFailure> for FailureJson {
    fn from(f: &StepFailure) -> Self {
        FailureJson {
            step: f.step,
            text: f.text.clone(),
            kind: f.kind.to_string(),
            literal: f.literal.clone(),
            path: f.path.clone(),
            message: f.message.clone(),
        }
    }
}

/// The states of a checked plan: `initial` atoms, each step's `added` and `removed` atoms, and for
/// a model with derived predicates the derived atoms of each state (`[]` otherwise).
#[derive(Serialize)]
pub struct TraceJson {
    pub initial: Vec<String>,
    pub steps: Vec<pddl_forge::plan::Change>,
    pub derived: Vec<Vec<String>>,
}

impl From<&Trace> for TraceJson {
    fn from(t: &Trace) -> Self {
        TraceJson {
            initial: t.initial.clone(),
            steps: t.steps.clone(),
            derived: t.derived.clone(),
        }
    }
}

impl ValidateJson {
    pub fn new(v: &Validation) -> ValidateJson {
        if let Some(e) = &v.model_error {
            return ValidateJson::error(&format!("the plan cannot be checked: {e}"));
        }
        if let Some(st) = v.stopped {
            // A limit is never a verdict: nothing is said of the plan.
            return ValidateJson {
                stopped: Some(st),
                stop_message: Some(v.stop_message.clone()),
                error: None,
                ..ValidateJson::error("")
            };
        }
        let completed = v.failure.is_none();
        ValidateJson {
            schema_version: SCHEMA_VERSION,
            valid: Some(v.valid),
            steps_applied: Some(v.steps_applied),
            failure: v.failure.as_ref().map(Into::into),
            unsatisfied_goals: completed.then(|| v.unsatisfied_goals.clone()),
            cost: v.cost,
            stated_cost: v.stated_cost.map(Into::into),
            cost_mismatch: (completed || v.stated_cost.is_none()).then_some(v.cost_mismatch),
            trace: Some((&v.trace).into()),
            stopped: None,
            stop_message: None,
            error: None,
        }
    }

    pub fn error(message: &str) -> ValidateJson {
        ValidateJson {
            schema_version: SCHEMA_VERSION,
            valid: None,
            steps_applied: None,
            failure: None,
            unsatisfied_goals: None,
            cost: None,
            stated_cost: None,
            cost_mismatch: None,
            trace: None,
            stopped: None,
            stop_message: None,
            error: Some(message.to_string()),
        }
    }
}

/// `analyze --format json`: the analysis's verdict and findings, the plan and the planner's run.
/// When a limit stopped the analysis, its findings are `null` (not known), never `[]`.
#[derive(Serialize)]
pub struct AnalyzeJson {
    pub schema_version: u32,
    /// `valid`, `unused-actions`, `invalid-plan`, `goal-unreachable`, `relaxed-reachable` or
    /// `invalid-model`; `null` when the analysis stopped or the input was unusable.
    pub verdict: Option<Verdict>,
    pub verdict_text: Option<String>,
    /// What stopped the analysis (`timeout`, `memory-limit`, `cancelled`), and its message; `null`
    /// when it finished.
    pub analysis_stopped: Option<Status>,
    pub analysis_stop_message: Option<String>,
    pub unreachable_actions: Option<Vec<UnreachableAction>>,
    pub unreachable_goals: Option<Vec<GoalFinding>>,
    pub never_produced: Option<Vec<String>>,
    pub never_required: Option<Vec<String>>,
    pub dead_conditional_effects: Option<Vec<DeadEffect>>,
    /// Actions the plan does not use and the share of actions it uses; `null` without a plan.
    pub unused_actions: Option<Vec<String>>,
    pub involved_actions_rate: Option<f64>,
    /// The plan, validated on the model; `[]` when there is none.
    pub plan: Vec<String>,
    /// The plan's validation in words; `null` without a plan.
    pub plan_validation: Option<String>,
    /// Relaxed-reachable ground facts and actions.
    pub reachable_facts: Option<usize>,
    pub reachable_ground_actions: Option<usize>,
    /// The analysis's own diagnostics.
    pub diagnostics: Option<Vec<Diagnostic>>,
    /// Seconds of the analysis alone.
    pub analysis_seconds: Option<f64>,
    /// The planner's run.
    pub planner: PlannerJson,
    /// Seconds of the whole step (planning, validation, analysis); `null` when nothing ran.
    pub seconds_total: Option<f64>,
    /// Why the input could not be used; `null` when it could.
    pub error: Option<String>,
}

impl AnalyzeJson {
    pub fn new(r: &Step4Report) -> AnalyzeJson {
        let a: Option<&Analysis> = r.analysis.as_ref();
        let with_plan = a.filter(|a| a.plan.is_some());
        AnalyzeJson {
            schema_version: SCHEMA_VERSION,
            verdict: a.map(|a| a.verdict),
            verdict_text: a.map(|a| a.verdict_text.clone()),
            analysis_stopped: if a.is_some() {
                None
            } else {
                Some(r.analysis_stopped.unwrap_or(Status::Error))
            },
            analysis_stop_message: a.is_none().then(|| r.analysis_stop_message.clone()),
            unreachable_actions: a.map(|a| a.unreachable_actions.clone()),
            unreachable_goals: a.map(|a| a.unreachable_goals.clone()),
            never_produced: a.map(|a| a.never_produced.clone()),
            never_required: a.map(|a| a.never_required.clone()),
            dead_conditional_effects: a.map(|a| a.dead_conditional_effects.clone()),
            unused_actions: with_plan.map(|a| a.unused_actions.clone()),
            involved_actions_rate: with_plan.and_then(|a| a.involved_actions_rate),
            plan: step_texts(&r.outcome),
            plan_validation: a.and_then(|a| a.plan.clone()),
            reachable_facts: a.map(|a| a.reachable_facts),
            reachable_ground_actions: a.map(|a| a.reachable_ground_actions),
            diagnostics: a.map(|a| a.diagnostics.clone()),
            analysis_seconds: a.map(|a| a.seconds),
            planner: PlannerJson::of_step4(r),
            seconds_total: Some(r.seconds),
            error: None,
        }
    }

    pub fn unusable(planner: &str, message: &str) -> AnalyzeJson {
        AnalyzeJson {
            schema_version: SCHEMA_VERSION,
            verdict: None,
            verdict_text: None,
            analysis_stopped: None,
            analysis_stop_message: None,
            unreachable_actions: None,
            unreachable_goals: None,
            never_produced: None,
            never_required: None,
            dead_conditional_effects: None,
            unused_actions: None,
            involved_actions_rate: None,
            plan: Vec::new(),
            plan_validation: None,
            reachable_facts: None,
            reachable_ground_actions: None,
            diagnostics: None,
            analysis_seconds: None,
            planner: PlannerJson::unusable(planner, message),
            seconds_total: None,
            error: Some(message.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(v: &impl Serialize) -> Vec<String> {
        match serde_json::to_value(v).unwrap() {
            serde_json::Value::Object(m) => m.keys().cloned().collect(),
            other => panic!("not an object: {other}"),
        }
    }

    /// A validation a limit stopped has the fields of any other, its verdict and findings null.
    #[test]
    fn a_stopped_validation_has_the_one_schema_and_no_verdict() {
        let checked = Validation {
            valid: true,
            ..Validation::default()
        };
        let stopped = Validation {
            stopped: Some(Status::TimeLimit),
            stop_message: "time limit of 1.000 s reached".into(),
            ..Validation::default()
        };
        let (a, b) = (ValidateJson::new(&checked), ValidateJson::new(&stopped));
        assert_eq!(keys(&a), keys(&b));
        assert_eq!(keys(&a), keys(&ValidateJson::error("unusable")));
        assert_eq!(b.valid, None);
        assert!(b.trace.is_none() && b.failure.is_none() && b.unsatisfied_goals.is_none());
        assert_eq!(b.stopped, Some(Status::TimeLimit));
        assert!(b.error.is_none());
    }
}

/// `test --format json`: the cases in the manifest's order, and the tallies.
#[derive(Serialize)]
pub struct TestJson {
    pub schema_version: u32,
    /// The suite manifest as given.
    pub suite: String,
    /// Every case: `label`, `status` (`pass`, `fail`, `unknown`), `expect`, `evidence`; `[]` when
    /// the suite could not be run.
    pub cases: Vec<pddl_forge::behaviour::CaseResult>,
    pub passed: usize,
    pub failed: usize,
    pub unknown: usize,
    /// Why the suite could not be run (exit 2); `null` when it ran.
    pub error: Option<String>,
}

impl TestJson {
    pub fn new(suite: &std::path::Path, cases: Vec<pddl_forge::behaviour::CaseResult>) -> TestJson {
        use pddl_forge::behaviour::CaseStatus;
        let count = |s: CaseStatus| cases.iter().filter(|c| c.status == s).count();
        TestJson {
            schema_version: SCHEMA_VERSION,
            suite: suite.display().to_string(),
            passed: count(CaseStatus::Pass),
            failed: count(CaseStatus::Fail),
            unknown: count(CaseStatus::Unknown),
            cases,
            error: None,
        }
    }
    pub fn error(suite: &std::path::Path, why: &str) -> TestJson {
        TestJson {
            error: Some(why.to_string()),
            ..TestJson::new(suite, Vec::new())
        }
    }
}

/// `compare --format json`: the comparison's fields, and why the input could not be used.
#[derive(Serialize)]
pub struct CompareJson {
    pub schema_version: u32,
    #[serde(flatten)]
    pub comparison: pddl_forge::behaviour::Comparison,
    /// Why the inputs could not be used (exit 2, verdict `cannot-compare`); `null` otherwise.
    pub error: Option<String>,
}

impl CompareJson {
    pub fn new(
        comparison: pddl_forge::behaviour::Comparison,
        error: Option<String>,
    ) -> CompareJson {
        CompareJson {
            schema_version: SCHEMA_VERSION,
            comparison,
            error,
        }
    }
}
