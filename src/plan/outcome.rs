//! How a planner run ended ([`Outcome`], its [`Status`] word, the [`StopReason`] of a limit) and
//! the [`PlanReport`] of one run with its statistics.

use super::construct::Construct;
use super::plan_text::{steps, Plan, StatedCost};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize, Serializer};
use std::time::Instant;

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

/// Which limit stopped a run: what [`super::guard::Guard`] and the Fast Downward runner report.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum StopReason {
    TimeLimit(String),
    MemoryLimit(String),
    /// A memory limit foreseen: an action schema's ground instances cannot fit.
    TooManyInstances(Box<TooManyInstances>),
    Cancelled,
}

/// An action schema (or rule) whose ground instances provably exceed the memory limit
/// (`estimate.rs`), named in the user's terms.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TooManyInstances {
    pub what: Construct,
    /// The lower bound on its instances, and the upper bound after static preconditions.
    pub at_least: f64,
    pub upper: f64,
    /// Its parameters, and their object counts (`40 x 40`).
    pub params: usize,
    pub objects: String,
    /// Bytes per instance; the lower bound's bytes and the limit, in words (`2048 MiB`).
    pub each: usize,
    pub bytes: String,
    pub limit: String,
}

impl std::fmt::Display for TooManyInstances {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} has at least {:.1e} ground instances (about {:.1e} in all: {} \
             parameters over {} objects, after static preconditions), at least {} at {} bytes \
             each: more than the memory limit of {}; give its parameters narrower types or fewer objects",
            self.what,
            self.at_least,
            self.upper,
            self.params,
            self.objects,
            self.bytes,
            self.each,
            self.limit
        )
    }
}

impl StopReason {
    pub(crate) fn status(&self) -> Status {
        match self {
            StopReason::TimeLimit(_) => Status::TimeLimit,
            StopReason::MemoryLimit(_) | StopReason::TooManyInstances(_) => Status::MemoryLimit,
            StopReason::Cancelled => Status::Cancelled,
        }
    }
    pub(crate) fn message(&self) -> String {
        match self {
            StopReason::TimeLimit(m) | StopReason::MemoryLimit(m) => m.clone(),
            StopReason::TooManyInstances(t) => t.to_string(),
            StopReason::Cancelled => "cancelled".to_string(),
        }
    }
    pub(crate) fn into_outcome(self) -> Outcome {
        match self {
            StopReason::TimeLimit(m) => Outcome::TimeLimit(m),
            StopReason::MemoryLimit(m) => Outcome::MemoryLimit(m),
            StopReason::TooManyInstances(t) => Outcome::MemoryLimit(t.to_string()),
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
