//! Journal events: everything a run does, one JSON line each. The run's state is a fold over them
//! (`state::RunState::apply`), which is how a killed run resumes exactly where it stopped.

use crate::check::Edit;
use crate::diagnostic::Diagnostic;
use serde::{Deserialize, Serialize};

/// The LLM steps of the pipeline (each its own conversation with its own prompt).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Step {
    /// Step 1: goal → textual plan.
    Plan,
    /// Step 2: textual plan → JSON model.
    Model,
    /// Step 3.2: correction of the consistency errors.
    Correct,
    /// Step 4 feedback (our extension): correction of reachability findings.
    Feedback,
}

impl Step {
    pub fn label(self) -> &'static str {
        match self {
            Step::Plan => "step 1: textual plan",
            Step::Model => "step 2: JSON model",
            Step::Correct => "step 3: correction",
            Step::Feedback => "step 4: reachability feedback",
        }
    }
    pub fn prompt_step(self) -> crate::llm::prompt::Step {
        use crate::llm::prompt::Step as P;
        match self {
            Step::Plan => P::Plan,
            Step::Model => P::Model,
            Step::Correct => P::Correct,
            Step::Feedback => P::Feedback,
        }
    }
}

/// Where a proposed model came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// An LLM reply (step 2, 3 or 4).
    Llm,
    /// Deterministic repairs applied to the current model.
    Repair,
    /// A human's edit.
    Edit,
    /// Opened from a file (no LLM).
    Opened,
}

/// What a reviewer decided about a proposal.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "decision", rename_all = "snake_case")]
pub enum Verdict {
    Accept,
    /// Keep the previous model; optionally ask the LLM again, with a note added to the prompt.
    Reject {
        note: Option<String>,
        ask_again: bool,
    },
}

/// A compact, replayable summary of step 4 (planner + reachability analysis).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    pub planner: String,
    pub status: String,
    pub message: String,
    pub plan: Vec<String>,
    pub seconds: f64,
    pub verdict: String,
    pub verdict_text: String,
    pub goal_reachable: bool,
    pub involved_actions_rate: Option<f64>,
    pub unused_actions: Vec<String>,
    pub unreachable_actions: Vec<String>,
    pub unreachable_goals: Vec<String>,
    /// Findings phrased for an LLM (fed back with `--reachability-feedback`).
    pub findings: Vec<Diagnostic>,
}

impl PlanSummary {
    /// True when step 4 found something worth feeding back to the LLM.
    pub fn has_findings(&self) -> bool {
        !self.goal_reachable
            || !self.unused_actions.is_empty()
            || !self.unreachable_actions.is_empty()
    }
}

/// One journal line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    RunStarted {
        version: String,
        goal: String,
        scenario: Option<String>,
        provider: String,
        model: String,
        max_iterations: usize,
        repairs: bool,
        reachability_feedback: bool,
    },
    /// A prompt went to the LLM (the text, so a run can be audited).
    PromptSent {
        step: Step,
        iteration: usize,
        prompt: String,
    },
    ResponseReceived {
        step: Step,
        iteration: usize,
        text: String,
        input_tokens: u64,
        output_tokens: u64,
        seconds: f64,
        attempts: u32,
    },
    LlmFailed {
        step: Step,
        iteration: usize,
        error: String,
        seconds: f64,
    },
    /// The step-1 text proposed by the LLM (or typed by a human: `edited`).
    PlanTextProposed {
        text: String,
        edited: bool,
    },
    PlanTextAccepted {
        text: String,
        edited: bool,
    },
    /// A model was proposed. `model` is the canonical JSON (absent when the reply could not be read,
    /// then `raw` holds the reply, capped). `diagnostics` are the checker's findings for it.
    ModelProposed {
        iteration: usize,
        origin: Origin,
        model: Option<String>,
        raw: Option<String>,
        diagnostics: Vec<Diagnostic>,
        #[serde(default)]
        edits: Vec<Edit>,
    },
    Decided {
        iteration: usize,
        verdict: Verdict,
        by: String,
    },
    /// Deterministic repairs were tried on the current model and found nothing to change.
    NothingToRepair {
        iteration: usize,
    },
    /// Step 4 ran on the current model.
    Planned {
        summary: PlanSummary,
    },
    RunFinished {
        completed: bool,
        reason: String,
    },
    /// The session was resumed by a new process with work left to do. A run that had stopped on an
    /// LLM failure is reopened: the failed call stays in the journal above, and the same step is asked
    /// again as a new attempt. A run that finished for any other reason is never resumed.
    Resumed {
        version: String,
    },
}
