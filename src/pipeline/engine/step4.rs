//! Step 4 as an engine job: one at a time, journaled when it starts and when it ends, bound to the
//! fingerprint of the model it runs on, bounded by `Limits` (time, memory) and cancellable (a new
//! step 4, a human's cancel, the engine going away). The CPU-bound work runs on a blocking thread;
//! nothing ever waits for a cancelled job — its thread stops at its next limit check. With
//! improvement, each validated plan goes out as progress as it is found, and a human's cancel
//! once a plan exists stops the improvement only: the job ends with the best plan and its analysis.

use super::{Engine, EngineError, Planner, Progress};
use crate::behaviour::Budget;
use crate::digest::Fingerprint;
use crate::pipeline::behaviour_change::compare_previous;
use crate::pipeline::behaviour_check::{compare_reference_given, run_suite};
use crate::pipeline::event::{Event, PlanSummary};
use crate::pipeline::state::{RunState, Step4Run};
use crate::plan::{self, Limits, Status};
use crate::planner_kind::PlannerKind;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use tokio::task::{JoinError, JoinHandle};

/// A running step 4.
pub(super) struct Job {
    id: u64,
    flag: Arc<AtomicBool>,
    /// Stops the improvement (the job goes on to the analysis of the best plan).
    stop_improving: Arc<AtomicBool>,
    /// Set by the job's thread when it has a validated plan (improving).
    has_plan: Arc<AtomicBool>,
    handle: JoinHandle<PlanSummary>,
    fingerprint: Fingerprint,
    at: usize,
    planner: PlannerKind,
    /// The planner it runs (a restart runs the same).
    pub(super) runs: Planner,
    started: std::time::Instant,
}

pub(super) type JobResult = (u64, Result<PlanSummary, JoinError>);

impl Job {
    pub(super) async fn finished(&mut self) -> JobResult {
        let r = (&mut self.handle).await;
        (self.id, r)
    }
    /// Tells the job's thread to stop; the handle is dropped (the thread is not waited for).
    pub(super) fn cancel(self) {
        self.flag.store(true, Ordering::Relaxed);
    }
}

/// Step-4 threads whose work has not ended, in this process (a cancelled job's thread counts
/// until it stops: at its next limit check, within a second).
static RUNNING: AtomicUsize = AtomicUsize::new(0);

/// How many step-4 threads of this process are still working (cancelled ones included).
pub fn step4_threads_running() -> usize {
    RUNNING.load(Ordering::SeqCst)
}

/// Counts a step-4 thread in [`RUNNING`] while it works; when it ends, the memory its work freed
/// is handed back to the system (glibc keeps freed pages of a thread's arena otherwise, and a
/// cancelled job's gigabytes stayed resident).
struct Running;

impl Running {
    fn start() -> Running {
        RUNNING.fetch_add(1, Ordering::SeqCst);
        Running
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        // SAFETY: malloc_trim only returns free memory to the system; it has no preconditions.
        unsafe {
            libc::malloc_trim(0);
        }
        RUNNING.fetch_sub(1, Ordering::SeqCst);
    }
}

impl From<&Planner> for PlannerKind {
    fn from(p: &Planner) -> PlannerKind {
        match p {
            Planner::Builtin => PlannerKind::Builtin,
            Planner::FastDownward(_) => PlannerKind::FastDownward,
        }
    }
}

fn stopped(
    planner: PlannerKind,
    fingerprint: &Fingerprint,
    at: Option<usize>,
    message: &str,
) -> PlanSummary {
    PlanSummary {
        planner,
        status: Status::Cancelled,
        message: message.to_string(),
        verdict_text: format!("step 4 did not finish: {message}"),
        fingerprint: Some(fingerprint.clone()),
        model_at: at,
        ..PlanSummary::default()
    }
}

/// The event that closes a step 4 the stopped process left running (found on resume).
pub(super) fn interrupted(run: &Step4Run) -> Event {
    let mut summary = stopped(
        run.planner,
        &run.fingerprint,
        None,
        "interrupted: the session stopped while step 4 ran",
    );
    summary.interrupted = true;
    Event::Planned {
        job: Some(run.job),
        summary,
    }
}

impl Engine {
    /// A step 4 runs for the current model right now.
    pub(super) fn job_runs_for_current(&self) -> bool {
        match (&self.job, &self.state.current) {
            (Some(j), Some(c)) => j.fingerprint == c.fingerprint,
            _ => false,
        }
    }

    /// Starts step 4 on the current model, cancelling (and journaling as cancelled) one that runs.
    pub(super) fn start_step4(&mut self, planner: Planner) -> Result<(), EngineError> {
        self.start_job(planner, None)
    }

