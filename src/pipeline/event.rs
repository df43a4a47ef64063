//! Journal events: everything a run does, one JSON line each. The run's state is a fold over them
//! (`state::RunState::apply`), which is how a killed run resumes exactly where it stopped.

use crate::check::Edit;
use crate::diagnostic::Diagnostic;
use crate::digest::Fingerprint;
use crate::llm::ProviderKind;
use crate::planner_kind::PlannerKind;
use serde::{Deserialize, Serialize};

/// The LLM steps of the pipeline (each its own conversation with its own prompt), journaled as
/// `plan`, `model`, `correct` and `feedback`.
pub use crate::llm::prompt::Step;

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

/// Who made a journaled decision (a review, a roll back, a continue).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actor {
    /// A human, through the TUI's commands.
    Human,
    /// The headless engine, which accepts every proposal.
    Auto,
    /// Opening a model from a file (it becomes the accepted model).
    Open,
}

impl Actor {
    /// `human`, `auto` or `open`, as journaled.
    pub fn as_str(self) -> &'static str {
        match self {
            Actor::Human => "human",
            Actor::Auto => "auto",
            Actor::Open => "open",
        }
    }
}

impl std::fmt::Display for Actor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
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

impl Verdict {
    /// A rejection that keeps the previous model and asks nothing again, with no note.
    pub const KEEP_PREVIOUS: Verdict = Verdict::Reject {
        note: None,
        ask_again: false,
    };
}

/// Why an LLM call failed, as far as what to do next depends on it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// Anything a retry or a resume may get past (network, provider, timeouts).
    #[default]
    Other,
    /// The provider refused the credentials (HTTP 401/403): the API key must be fixed first.
    Auth,
}

impl FailureKind {
    pub fn is_other(&self) -> bool {
        *self == FailureKind::Other
    }
}

/// A compact, replayable summary of step 4 (planner + reachability analysis).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    pub planner: PlannerKind,
    /// How step 4 ended (time limit, memory limit and cancel kept apart; older journals' `timeout`
    /// reads as the time limit).
    pub status: crate::plan::Status,
    pub message: String,
    pub plan: Vec<String>,
    /// The plan's cost on the model ([`crate::plan::plan_cost`]); `None` without a plan, when it
    /// cannot be computed, and in journals older than costs (the writers then compute it again).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<crate::plan::PlanCost>,
    /// With improvement (the TUI's default, `run --improve`): every plan step 4 found in order
    /// (length, cost, weight, seconds; not the plans) and which one `plan` is. Absent without it
    /// and in older journals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub improvement: Option<crate::plan::Improvement>,
    pub seconds: f64,
    /// The analysis's verdict; `None` (journaled as `""`) when the analysis gave none.
    #[serde(with = "verdict_or_empty")]
    pub verdict: Option<crate::plan::Verdict>,
    pub verdict_text: String,
    /// Whether the goal can be reached, only as far as step 4 proved it: `Some(true)` a plan that
    /// validates on the model, `Some(false)` a proof that none exists (the planner's exhaustive
    /// search, or a goal the analysis finds unreachable even with deletes ignored), `None` unknown
    /// (a limit, a cancel, an unsupported model or a planner error came first). Older journals
    /// wrote a boolean meaning "a plan was found"; the fold derives the value again
    /// ([`PlanSummary::proved_goal`]), so their `false` after a limit reads as unknown.
    #[serde(default)]
    pub goal_reachable: Option<bool>,
    pub involved_actions_rate: Option<f64>,
    pub unused_actions: Vec<String>,
    pub unreachable_actions: Vec<String>,
    pub unreachable_goals: Vec<String>,
    /// Findings phrased for an LLM (fed back with `--reachability-feedback`).
    pub findings: Vec<Diagnostic>,
    /// The fingerprint of the model this was computed for. `None` (journaled as `""`) in journals
    /// older than fingerprints: the fold then binds it to the model current at that point, which is
    /// what those versions planned on.
    #[serde(default, with = "crate::digest::or_empty")]
    pub fingerprint: Option<Fingerprint>,
    /// The timeline index of that model (what the screens call its iteration), when known.
    #[serde(default)]
    pub model_at: Option<usize>,
    /// The process stopped while this step 4 ran (journaled on resume): not a verdict, so the run
    /// plans again.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// The run's behaviour test suite (`--tests`) on the same model, run after step 4 by the same
    /// job under the same limits; `None` without a suite, and for a step 4 that did not finish.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub behaviour: Option<Box<super::behaviour_check::BehaviourSummary>>,
    /// The behavioural diff of the same model against the run's reference domain (`--reference`),
    /// run after the suite by the same job; `None` without a reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Box<super::behaviour_check::ReferenceCheck>>,
    /// What this model changes in behaviour: its comparison with the previous accepted consistent
    /// model (bound to that model's fingerprint too), run after the reference by the same job in
    /// a run with a suite or a reference; `None` for the first such model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub previous: Option<Box<super::behaviour_change::PreviousCheck>>,
}

