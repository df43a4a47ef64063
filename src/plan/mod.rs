//! Step 4 of the pipeline: planning, plan validation and reachability analysis over the core `Model`.
//!
//! - [`solve`]: the built-in satisficing planner (grounding by relaxed reachability, greedy best-first
//!   search with the FF heuristic and preferred operators). The search ignores action costs and plan
//!   length optimality: it returns *a* plan, not a cheapest or shortest one.
//! - [`validate`]: simulates a plan step by step on the lifted model, with a state trace;
//!   [`plan_cost`] is a plan's cost as Fast Downward counts it.
//! - [`analyze`]: the paper's reachability analysis (unreachable actions with reasons, unreachable
//!   goals, never produced / never required predicates, unused actions of a plan) as `Diagnostic`s;
//!   beyond STRIPS on the normalised task (`analysis_adl`, `relaxed`), with conditional effects
//!   that never fire.
//! - [`fast_downward`]: the real Fast Downward planner as a subprocess on PDDL files.
//! - [`step4`]: planning (either planner) and the analysis over one grounding, under one set of
//!   [`Limits`]: what the command line, the engine and the TUI run.

pub mod analysis;
mod analysis_adl;
mod analysis_adl_reasons;
mod analysis_report;
mod axioms;
pub mod beyond;
mod complement;
mod cost_terms;
mod estimate;
mod expansion;
pub mod fast_downward;
mod ground;
mod guard;
mod heuristic;
mod landmarks;
mod mutex;
mod normalize;
mod orderings;
mod packing;
mod plan_text;
mod relaxed;
mod search;
mod step4;
mod store;
mod subprocess;
mod task;
mod trace;
mod universal;
pub mod validate;
mod validate_adl;
mod validate_derive;
mod validate_store;

pub use analysis::{
    analyze, Analysis, DeadEffect, GoalFinding, Reason, UnreachableAction, Verdict,
};
pub use plan_text::{
    parse_plan, parse_plan_file, plan_text, CostKind, Plan, PlanCost, PlanFile, PlanParseError,
    PlanStep, StatedCost,
};
pub use step4::{step4, Planner, Step4Report};
pub use trace::{Change, Trace};
pub use validate::{
    plan_cost, validate, validate_limited, validate_within, CostError, StepFailure,
    UnsatisfiedGoal, Validation,
};

pub(crate) use guard::Guard;

use crate::model::Model;
use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize, Serializer};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A plan's length in words: `1 step`, `9 steps`.
pub fn steps(n: usize) -> String {
    if n == 1 {
        "1 step".into()
    } else {
        format!("{n} steps")
    }
}

/// Resource limits of one planner run. `None` everywhere = unlimited.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// Wall-clock limit for the whole run (grounding and search; with [`step4`] also the plan's
    /// validation and the analysis).
    pub timeout: Option<Duration>,
    /// Bound on the memory a run may take: for the built-in planner, the analysis and the plan
    /// validation, the growth of the process's resident memory during the run (plus estimates that
    /// refuse early, e.g. an action schema with too many ground instances); for Fast Downward its
    /// `--overall-memory-limit`.
    pub max_memory_bytes: Option<usize>,
    /// Set to `true` from another thread to stop the run as soon as possible.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// The memory bound every front end uses by default (see [`Limits::max_memory_bytes`]).
pub const DEFAULT_MEMORY_LIMIT: usize = 2 << 30;

impl Limits {
    pub fn with_timeout(timeout: Duration) -> Limits {
        Limits {
            timeout: Some(timeout),
            ..Limits::default()
        }
    }

    /// A time limit with the default memory bound: what the command line, the engine and the TUI use.
    pub fn standard(timeout: Duration) -> Limits {
        Limits {
            max_memory_bytes: Some(DEFAULT_MEMORY_LIMIT),
            ..Limits::with_timeout(timeout)
        }
    }
}