    /// Step 4's behaviour part again on the current model, which `base` (its finished step-4
    /// result) planned: the suite, the reference and the previous model as the run now has them,
    /// the plan and its analysis kept. Journaled as a step 4 like any other.
    pub(super) fn rerun_behaviour(&mut self, base: PlanSummary) -> Result<(), EngineError> {
        let planner = match base.planner {
            PlannerKind::FastDownward => self.opts.planner.clone(),
            PlannerKind::Builtin => Planner::Builtin,
        };
        let base = PlanSummary {
            behaviour: None,
            reference: None,
            previous: None,
            ..base
        };
        self.start_job(planner, Some(base))
    }

    fn start_job(
        &mut self,
        planner: Planner,
        base: Option<PlanSummary>,
    ) -> Result<(), EngineError> {
        let Some(cur) = self.state.current.clone() else {
            self.notice("no model to plan with");
            return Ok(());
        };
        if cur.errors() > 0 {
            self.notice(format!(
                "the model has {} error(s); step 4 needs a consistent model",
                cur.errors()
            ));
            return Ok(());
        }
        self.cancel_step4("cancelled: step 4 was started again")?;
        let id = self.next_job.max(self.state.last_step4_job + 1);
        self.next_job = id + 1;
        let limits_base = Limits::standard(self.opts.plan_timeout);
        // A behaviour-only run is journaled with the planner that made its plan.
        let kind = base
            .as_ref()
            .map_or(PlannerKind::from(&planner), |b| b.planner);
        self.record(Event::Step4Started {
            job: id,
            planner: kind,
            timeout_seconds: self.opts.plan_timeout.as_secs_f64(),
            memory_bytes: limits_base.max_memory_bytes.map(|m| m as u64),
            fingerprint: cur.fingerprint.clone(),
        })?;
        let what = match base {
            Some(_) => format!("the behaviour checks on iteration {}", cur.at),
            None => format!("step 4 ({kind}) on iteration {}", cur.at),
        };
        self.send(Progress::Working { what });
        let flag = Arc::new(AtomicBool::new(false));
        let stop_improving = Arc::new(AtomicBool::new(false));
        let has_plan = Arc::new(AtomicBool::new(false));
        let improving = (self.opts.improve && planner == Planner::Builtin).then(|| {
            (
                stop_improving.clone(),
                has_plan.clone(),
                self.progress.clone(),
            )
        });
        let limits = Limits {
            cancel: Some(flag.clone()),
            ..limits_base
        };
        let dir = self.dir.clone();
        let model = cur.model.clone();
        let p = planner.clone();
        let tests = self.opts.config.tests.clone();
        let reference = self.opts.config.reference.clone();
        let align = self.opts.config.align.clone();
        let given = self
            .state
            .given_alignment
            .as_ref()
            .map(|g| g.alignment.clone());
        // What this model changes in behaviour, in a run that checks behaviour.
        let previous = (tests.is_some() || !reference.is_empty())
            .then(|| previous_accepted(&self.state, cur.at, &cur.fingerprint))
            .flatten();
        let handle = tokio::task::spawn_blocking(move || {
            let _running = Running::start();
            let mut s = match (base, improving) {
                (Some(s), _) => s,
                (None, Some((stop, has_plan, progress))) => {
                    let mut on_plan = |plan: &plan::ImprovedPlan| {
                        has_plan.store(true, Ordering::Relaxed);
                        if let Some(tx) = &progress {
                            let plan = plan.clone();
                            let _ = tx.send(Progress::Step4Plan { job: id, plan });
                        }
                    };
                    let improving = plan::Improving {
                        stop,
                        on_plan: &mut on_plan,
                    };
                    summarize_improving(&model, &p, &limits, &dir, Some(improving))
                }
                (None, None) => summarize(&model, &p, &limits, &dir),
            };
            // The behaviour checks share one budget of the step-4 time limit: each gets what
            // those before it left (none left: `unknown`).
            let budget = Budget::new(&limits);
            if let Some(suite) = tests.filter(|_| !limits.cancelled()) {
                s.behaviour = Some(Box::new(run_suite(&model, &suite, &budget.limits())));
            }
            if let Some(domain) = reference.first().filter(|_| !limits.cancelled()) {
                let problem = reference.get(1).map(std::path::PathBuf::as_path);
                s.reference = Some(Box::new(compare_reference_given(
                    &model,
                    domain,
                    problem,
                    align.as_deref(),
                    given.as_ref(),
                    &budget.limits(),
                )));
            }
            if let Some(earlier) = previous.filter(|_| !limits.cancelled()) {
                s.previous = Some(Box::new(compare_previous(
                    &model,
                    earlier,
                    &budget.limits(),
                )));
            }
            s
        });
        self.job = Some(Job {
            id,
            flag,
            stop_improving,
            has_plan,
            handle,
            fingerprint: cur.fingerprint,
            at: cur.at,
            planner: kind,
            runs: planner,
            started: std::time::Instant::now(),
        });
        Ok(())
    }