/// A verdict journaled as its word, none as `""` (what journals have always held).
mod verdict_or_empty {
    use crate::plan::Verdict;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<Verdict>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => v.serialize(s),
            None => s.serialize_str(""),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Verdict>, D::Error> {
        let word = String::deserialize(d)?;
        if word.is_empty() {
            return Ok(None);
        }
        Verdict::deserialize(serde::de::value::StrDeserializer::<D::Error>::new(&word)).map(Some)
    }
}

impl PlanSummary {
    /// What step 4 proved about the goal, from how it ended: a solved outcome (its plan validated)
    /// proves it reachable; an unsolvable one, or the analysis's `goal-unreachable`, proves it
    /// unreachable; anything else (a limit, a cancel, unsupported, an error) proves nothing.
    pub fn proved_goal(&self) -> Option<bool> {
        match self.status {
            crate::plan::Status::Solved => Some(true),
            crate::plan::Status::Unsolvable => Some(false),
            _ if self.verdict == Some(crate::plan::Verdict::GoalUnreachable) => Some(false),
            _ => None,
        }
    }

    /// The goal's verdict in words: `reachable`, `unreachable` or `unknown`.
    pub fn goal_word(&self) -> &'static str {
        goal_word(self.goal_reachable)
    }

    /// True when step 4 proved something worth feeding back to the LLM: an unreachable goal,
    /// unreachable or unused actions. A limit that stopped step 4 is no finding.
    pub fn has_findings(&self) -> bool {
        self.goal_reachable == Some(false)
            || !self.unused_actions.is_empty()
            || !self.unreachable_actions.is_empty()
    }
}

/// `reachable`, `unreachable` or `unknown` for a goal verdict ([`PlanSummary::goal_reachable`]).
pub fn goal_word(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "reachable",
        Some(false) => "unreachable",
        None => "unknown",
    }
}

/// One file of an export, with the SHA-256 of what was written.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExportedFile {
    pub name: String,
    pub sha256: String,
    pub bytes: u64,
}

