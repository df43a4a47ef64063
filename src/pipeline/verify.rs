//! What a resume checks before it trusts a journal: every event comes where a run could have
//! written it (nothing duplicated, nothing out of order), each journaled model's diagnostics are
//! what the checker finds for it, and each step-4 result is one its model bears out (a plan that
//! validates on it, with its cost and its unused actions; a claim that the goal is unreachable
//! survives step 4 run again). A journal that fails is refused with the line, so nothing is
//! written from a verdict that is not true.

use super::event::{Event, Origin, PlanSummary, Step};
use super::state::RunState;
use crate::check::{check, read_and_check};
use crate::diagnostic::Diagnostic;
use crate::digest::Fingerprint;
use crate::model::{read_model, Model};
use crate::plan::{Limits, Status, Verdict};

/// Why a journal is not trusted: its 1-based line and what is wrong there.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    pub line: usize,
    pub why: Distrust,
}

/// What is wrong with a journal line, in the words a refused resume prints.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Distrust {
    #[error("a `{event}` event before `run_started`: the journal must begin with the run")]
    BeforeStart { event: String },
    #[error("a `{event}` event {what} (a duplicated or misplaced line)")]
    Misplaced { event: String, what: &'static str },
    #[error("a model read from a reply that was cut off at the size cap")]
    ModelFromCutOffReply,
    #[error("the model is not what the reply journaled above reads as")]
    NotTheReplysModel,
    #[error("the journaled model cannot be read")]
    UnreadableModel,
    #[error(
        "the journaled diagnostics ({errors} error(s), {all} in all) are not what the checker \
         finds for the model ({want_errors} error(s), {want_all} in all)"
    )]
    Diagnostics {
        errors: usize,
        all: usize,
        want_errors: usize,
        want_all: usize,
    },
    #[error("a step-4 result for a model the journal does not hold")]
    UnknownModel,
    #[error("a plan journaled with status {0}")]
    PlanWithoutSolved(Status),
    #[error(
        "a plan's verdict ({}) journaled with status {status}",
        verdict_word(*.verdict)
    )]
    PlanVerdictWithoutSolved {
        verdict: Option<Verdict>,
        status: Status,
    },
    #[error("the journaled plan cannot be read: {0}")]
    UnreadablePlan(String),
    #[error("the journaled plan does not solve its model: {0}")]
    InvalidPlan(String),
    #[error("the journaled plan could not be validated on its model: {0}")]
    PlanNotValidated(String),
    #[error("the journaled plan cost {journaled} is not its cost {real}")]
    WrongCost {
        journaled: crate::plan::PlanCost,
        real: crate::plan::PlanCost,
    },
    #[error("the journaled plan has a cost, but: {0}")]
    NoCost(String),
    #[error(
        "the journaled improvement's chosen plan (plan {chosen}) is not the journaled plan: \
         another length or cost"
    )]
    ImprovementNotThePlan { chosen: usize },
    #[error("unreachable goals journaled beside a plan that reaches them")]
    UnreachableGoalsBesidePlan,
    #[error("a plan's findings journaled without the analysis's verdict")]
    FindingsWithoutVerdict,
    #[error(
        "the journaled verdict ({}, unused: {unused}) is not what the plan shows \
         ({}, unused: {want_unused})",
        verdict_word(*.verdict),
        .want.word()
    )]
    WrongVerdict {
        verdict: Option<Verdict>,
        unused: String,
        want: Verdict,
        want_unused: String,
    },
    #[error(
        "the journaled step 4 says no plan exists ({status}), but the built-in planner finds \
         one: {message}"
    )]
    PlanExists { status: Status, message: String },
    #[error("the journaled verdict `goal-unreachable` is not what the analysis finds ({0})")]
    GoalReachable(String),
    #[error("behaviour verdicts journaled for a step 4 that did not finish")]
    BehaviourWithoutStep4,
    #[error(
        "the journaled behaviour counts ({passed} passed, {failed} failed, {unknown} unknown) are \
         not those of its cases"
    )]
    BehaviourCounts {
        passed: usize,
        failed: usize,
        unknown: usize,
    },
}