    /// A human's cancel of an improving step 4 that has a plan: the improvement stops and the job
    /// goes on to the analysis of its best plan (a second cancel then cancels it). `false`: there
    /// is no such job, or its improvement was stopped already.
    pub(super) fn stop_improving(&mut self) -> bool {
        let Some(job) = &self.job else {
            return false;
        };
        if !job.has_plan.load(Ordering::Relaxed) || job.stop_improving.swap(true, Ordering::Relaxed)
        {
            return false;
        }
        self.notice("step 4: improvement stopped; the best plan so far is kept and analysed");
        true
    }

    /// Cancels the running step 4 and journals it as cancelled. `false`: none was running.
    pub(super) fn cancel_step4(&mut self, why: &str) -> Result<bool, EngineError> {
        let Some(job) = self.job.take() else {
            return Ok(false);
        };
        let mut summary = stopped(job.planner, &job.fingerprint, Some(job.at), why);
        summary.seconds = job.started.elapsed().as_secs_f64();
        let id = job.id;
        job.cancel();
        self.record(Event::Planned {
            job: Some(id),
            summary,
        })?;
        Ok(true)
    }

    pub(super) fn finish_step4(&mut self, (id, r): JobResult) -> Result<(), EngineError> {
        let Some(job) = self.job.take() else {
            return Ok(());
        };
        if job.id != id {
            self.job = Some(job);
            return Ok(());
        }
        let mut summary = r.unwrap_or_else(|e| PlanSummary {
            planner: job.planner,
            status: Status::Error,
            message: format!("the planner crashed: {e}"),
            ..PlanSummary::default()
        });
        summary.fingerprint = Some(job.fingerprint);
        summary.model_at = Some(job.at);
        self.record(Event::Planned {
            job: Some(id),
            summary,
        })
    }
}

/// The previous accepted model before iteration `at` that has no errors and another fingerprint
/// than `fingerprint`: (its iteration, fingerprint, model). A model with errors has no behaviour
/// step 4 speaks for, so it is passed over.
fn previous_accepted(
    state: &RunState,
    at: usize,
    fingerprint: &Fingerprint,
) -> Option<(usize, Fingerprint, crate::model::Model)> {
    state.timeline[..at.min(state.timeline.len())]
        .iter()
        .enumerate()
        .rev()
        .filter(|(_, it)| it.accepted == Some(true) && it.errors == 0)
        .find_map(|(i, it)| {
            let cur = crate::pipeline::state::Current::from_json(
                it.json.as_deref()?,
                &it.diagnostics,
                i,
            )?;
            (cur.fingerprint != *fingerprint).then_some((i, cur.fingerprint, cur.model))
        })
}

/// Step 4 on a model — planning, validation and the reachability analysis over one grounding, all
/// under `limits` ([`plan::step4`]) — as the journal's summary (not yet bound to a fingerprint).
pub fn summarize(
    model: &crate::model::Model,
    planner: &Planner,
    limits: &Limits,
    dir: &Path,
) -> PlanSummary {
    summarize_improving(model, planner, limits, dir, None)
}

/// [`summarize`], improving the built-in planner's plan while time is left when `improving` is
/// given ([`plan::step4_improving`]): the summary holds the plan kept, its analysis, and what each
/// iteration of the improvement gave.
pub fn summarize_improving(
    model: &crate::model::Model,
    planner: &Planner,
    limits: &Limits,
    dir: &Path,
    improving: Option<plan::Improving>,
) -> PlanSummary {
    let r = plan::step4_improving(model, planner, limits, dir, improving);
    let plan = r.outcome.plan();
    let mut s = PlanSummary {
        planner: PlannerKind::from(planner),
        status: r.outcome.status(),
        message: r.outcome.message(),
        plan: plan
            .map(|p| p.steps.iter().map(ToString::to_string).collect())
            .unwrap_or_default(),
        cost: plan.and_then(|p| plan::plan_cost(model, p).ok()),
        improvement: r.improvement.clone().filter(|_| plan.is_some()),
        seconds: r.seconds,
        ..PlanSummary::default()
    };
    match &r.analysis {
        Some(a) => {
            s.verdict = Some(a.verdict);
            s.verdict_text = a.verdict_text.clone();
            s.involved_actions_rate = a.involved_actions_rate;
            s.unused_actions = a.unused_actions.clone();
            s.unreachable_actions = a
                .unreachable_actions
                .iter()
                .map(|u| u.action.clone())
                .collect();
            s.unreachable_goals = a.unreachable_goals.iter().map(|g| g.goal.clone()).collect();
            s.findings = a.diagnostics.clone();
            crate::check::fixes::propose_for_step4(model, &mut s.findings);
        }
        None => {
            let why = r.analysis_stopped.map_or("stopped", |st| st.as_str());
            s.verdict_text = format!(
                "no verdict: the analysis stopped ({why}: {})",
                r.analysis_stop_message
            );
        }
    }
    s.goal_reachable = s.proved_goal();
    s
}