/// One journal line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    RunStarted {
        version: String,
        goal: String,
        scenario: Option<String>,
        provider: ProviderKind,
        model: String,
        max_iterations: usize,
        repairs: bool,
        reachability_feedback: bool,
        /// The provider's API root (absent for the demo provider and in older journals). With
        /// `provider`, `model` and `scenario` it is how the run was made: a resume uses the same
        /// (never the API key, which is not recorded anywhere).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        base_url: Option<String>,
        /// The behaviour test suite run on every consistent model (`--tests`, absolute), absent
        /// without one and in older journals; a resume keeps it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tests: Option<String>,
        /// The reference domain (and problem) every consistent model is compared with
        /// (`--reference`, absolute), absent without one and in older journals; a resume keeps it.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        reference: Vec<String>,
        /// The alignment file of that comparison (`--align`, absolute), absent without one and in
        /// older journals; a resume keeps it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        align: Option<String>,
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
        /// As the provider reported them; `null` when it did not (older journals wrote 0 then).
        input_tokens: Option<u64>,
        output_tokens: Option<u64>,
        seconds: f64,
        attempts: u32,
        /// The reply went over the size cap of this many bytes: `text` is what arrived up to it.
        /// Such a reply is never used as it is; it is fed back as an error.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cut_off_at: Option<usize>,
    },
    LlmFailed {
        step: Step,
        iteration: usize,
        error: String,
        seconds: f64,
        /// Absent in older journals and for every failure but a refused API key.
        #[serde(default, skip_serializing_if = "FailureKind::is_other")]
        kind: FailureKind,
    },
    /// A human cancelled the LLM call of this step while it ran (the TUI's `Esc`): its request was
    /// aborted and nothing it sent is kept. The run stops there; a resume (the TUI's `r`) asks the
    /// same step again.
    LlmCancelled {
        step: Step,
        iteration: usize,
        seconds: f64,
        by: Actor,
    },
    /// The step-1 text proposed by the LLM (or typed by a human: `edited`). With `unusable` (an
    /// empty reply, or one cut off at the size cap) it is no proposal: the reason is fed back and
    /// step 1 is asked again, at most the iteration limit's number of times.
    PlanTextProposed {
        text: String,
        edited: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        unusable: Option<String>,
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
        by: Actor,
    },
    /// Deterministic repairs were tried on the current model and found nothing to change.
    NothingToRepair {
        iteration: usize,
    },
    /// A human rolled the current model back to an earlier proposal of the timeline (its index).
    /// A proposal waiting for review at that moment is rejected first (its own `decided` line).
    RolledBack {
        to: usize,
        by: Actor,
    },
    /// A finished run was reopened for more correction iterations (the TUI's `c`), up to this limit.
    Continued {
        max_iterations: usize,
        by: Actor,
    },
    /// Step 4 started on the model with this fingerprint.
    Step4Started {
        job: u64,
        planner: PlannerKind,
        timeout_seconds: f64,
        memory_bytes: Option<u64>,
        fingerprint: Fingerprint,
    },
    /// Step 4 finished (solved, no plan, a limit, cancelled); `summary.fingerprint` names its model.
    Planned {
        #[serde(default)]
        job: Option<u64>,
        summary: PlanSummary,
    },
    /// An export to a directory chosen by a human (TUI) is about to be written: these files, with
    /// the SHA-256 of each. An `exported` line follows when all of them were; without one, the write
    /// stopped, and a resume checks what it left in the directory.
    ExportStarted {
        dir: String,
        files: Vec<ExportedFile>,
        /// `None` (journaled as `""`): no model was current.
        #[serde(with = "crate::digest::or_empty")]
        fingerprint: Option<Fingerprint>,
    },
    /// The run's files were written to a directory chosen by a human (TUI export).
    Exported {
        dir: String,
        files: Vec<ExportedFile>,
        /// The fingerprint of the exported model (`None`, journaled as `""`: no model was current).
        #[serde(with = "crate::digest::or_empty")]
        fingerprint: Option<Fingerprint>,
    },
    RunFinished {
        completed: bool,
        reason: String,
    },
    /// A human chose failing behaviour of the current model (the TUI's `f`): the next LLM call is
    /// one behaviour round about these items only, sent even at the iteration limit. A finished
    /// run is reopened for it, and finishes again once the answer is decided and its model checked
    /// (no behaviour round follows by itself).
    FeedbackChosen {
        fingerprint: Fingerprint,
        items: Vec<super::chosen_item::ChosenItem>,
        by: Actor,
    },
    /// A human chose the run's behaviour test suite (absolute; `None`: the run has none any more),
    /// in place of `--tests`; a resume keeps it.
    SuiteChosen {
        tests: Option<String>,
        by: Actor,
    },
    /// A human chose the run's reference domain (and problem; absolute, empty: none any more), in
    /// place of `--reference`; a resume keeps it.
    ReferenceChosen {
        reference: Vec<String>,
        by: Actor,
    },
    /// A human gave the alignment of the model's names with the reference's (the TUI's alignment
    /// editor; `None`: none any more), for the model of `fingerprint`. It takes the place of
    /// `--align` for the run's later comparisons with the reference, each using the entries whose
    /// names its model has; a resume keeps it, a new reference drops it.
    AlignmentChosen {
        fingerprint: Fingerprint,
        alignment: Option<crate::behaviour::Alignment>,
        by: Actor,
    },
    /// The session was resumed by a new process with work left to do. A run that had stopped on an
    /// LLM failure is reopened: the failed call stays in the journal above, and the same step is asked
    /// again as a new attempt. A run that finished for any other reason is never resumed.
    Resumed {
        version: String,
    },
}

#[cfg(test)]
mod tests {
    use super::{Actor, Event};
    use crate::llm::ProviderKind;
    use crate::planner_kind::PlannerKind;