/// How a planner run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A plan was found.
    Solved(Plan),
    /// Proven that no plan exists (with the reason).
    Unsolvable(String),
    /// The wall-clock limit stopped the run (which part, and the limit).
    TimeLimit(String),
    /// The memory limit stopped the run (the process's growth, an estimate made before an
    /// allocation, or Fast Downward's own memory limit; the message says which).
    MemoryLimit(String),
    /// The cancel flag stopped the run.
    Cancelled,
    /// The model uses something this planner cannot handle, or is invalid (named in the message).
    Unsupported(String),
    /// The planner failed (e.g. Fast Downward could not be run, or returned an invalid plan).
    Error(String),
}

/// The kind of an [`Outcome`] (or of whatever stopped the analysis), as a stable word.
///
/// JSON words: `solved`, `unsolvable`, `timeout` (the time limit; the word older versions used for
/// every limit), `memory-limit`, `cancelled`, `unsupported`, `error`. Deserialisation accepts exactly
/// these words; any other word becomes [`Status::Error`] (so a file written by a newer version with a
/// word this one does not know still loads).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Status {
    #[serde(rename = "solved")]
    Solved,
    #[serde(rename = "unsolvable")]
    Unsolvable,
    #[serde(rename = "timeout")]
    TimeLimit,
    #[serde(rename = "memory-limit")]
    MemoryLimit,
    #[serde(rename = "cancelled")]
    Cancelled,
    #[serde(rename = "unsupported")]
    Unsupported,
    #[serde(rename = "error", other)]
    #[default]
    Error,
}

impl Status {
    /// The JSON word.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Unsolvable => "unsolvable",
            Status::TimeLimit => "timeout",
            Status::MemoryLimit => "memory-limit",
            Status::Cancelled => "cancelled",
            Status::Unsupported => "unsupported",
            Status::Error => "error",
        }
    }
    /// A time limit, a memory limit or a cancel.
    pub fn is_limit(self) -> bool {
        matches!(
            self,
            Status::TimeLimit | Status::MemoryLimit | Status::Cancelled
        )
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Outcome {
    /// The outcome's kind; its JSON word is `status().as_str()`.
    pub fn status(&self) -> Status {
        match self {
            Outcome::Solved(_) => Status::Solved,
            Outcome::Unsolvable(_) => Status::Unsolvable,
            Outcome::TimeLimit(_) => Status::TimeLimit,
            Outcome::MemoryLimit(_) => Status::MemoryLimit,
            Outcome::Cancelled => Status::Cancelled,
            Outcome::Unsupported(_) => Status::Unsupported,
            Outcome::Error(_) => Status::Error,
        }
    }
    /// The explanation (for a solved outcome: the plan length).
    pub fn message(&self) -> String {
        match self {
            Outcome::Solved(p) => format!("plan found with {}", steps(p.steps.len())),
            Outcome::Cancelled => "cancelled".to_string(),
            Outcome::Unsolvable(m)
            | Outcome::TimeLimit(m)
            | Outcome::MemoryLimit(m)
            | Outcome::Unsupported(m)
            | Outcome::Error(m) => m.clone(),
        }
    }
    pub fn plan(&self) -> Option<&Plan> {
        match self {
            Outcome::Solved(p) => Some(p),
            _ => None,
        }
    }
}

impl Serialize for Outcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Outcome", 3)?;
        st.serialize_field("status", &self.status())?;
        st.serialize_field("message", &self.message())?;
        if let Outcome::Solved(p) = self {
            st.serialize_field("plan", p)?;
        }
        st.end()
    }
}

/// Which limit stopped a run: what [`Guard`] and the Fast Downward runner report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum StopReason {
    TimeLimit(String),
    MemoryLimit(String),
    Cancelled,
}