/// Checks `events` (the journal's lines in order) as described above; the plans are validated
/// under `limits` (a limit reached is a refusal: the plan could not be shown to be valid).
pub fn journal(events: &[Event], limits: &Limits) -> Result<(), Refusal> {
    let mut s = RunState::default();
    // A prompt may be sent again while one is in flight only after a resume (the stopped process
    // never got its reply).
    let mut resumed_since_prompt = false;
    let mut last_planned = None;
    for (i, e) in events.iter().enumerate() {
        let refuse = |why: Distrust| Refusal { line: i + 1, why };
        if let Some(why) = out_of_order(&s, e, resumed_since_prompt) {
            return Err(refuse(why));
        }
        match e {
            Event::ModelProposed {
                origin,
                model,
                diagnostics,
                ..
            } => proposal(&s, *origin, model.as_deref(), diagnostics).map_err(refuse)?,
            Event::Planned { summary, .. } => {
                planned(&s, summary, limits).map_err(refuse)?;
                behaviour(summary).map_err(refuse)?;
                last_planned = Some((i, s.clone(), summary));
            }
            _ => {}
        }
        match e {
            Event::PromptSent { .. } => resumed_since_prompt = false,
            Event::Resumed { .. } => resumed_since_prompt = true,
            _ => {}
        }
        s.apply(e);
    }
    // The step-4 result the outputs are written from: a proof that the goal is unreachable is
    // made again (a plan, or a relaxation that reaches the goal, refutes it).
    if let Some((i, before, summary)) = last_planned {
        if summary.proved_goal() == Some(false) {
            if let Some(model) = model_of(&before, summary).ok().flatten() {
                proof(&model, summary, limits).map_err(|why| Refusal { line: i + 1, why })?;
            }
        }
    }
    Ok(())
}

/// A step-4 result's behaviour verdicts: only beside a step 4 that finished, and counted as its
/// cases say (the cases themselves are the suite's to run again: its files are outside the journal).
fn behaviour(summary: &PlanSummary) -> Result<(), Distrust> {
    let unfinished = summary.interrupted || summary.status == Status::Cancelled;
    if unfinished
        && (summary.behaviour.is_some()
            || summary.reference.is_some()
            || summary.previous.is_some())
    {
        return Err(Distrust::BehaviourWithoutStep4);
    }
    let Some(b) = &summary.behaviour else {
        return Ok(());
    };
    let count =
        |st: crate::behaviour::CaseStatus| b.cases.iter().filter(|c| c.status == st).count();
    use crate::behaviour::CaseStatus::{Fail, Pass, Unknown};
    let consistent = count(Pass) == b.passed
        && count(Fail) == b.failed
        && count(Unknown) == b.unknown
        && (b.error.is_none() || b.cases.is_empty());
    if consistent {
        Ok(())
    } else {
        Err(Distrust::BehaviourCounts {
            passed: b.passed,
            failed: b.failed,
            unknown: b.unknown,
        })
    }
}

/// Step 4 again (built-in planner, the run's limits) on the model of a result that claims the
/// goal unreachable: a plan found, or an analysis that finds the goal reachable when delete
/// effects are ignored, refutes the claim. A limit proves nothing either way and is no refusal.
fn proof(model: &Model, summary: &PlanSummary, limits: &Limits) -> Result<(), Distrust> {
    let dir = std::env::temp_dir();
    let r = crate::plan::step4(model, &crate::plan::Planner::Builtin, limits, &dir);
    if r.outcome.status() == Status::Solved {
        return Err(Distrust::PlanExists {
            status: summary.status,
            message: r.outcome.message(),
        });
    }
    let claimed_by_analysis = summary.verdict == Some(Verdict::GoalUnreachable);
    if let Some(a) = &r.analysis {
        let refuted = a.verdict != Verdict::GoalUnreachable;
        if claimed_by_analysis && refuted {
            return Err(Distrust::GoalReachable(a.verdict_text.clone()));
        }
    }
    Ok(())
}