    /// Lines as earlier versions journaled them (fingerprints, planners and who decided as plain
    /// strings; an empty fingerprint for "none"): each reads and writes back byte for byte.
    const OLD_LINES: &[&str] = &[
        r#"{"event":"run_started","version":"0.1.0","goal":"g","scenario":"pizza","provider":"demo","model":"demo","max_iterations":15,"repairs":false,"reachability_feedback":false}"#,
        r#"{"event":"run_started","version":"0.1.0","goal":"g","scenario":null,"provider":"anthropic","model":"claude","max_iterations":3,"repairs":true,"reachability_feedback":true,"base_url":"https://api.anthropic.com"}"#,
        r#"{"event":"run_started","version":"0.1.0","goal":"g","scenario":null,"provider":"openai","model":"gpt","max_iterations":15,"repairs":false,"reachability_feedback":false}"#,
        r#"{"event":"decided","iteration":1,"verdict":{"decision":"reject","note":"use upper case","ask_again":true},"by":"human"}"#,
        r#"{"event":"decided","iteration":0,"verdict":{"decision":"accept"},"by":"open"}"#,
        r#"{"event":"decided","iteration":3,"verdict":{"decision":"accept"},"by":"auto"}"#,
        r#"{"event":"rolled_back","to":2,"by":"human"}"#,
        r#"{"event":"continued","max_iterations":30,"by":"human"}"#,
        r#"{"event":"step4_started","job":7,"planner":"fast-downward","timeout_seconds":30.0,"memory_bytes":null,"fingerprint":"ab12"}"#,
        r#"{"event":"planned","job":1,"summary":{"planner":"built-in","status":"solved","message":"m","plan":["(pick ball1 rooma left)"],"seconds":1.0,"verdict":"valid","verdict_text":"t","goal_reachable":true,"involved_actions_rate":0.5,"unused_actions":[],"unreachable_actions":[],"unreachable_goals":[],"findings":[],"fingerprint":"ab12","model_at":3}}"#,
        r#"{"event":"planned","job":null,"summary":{"planner":"fast-downward","status":"timeout","message":"m","plan":[],"seconds":30.0,"verdict":"","verdict_text":"t","goal_reachable":null,"involved_actions_rate":null,"unused_actions":[],"unreachable_actions":[],"unreachable_goals":[],"findings":[],"fingerprint":"","model_at":null}}"#,
        r#"{"event":"export_started","dir":"/tmp/out","files":[],"fingerprint":""}"#,
        r#"{"event":"exported","dir":"/tmp/out","files":[{"name":"model.json","sha256":"00ff","bytes":12}],"fingerprint":"ab12"}"#,
    ];

    #[test]
    fn old_journal_lines_round_trip_byte_for_byte() {
        for line in OLD_LINES {
            let e: Event = serde_json::from_str(line).unwrap();
            assert_eq!(&serde_json::to_string(&e).unwrap(), line);
        }
    }

    /// Every verdict word journaled (and none, `""`) reads as its verdict and writes back the same.
    #[test]
    fn every_verdict_word_reads_and_writes_back() {
        use crate::plan::Verdict::*;
        for v in [
            Some(Valid),
            Some(UnusedActions),
            Some(InvalidPlan),
            Some(GoalUnreachable),
        ]
        .into_iter()
        .chain([Some(RelaxedReachable), Some(InvalidModel), None])
        {
            let word = v.map_or("", crate::plan::Verdict::word);
            if let Some(v) = v {
                assert_eq!(serde_json::to_string(&v).unwrap(), format!("\"{word}\""));
            }
            let line = format!(
                r#"{{"event":"planned","job":1,"summary":{{"planner":"built-in","status":"solved","message":"m","plan":[],"seconds":1.0,"verdict":"{word}","verdict_text":"t","goal_reachable":true,"involved_actions_rate":null,"unused_actions":[],"unreachable_actions":[],"unreachable_goals":[],"findings":[],"fingerprint":"ab12","model_at":null}}}}"#
            );
            let e: Event = serde_json::from_str(&line).unwrap();
            let Event::Planned { summary, .. } = &e else {
                panic!("a planned line")
            };
            assert_eq!(summary.verdict, v, "{word}");
            assert_eq!(serde_json::to_string(&e).unwrap(), line);
        }
        let unknown = OLD_LINES[9].replacen(r#""verdict":"valid""#, r#""verdict":"maybe""#, 1);
        assert!(serde_json::from_str::<Event>(&unknown).is_err());
    }

    #[test]
    fn typed_values_read_as_what_they_mean() {
        let read = |i: usize| serde_json::from_str::<Event>(OLD_LINES[i + 3]).unwrap();
        assert!(matches!(
            read(1),
            Event::Decided {
                by: Actor::Open,
                ..
            }
        ));
        assert!(matches!(
            read(5),
            Event::Step4Started { planner: PlannerKind::FastDownward, fingerprint, .. }
                if fingerprint.as_str() == "ab12"
        ));
        let Event::Planned { summary, .. } = read(7) else {
            panic!("a planned line")
        };
        assert_eq!(summary.fingerprint, None, "an empty fingerprint is none");
        assert_eq!(summary.verdict, None, "an empty verdict is none");
        let Event::Planned { summary, .. } = read(6) else {
            panic!("a planned line")
        };
        assert_eq!(summary.verdict, Some(crate::plan::Verdict::Valid));
        let first = serde_json::from_str::<Event>(OLD_LINES[0]).unwrap();
        assert!(matches!(
            first,
            Event::RunStarted {
                provider: ProviderKind::Demo,
                ..
            }
        ));
        assert!(matches!(
            read(8),
            Event::ExportStarted {
                fingerprint: None,
                ..
            }
        ));
    }
}
