//! Running the cases of a suite within one time budget: the planner for `solvable` and
//! `unsolvable`, the validator for `valid`, `invalid` and every expected plan, the behavioural
//! comparison for `reference`. Each case passes, fails or is unknown (a limit stopped it, the time
//! budget was spent before it, or the planner or the comparison could not decide), never a guess,
//! with its evidence.

use super::budget::Budget;
use super::evidence::{sentence, unknown};
pub use super::evidence::{CaseStatus, Evidence};
use super::suite::{Expect, SuiteCase};
use crate::plan::{solve_validated, validate_limited, Limits, Outcome, PlanFile, Validation};
use serde::Serialize;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub label: String,
    pub status: CaseStatus,
    pub expect: &'static str,
    pub evidence: Evidence,
}

fn steps_of(plan: &crate::plan::Plan) -> Vec<String> {
    plan.steps.iter().map(ToString::to_string).collect()
}

/// The evidence of one validation of a plan file.
fn validation_evidence(file: &Path, v: &Validation) -> Evidence {
    let mut e = Evidence {
        summary: v.summary(),
        plan_file: Some(file.display().to_string()),
        ..Evidence::default()
    };
    if v.stopped.is_some() {
        e.stopped = Some(v.stop_message.clone());
    }
    if let Some(f) = &v.failure {
        e.failing_step = Some(f.step);
        e.failing_action = Some(f.text.clone());
        e.failing_literal = f.literal.clone();
    }
    e.goals_left_false = v
        .unsatisfied_goals
        .iter()
        .map(|g| g.literal.clone())
        .collect();
    e
}

/// Validates a plan file on the case's model: its verdict (`None` when a limit stopped it) and
/// its evidence.
fn check_plan(
    case: &SuiteCase,
    file: &Path,
    plan: &PlanFile,
    limits: &Limits,
) -> (Option<bool>, Evidence) {
    let mut v = validate_limited(&case.task.model, &plan.plan, limits);
    v.check_stated_cost(plan.stated_cost);
    let verdict = if v.stopped.is_some() || v.model_error.is_some() {
        None
    } else {
        Some(v.valid)
    };
    (verdict, validation_evidence(file, &v))
}

/// Runs `cases` in order within one budget of `limits`' timeout: each case gets what the cases
/// before it left, a case that gets nothing is `unknown`. `each` sees every result as it comes.
/// Cancelling stops at the next case (the cases after it are not in the result).
pub fn run_cases(
    cases: &[SuiteCase],
    limits: &Limits,
    mut each: impl FnMut(&SuiteCase, &CaseResult),
) -> Vec<CaseResult> {
    let budget = Budget::new(limits);
    let mut out = Vec::with_capacity(cases.len());
    for case in cases {
        if limits.cancelled() {
            break;
        }
        let r = if budget.spent() {
            let (status, evidence) = unknown(budget.spent_message("this case"));
            CaseResult {
                label: case.label.clone(),
                status,
                expect: case.expect.word(),
                evidence,
            }
        } else {
            run_case(case, &budget.limits())
        };
        each(case, &r);
        out.push(r);
    }
    out
}

/// Runs `case` under `limits` (all of them its own).
pub fn run_case(case: &SuiteCase, limits: &Limits) -> CaseResult {
    let (status, evidence) = match case.expect {
        Expect::Solvable | Expect::Unsolvable => planned(case, limits),
        Expect::Reference => super::reference_case::compared(case, limits),
        Expect::Valid | Expect::Invalid => {
            let (file, plan) = case
                .plan
                .as_ref()
                .expect("the suite reader requires a plan");
            let (verdict, mut e) = check_plan(case, file, plan, limits);
            let status = match (verdict, case.expect) {
                (None, _) => CaseStatus::Unknown,
                (Some(true), Expect::Valid) => CaseStatus::Pass,
                (Some(false), Expect::Valid) => CaseStatus::Fail,
                (Some(true), _) => {
                    e.summary = format!("{} The case expects it to fail.", sentence(&e.summary));
                    CaseStatus::Fail
                }
                (Some(false), _) => match case.fails_at {
                    None => CaseStatus::Pass,
                    Some(n) if e.failing_step == Some(n) => CaseStatus::Pass,
                    Some(n) => {
                        e.summary = format!(
                            "{} The case expects step {n} to fail{}.",
                            sentence(&e.summary),
                            if e.failing_step.is_none() {
                                ", but every step applies"
                            } else {
                                ""
                            }
                        );
                        CaseStatus::Fail
                    }
                },
            };
            (status, e)
        }
        Expect::ExpectedPlans => (CaseStatus::Pass, Evidence::default()),
    };
    let (status, evidence) = expected_plans(case, limits, status, evidence);
    CaseResult {
        label: case.label.clone(),
        status,
        expect: case.expect.word(),
        evidence,
    }
}

/// `solvable` and `unsolvable`: the built-in planner, its plan validated on the model.
fn planned(case: &SuiteCase, limits: &Limits) -> (CaseStatus, Evidence) {
    let (report, validation) = solve_validated(&case.task.model, limits);
    let want_plan = case.expect == Expect::Solvable;
    match (&report.outcome, validation) {
        (Outcome::Solved(plan), Some(Ok(v))) if v.valid => {
            let e = Evidence {
                summary: format!(
                    "The planner found a plan of {} that validates on the model.",
                    crate::plan::steps(plan.steps.len())
                ),
                plan: Some(steps_of(plan)),
                ..Evidence::default()
            };
            (
                if want_plan {
                    CaseStatus::Pass
                } else {
                    CaseStatus::Fail
                },
                e,
            )
        }
        (Outcome::Unsolvable(why), _) => {
            let e = Evidence {
                summary: format!("Proved that no plan exists: {why}"),
                ..Evidence::default()
            };
            (
                if want_plan {
                    CaseStatus::Fail
                } else {
                    CaseStatus::Pass
                },
                e,
            )
        }
        (Outcome::Solved(_), Some(Err(stop))) => unknown(stop.message()),
        (Outcome::Solved(_), _) => unknown(
            "the planner's plan does not validate on the model (a planner fault; please report it)"
                .into(),
        ),
        (other, _) => unknown(other.message()),
    }
}

/// Every expected plan must validate: the first that does not fails the case (a limit makes a
/// passing case unknown).
fn expected_plans(
    case: &SuiteCase,
    limits: &Limits,
    status: CaseStatus,
    evidence: Evidence,
) -> (CaseStatus, Evidence) {
    if status == CaseStatus::Fail {
        return (status, evidence);
    }
    let mut checked = 0;
    for (file, plan) in &case.expected_plans {
        let (verdict, mut e) = check_plan(case, file, plan, limits);
        match verdict {
            Some(true) => checked += 1,
            Some(false) => {
                e.summary = format!("The expected plan {}: {}", file.display(), e.summary);
                return (CaseStatus::Fail, e);
            }
            None => return (CaseStatus::Unknown, e),
        }
    }
    if case.expect == Expect::ExpectedPlans {
        let e = Evidence {
            summary: format!("{} expected plan(s) validate on the model.", checked),
            ..Evidence::default()
        };
        return (status, e);
    }
    (status, evidence)
}
