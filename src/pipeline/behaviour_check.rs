//! A behaviour test suite run on the model of an iteration, as the journal keeps it (the suite's
//! path, each case's verdict and evidence, the counts), and the words a prompt, a progress line or
//! a report says about it.

use crate::behaviour::{read_suite, run_case, CaseStatus, Evidence, UnderTest};
use crate::model::Model;
use crate::plan::Limits;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One case's verdict, as journaled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseLine {
    pub label: String,
    pub status: CaseStatus,
    /// What the case expects: `solvable`, `unsolvable`, `valid`, `invalid` or `expected-plans`.
    pub expect: String,
    pub evidence: Evidence,
}

/// The suite's verdicts on one model. Bound to that model by the step-4 summary that holds it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BehaviourSummary {
    /// The manifest, as the run was given it (absolute).
    pub suite: String,
    /// Why no case ran: the manifest or a file it names could not be read or resolved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub cases: Vec<CaseLine>,
    pub passed: usize,
    pub failed: usize,
    pub unknown: usize,
}

impl BehaviourSummary {
    /// Every case ran and passed.
    pub fn all_pass(&self) -> bool {
        self.error.is_none() && self.failed == 0 && self.unknown == 0
    }

    /// The cases that failed (a limit is `unknown`, never a failure: it is not fed back).
    pub fn failing(&self) -> impl Iterator<Item = &CaseLine> {
        self.cases.iter().filter(|c| c.status == CaseStatus::Fail)
    }

    /// One line: `behaviour: 3 of 4 cases pass, 1 fails` (or why the suite did not run).
    pub fn verdict_line(&self) -> String {
        if let Some(e) = &self.error {
            return format!("behaviour: the suite could not be run: {e}");
        }
        let n = self.cases.len();
        let mut s = format!(
            "behaviour: {} of {n} case{} pass",
            self.passed,
            if n == 1 { "" } else { "s" }
        );
        if self.failed > 0 {
            s.push_str(&format!(
                ", {} fail{}",
                self.failed,
                if self.failed == 1 { "s" } else { "" }
            ));
        }
        if self.unknown > 0 {
            s.push_str(&format!(", {} unknown (a limit)", self.unknown));
        }
        s
    }
}

/// Runs the suite at `suite` on `model`: each case under `limits` (each gets the whole limit),
/// in the manifest's order. The manifest is read again each time, so an edited suite counts from
/// the next iteration on; a suite that cannot be read is a summary with its `error`, not a failure
/// of the model.
pub fn run_suite(model: &Model, suite: &Path, limits: &Limits) -> BehaviourSummary {
    let mut s = BehaviourSummary {
        suite: suite.display().to_string(),
        ..BehaviourSummary::default()
    };
    let under = UnderTest::Model(Box::new(model.clone()));
    let read = match read_suite(suite, Some(&under)) {
        Ok(r) => r,
        Err(e) => {
            s.error = Some(crate::text::sanitize_line(&e.to_string()).into_owned());
            return s;
        }
    };
    for case in &read.cases {
        if limits.cancelled() {
            break;
        }
        let r = run_case(case, limits);
        match r.status {
            CaseStatus::Pass => s.passed += 1,
            CaseStatus::Fail => s.failed += 1,
            CaseStatus::Unknown => s.unknown += 1,
        }
        s.cases.push(CaseLine {
            label: r.label,
            status: r.status,
            expect: r.expect.to_string(),
            evidence: r.evidence,
        });
    }
    s
}

/// The failing cases for the behaviour-feedback prompt: what each expects and what was found.
pub fn render_failing(b: &BehaviourSummary) -> String {
    let mut out = String::new();
    for (i, c) in b.failing().enumerate() {
        out.push_str(&format!(
            "{}. {} (expects {}): {}\n",
            i + 1,
            c.label,
            c.expect,
            c.evidence.summary
        ));
        let e = &c.evidence;
        if let (Some(step), Some(action)) = (e.failing_step, &e.failing_action) {
            out.push_str(&format!("   step {step} {action} fails"));
            if let Some(l) = &e.failing_literal {
                out.push_str(&format!(": {l} is false there"));
            }
            out.push('\n');
        }
        if !e.goals_left_false.is_empty() {
            out.push_str(&format!(
                "   goals left false: {}\n",
                e.goals_left_false.join(", ")
            ));
        }
        if let Some(plan) = &e.plan {
            out.push_str("   plan found:\n");
            for step in plan {
                out.push_str(&format!("     {step}\n"));
            }
        }
    }
    out
}