impl StopReason {
    pub(crate) fn status(&self) -> Status {
        match self {
            StopReason::TimeLimit(_) => Status::TimeLimit,
            StopReason::MemoryLimit(_) => Status::MemoryLimit,
            StopReason::Cancelled => Status::Cancelled,
        }
    }
    pub(crate) fn message(&self) -> String {
        match self {
            StopReason::TimeLimit(m) | StopReason::MemoryLimit(m) => m.clone(),
            StopReason::Cancelled => "cancelled".to_string(),
        }
    }
    pub(crate) fn into_outcome(self) -> Outcome {
        match self {
            StopReason::TimeLimit(m) => Outcome::TimeLimit(m),
            StopReason::MemoryLimit(m) => Outcome::MemoryLimit(m),
            StopReason::Cancelled => Outcome::Cancelled,
        }
    }
}

/// The result of one planner run with its statistics.
#[derive(Clone, Debug, Serialize)]
pub struct PlanReport {
    /// `built-in` or `fast-downward`.
    pub planner: String,
    #[serde(flatten)]
    pub outcome: Outcome,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
    /// States expanded by the search.
    pub expanded: usize,
    /// States generated by the search.
    pub generated: usize,
    /// Ground facts and actions after grounding (built-in planner; 0 when unknown).
    pub facts: usize,
    pub ground_actions: usize,
    /// The planner's output (Fast Downward), last part only.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub log: String,
    /// The cost line of the planner's plan file (Fast Downward's `sas_plan`), when it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stated_cost: Option<StatedCost>,
}

impl PlanReport {
    pub(crate) fn new(planner: &str, outcome: Outcome, started: Instant) -> PlanReport {
        PlanReport {
            planner: planner.to_string(),
            outcome,
            seconds: started.elapsed().as_secs_f64(),
            expanded: 0,
            generated: 0,
            facts: 0,
            ground_actions: 0,
            log: String::new(),
            stated_cost: None,
        }
    }
}

/// Solves the model's problem with the built-in planner. Satisficing: action costs are ignored and the
/// plan is not guaranteed to be shortest.
pub fn solve(model: &Model, limits: &Limits) -> PlanReport {
    solve_then(model, limits, |_, _, _| ()).0
}

/// [`solve`], then a found plan validated on the model within what is left of the same limits (the
/// `plan` command's guard: a plan that does not validate is never reported solved). A STRIPS
/// model's plan is simulated over the task the planner compiled. `None` without a plan; `Err` is
/// the outcome when a limit stops the validation.
pub fn solve_validated(
    model: &Model,
    limits: &Limits,
) -> (PlanReport, Option<Result<Validation, Outcome>>) {
    let (report, v) = solve_then(model, limits, |task, plan, guard| {
        validate::validate_guarded_on(model, Some(task), plan, guard, false)
            .map_err(validate::stopped_validating)
    });
    (report, v)
}

/// The built-in planner's run, then `then` on its plan (with the task and the run's guard).
fn solve_then<T>(
    model: &Model,
    limits: &Limits,
    then: impl FnOnce(&task::Task, &Plan, &mut Guard) -> T,
) -> (PlanReport, Option<T>) {
    let started = Instant::now();
    let mut guard = Guard::new(limits, started);
    // Freed on a thread of its own: millions of atoms take a while to free.
    let task = match task::Task::compile_for_search(model, &guard) {
        Ok(t) => guard::Later::new(t),
        Err(e) => {
            let outcome = match e {
                task::NotCompiled::Refused(e) => Outcome::Unsupported(e),
                task::NotCompiled::Stopped(stop) => stop.into_outcome(),
            };
            return (PlanReport::new("built-in", outcome, started), None);
        }
    };
    let grounded = match ground::ground(&task, &mut guard) {
        Ok(g) => g,
        Err(stop) => {
            return (
                PlanReport::new("built-in", stop.into_outcome(), started),
                None,
            )
        }
    };
    let mut report = search::search(&task, &grounded, &mut guard);
    guard::drop_later(grounded);
    report.seconds = started.elapsed().as_secs_f64();
    let after = match &report.outcome {
        Outcome::Solved(p) => Some(then(&task, p, &mut guard)),
        _ => None,
    };
    (report, after)
}