/// Why `e` cannot come next in a run whose state is `s` (`None`: it can).
fn out_of_order(s: &RunState, e: &Event, resumed: bool) -> Option<Distrust> {
    let no = |what: &'static str| {
        Some(Distrust::Misplaced {
            event: event_name(e),
            what,
        })
    };
    if !s.started && !matches!(e, Event::RunStarted { .. }) {
        return Some(Distrust::BeforeStart {
            event: event_name(e),
        });
    }
    match e {
        Event::RunStarted { .. } if s.started => no("after the run started"),
        Event::PromptSent { .. } if s.finished.is_some() => no("after the run finished"),
        Event::PromptSent { .. } if s.unprocessed.is_some() => {
            no("while a received reply waits to be turned into a proposal")
        }
        Event::PromptSent { .. } if s.in_flight.is_some() && !resumed => {
            no("while another prompt waits for its reply")
        }
        Event::ResponseReceived {
            step, iteration, ..
        }
        | Event::LlmFailed {
            step, iteration, ..
        }
        | Event::LlmCancelled {
            step, iteration, ..
        } if s.in_flight != Some((*step, *iteration)) => {
            no("without the prompt it answers just before it")
        }
        Event::PlanTextProposed { .. } if !matches!(s.unprocessed, Some((Step::Plan, _))) => {
            no("without a step-1 reply to come from")
        }
        Event::PlanTextAccepted { .. }
            if !matches!(s.pending, Some(super::state::Pending::PlanText(_)))
                && (s.plan_text.is_some() || s.pending.is_some()) =>
        {
            no("without a textual plan waiting for a decision")
        }
        Event::ModelProposed { .. } if s.pending.is_some() => {
            no("while another proposal waits for a decision")
        }
        Event::ModelProposed {
            origin: Origin::Llm,
            ..
        } if !matches!(s.unprocessed, Some((st, _)) if st != Step::Plan) => {
            no("without an LLM reply to come from")
        }
        Event::Decided { .. } if s.pending.is_none() && s.unreadable_review.is_none() => {
            no("with nothing waiting for a decision")
        }
        Event::NothingToRepair { .. } if s.current.is_none() => no("without a model"),
        Event::RolledBack { to, .. } if s.timeline.get(*to).is_none_or(|it| it.json.is_none()) => {
            no("to an iteration without a readable model")
        }
        Event::Continued { .. } if s.finished.is_none() => no("while the run had not finished"),
        Event::Step4Started { .. } if s.step4_running.is_some() => {
            no("while another step 4 runs (it is journaled as finished first)")
        }
        Event::Step4Started { job, .. } if *job <= s.last_step4_job => {
            no("with a job number already used")
        }
        Event::Step4Started { fingerprint, .. }
            if s.current.as_ref().map(|c| &c.fingerprint) != Some(fingerprint) =>
        {
            no("for another model than the current one")
        }
        Event::Planned { job: Some(j), .. }
            if s.step4_running.as_ref().map(|r| r.job) != Some(*j) =>
        {
            no("for a step 4 that is not running")
        }
        Event::FeedbackChosen { .. } if s.pending.is_some() || s.in_flight.is_some() => {
            no("while a proposal or an LLM call waits")
        }
        Event::FeedbackChosen { fingerprint, .. }
            if s.plan_for_current().and_then(|p| p.fingerprint.as_ref()) != Some(fingerprint) =>
        {
            no("for another model than the current one's step-4 result")
        }
        Event::RunFinished { .. } if s.finished.is_some() => no("after the run finished"),
        Event::Resumed { .. } if !s.resumable() => no("for a run that had nothing left to do"),
        _ => None,
    }
}

fn event_name(e: &Event) -> String {
    serde_json::to_value(e)
        .ok()
        .and_then(|v| v.get("event").and_then(|n| n.as_str()).map(str::to_string))
        .unwrap_or_default()
}

/// A proposal's model and diagnostics against what the checker finds: an LLM's reply is read and
/// checked again from the reply journaled above it; a repair's model is checked again; a human's
/// edit or an opened file (whose text is not journaled) must end with the checker's diagnostics of
/// its model, after those of reading the text.
fn proposal(
    s: &RunState,
    origin: Origin,
    model: Option<&str>,
    diagnostics: &[Diagnostic],
) -> Result<(), Distrust> {
    let differ = |want: &[Diagnostic]| Distrust::Diagnostics {
        errors: errors(diagnostics),
        all: diagnostics.len(),
        want_errors: errors(want),
        want_all: want.len(),
    };
    if origin == Origin::Llm {
        let Some((_, text)) = &s.unprocessed else {
            return Ok(()); // refused as out of order already
        };
        if s.unprocessed_cut_off.is_some() {
            return match model {
                Some(_) => Err(Distrust::ModelFromCutOffReply),
                None => Ok(()),
            };
        }
        let (json, want) = read_and_check(text);
        if json.as_deref() != model {
            return Err(Distrust::NotTheReplysModel);
        }
        return if want == diagnostics {
            Ok(())
        } else {
            Err(differ(&want))
        };
    }
    let Some(json) = model else {
        return Ok(());
    };
    let Some(m) = read_model(json).model else {
        return Err(Distrust::UnreadableModel);
    };
    let want = check(&m);
    let ok = match origin {
        Origin::Repair => want == diagnostics,
        _ => diagnostics.ends_with(&want),
    };
    if ok {
        Ok(())
    } else {
        Err(differ(&want))
    }
}

