//! What the behaviour stage steps through, computed off the UI thread: a failing case's plan on
//! the model it ran on, or a witness's steps on the model and on the reference, side by side
//! (`behaviour::stepping`). The case is read from the suite again; the reference from its files.

use super::behaviour_check::read_reference;
use crate::behaviour::stepping::{both_sides, one_side, SideBySide};
use crate::behaviour::{read_suite, Alignment, UnderTest};
use crate::model::Model;
use crate::plan::{Limits, PlanStep};
use std::path::Path;
use std::time::Duration;

/// How long replaying one side may take (as the step-4 pane's plan replay).
const REPLAY_LIMIT: Duration = Duration::from_secs(30);

/// What to step through.
#[derive(Clone, Debug, PartialEq)]
pub enum StageRequest {
    /// The case at `index` (0-based, in the manifest's order) of the suite at `suite`: its plan
    /// found (`plan`), else its plan file.
    Case {
        suite: String,
        index: usize,
        plan: Option<Vec<String>>,
    },
    /// A witness's steps (in the model's names) against the reference at `domain` (`problem`),
    /// with the alignment the comparison used (`None`: proposed again from the names).
    Witness {
        domain: String,
        problem: Option<String>,
        alignment: Option<Alignment>,
        plan: Vec<String>,
    },
    /// A witness's steps against an earlier model of the run (both on the model's problem), with
    /// the alignment the comparison used.
    Against {
        earlier: Box<Model>,
        alignment: Option<Alignment>,
        plan: Vec<String>,
    },
}

fn texts(steps: &[PlanStep]) -> Vec<String> {
    steps.iter().map(ToString::to_string).collect()
}

/// The states of `req` on `model` (the model the result was computed for). `Err` says why they
/// cannot be shown (a suite or reference that cannot be read now, a limit).
pub fn stage_states(model: &Model, req: &StageRequest) -> Result<SideBySide, String> {
    let limits = Limits::standard(REPLAY_LIMIT);
    match req {
        StageRequest::Case { suite, index, plan } => {
            let under = UnderTest::Model(Box::new(model.clone()));
            let s = read_suite(Path::new(suite), Some(&under)).map_err(|e| e.to_string())?;
            let case = s
                .cases
                .get(*index)
                .ok_or_else(|| format!("{suite} has no case {} now", index + 1))?;
            let steps = match (plan, &case.plan, case.expected_plans.first()) {
                (Some(p), _, _) => p.clone(),
                (None, Some((_, f)), _) => texts(&f.plan.steps),
                (None, None, Some((_, f))) => texts(&f.plan.steps),
                _ => return Err("this case has no plan to step through".into()),
            };
            one_side(&case.task.model, &steps, &limits)
        }
        StageRequest::Witness {
            domain,
            problem,
            alignment,
            plan,
        } => {
            let reference = read_reference(Path::new(domain), problem.as_deref().map(Path::new))?;
            let (aligned, has_problem) = (alignment.as_ref(), problem.is_some());
            both_sides(model, &reference, has_problem, aligned, plan, &limits)
        }
        StageRequest::Against {
            earlier,
            alignment,
            plan,
        } => both_sides(model, earlier, false, alignment.as_ref(), plan, &limits),
    }
}
