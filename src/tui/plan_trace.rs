//! The states a step-4 plan passes through, for stepping through it in the step-4 pane: computed
//! off the UI thread (the shell runs it on a blocking thread when the app asks with
//! `Effect::TracePlan`) and answered as `Msg::PlanTraced`.

use crate::model::Model;
use crate::plan::{Limits, Trace};
use std::time::Duration;

/// The states of the current model's plan, for stepping through it.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum PlanTrace {
    /// Not asked for (no step selected since the plan came, or the plan did not parse).
    #[default]
    NotAsked,
    /// Asked for with this request id: the answer is `Msg::PlanTraced`.
    Asked(u64),
    Ready(Box<Trace>),
}

/// How long replaying a plan may take: the limits of a step 4 run (one step of a plan may add
/// millions of atoms).
const REPLAY_LIMIT: Duration = Duration::from_secs(30);

/// The trace of `plan` (one action per entry, as step 4 found it) on `model`: `None` when the plan
/// does not parse; a simulation that was stopped leaves the trace empty.
pub fn plan_trace(model: &Model, plan: &[String]) -> Option<Trace> {
    let plan = crate::plan::parse_plan(&plan.join("\n")).ok()?;
    let limits = Limits::standard(REPLAY_LIMIT);
    Some(crate::plan::validate_limited(model, &plan, &limits).trace)
}