fn errors(d: &[Diagnostic]) -> usize {
    d.iter().filter(|d| d.is_error()).count()
}

/// The model a step-4 result names by its fingerprint (the current one for a journal older than
/// fingerprints).
fn model_of(s: &RunState, summary: &PlanSummary) -> Result<Option<Model>, Distrust> {
    let Some(fingerprint) = &summary.fingerprint else {
        return Ok(s.current.as_ref().map(|c| c.model.clone()));
    };
    s.timeline
        .iter()
        .filter_map(|it| it.json.as_deref())
        .find(|j| Fingerprint::of(j) == *fingerprint)
        .and_then(|j| read_model(j).model)
        .map(Some)
        .ok_or(Distrust::UnknownModel)
}

/// A step-4 result against its model: a solved one's plan must validate on it, with the journaled
/// cost, unused actions and involved-actions rate; any other carries no plan and no plan verdict.
fn planned(s: &RunState, summary: &PlanSummary, limits: &Limits) -> Result<(), Distrust> {
    let Some(model) = model_of(s, summary)? else {
        return Ok(());
    };
    let plan_verdict = matches!(
        summary.verdict,
        Some(Verdict::Valid | Verdict::UnusedActions)
    );
    if summary.status != Status::Solved {
        if !summary.plan.is_empty() || summary.cost.is_some() || summary.improvement.is_some() {
            return Err(Distrust::PlanWithoutSolved(summary.status));
        }
        if plan_verdict || summary.involved_actions_rate.is_some() {
            return Err(Distrust::PlanVerdictWithoutSolved {
                verdict: summary.verdict,
                status: summary.status,
            });
        }
        return Ok(());
    }
    let plan = crate::plan::parse_plan(&summary.plan.join("\n"))
        .map_err(|e| Distrust::UnreadablePlan(e.to_string()))?;
    match crate::plan::validate_within(&model, &plan, limits) {
        Ok(v) if v.valid => {}
        Ok(v) => return Err(Distrust::InvalidPlan(v.summary())),
        Err(o) => return Err(Distrust::PlanNotValidated(o.message())),
    }
    if let Some(c) = summary.cost {
        match crate::plan::plan_cost(&model, &plan) {
            Ok(real) if real == c => {}
            Ok(real) => return Err(Distrust::WrongCost { journaled: c, real }),
            Err(e) => return Err(Distrust::NoCost(e.to_string())),
        }
    }
    if let Some(i) = &summary.improvement {
        // The plan the improvement says it kept is the journaled one.
        let kept = i.plans.get(i.chosen).map(|k| (k.length, Some(k.cost)));
        let real = crate::plan::plan_cost(&model, &plan).ok();
        if kept != Some((plan.steps.len(), real)) {
            return Err(Distrust::ImprovementNotThePlan { chosen: i.chosen });
        }
    }
    if !summary.unreachable_goals.is_empty() {
        return Err(Distrust::UnreachableGoalsBesidePlan);
    }
    if summary.verdict.is_none() {
        // The analysis stopped: it gave no plan verdict.
        return if summary.unused_actions.is_empty() && summary.involved_actions_rate.is_none() {
            Ok(())
        } else {
            Err(Distrust::FindingsWithoutVerdict)
        };
    }
    let used = plan.actions_used();
    let unused: Vec<String> = model
        .actions
        .iter()
        .filter(|a| !used.iter().any(|u| u.eq_ignore_ascii_case(&a.name)))
        .map(|a| a.name.clone())
        .collect();
    let rate = (!model.actions.is_empty())
        .then(|| (model.actions.len() - unused.len()) as f64 / model.actions.len() as f64);
    let verdict = if unused.is_empty() {
        Verdict::Valid
    } else {
        Verdict::UnusedActions
    };
    if summary.unused_actions != unused
        || summary.involved_actions_rate != rate
        || summary.verdict != Some(verdict)
    {
        return Err(Distrust::WrongVerdict {
            verdict: summary.verdict,
            unused: list(&summary.unused_actions),
            want: verdict,
            want_unused: list(&unused),
        });
    }
    Ok(())
}

/// A journaled verdict's word (`""` for none).
fn verdict_word(v: Option<Verdict>) -> &'static str {
    v.map_or("", Verdict::word)
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}
