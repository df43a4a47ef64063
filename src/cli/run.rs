//! `pddl-forge run`: steps 1–4 headless, every proposal accepted automatically, progress on stderr.

use super::provider_args::{backend, resume_backend, EngineArgs, ProviderArgs};
use super::{EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::pipeline::event::FailureKind;
use pddl_forge::pipeline::scenario::{names, scenario};
use pddl_forge::pipeline::{Engine, Event, Origin, Progress, RunReport};
use std::path::Path;
use tokio::sync::mpsc;

pub struct RunArgs<'a> {
    pub scenario: Option<&'a str>,
    pub goal: Option<&'a str>,
    pub out: Option<&'a Path>,
    pub resume: Option<&'a Path>,
    pub provider: &'a ProviderArgs,
    pub engine: &'a EngineArgs,
    /// `--improve`: step 4 improves its plan while time is left.
    pub improve: bool,
    pub quiet: bool,
}

/// Describes a journaled event in one line for the progress log (None: not worth a line).
pub fn describe(e: &Event) -> Option<String> {
    Some(match e {
        Event::RunStarted {
            provider,
            model,
            goal,
            ..
        } if model.as_str() == pddl_forge::pipeline::backend::DEMO_MODEL => {
            format!(
                "run started with the demo provider (a scripted replay, not a live model): {goal}"
            )
        }
        Event::RunStarted {
            provider,
            model,
            goal,
            ..
        } => format!("run started with {provider} (model {model}): {goal}"),
        Event::ResponseReceived {
            step,
            seconds,
            output_tokens,
            attempts,
            ..
        } => {
            let retries = if *attempts > 1 {
                format!(", {} attempts", attempts)
            } else {
                String::new()
            };
            let tokens = match output_tokens {
                Some(n) => format!("{n} tokens"),
                None => "tokens not reported".to_string(),
            };
            format!(
                "{}: reply in {seconds:.1} s ({tokens}{retries})",
                step.label()
            )
        }
        Event::LlmFailed { step, error, .. } => {
            format!("{}: the LLM call failed: {error}", step.label())
        }
        Event::PlanTextProposed {
            unusable: Some(why),
            ..
        } => format!("step 1: the reply cannot be used ({why}); asking again"),
        Event::ModelProposed {
            iteration,
            origin,
            model,
            diagnostics,
            edits,
            ..
        } => {
            let errors = diagnostics.iter().filter(|d| d.is_error()).count();
            let warnings = diagnostics.len() - errors;
            let what = if model.is_some() {
                "model"
            } else {
                "unreadable reply"
            };
            let extra = if edits.is_empty() {
                String::new()
            } else {
                format!(", {} repair(s)", edits.len())
            };
            let origin = match origin {
                Origin::Llm => "from the LLM",
                Origin::Repair => "from the deterministic repairs",
                Origin::Edit => "edited by hand",
                Origin::Opened => "opened from a file",
            };
            format!("iteration {iteration}: {what} {origin}: {errors} error(s), {warnings} warning(s){extra}")
        }
        Event::Planned { summary, .. } => {
            let mut line = format!(
                "step 4: {} — {}; {}",
                summary.status, summary.message, summary.verdict_text
            );
            if let Some(b) = &summary.behaviour {
                line.push_str(&format!("; {}", b.verdict_line()));
            }
            if let Some(r) = &summary.reference {
                line.push_str(&format!("; {}", r.verdict_line()));
            }
            line
        }
        Event::RolledBack { to, by } => format!("rolled back to iteration {to} ({by})"),
        Event::Continued { max_iterations, .. } => {
            format!("reopened for correction (limit {max_iterations} iterations)")
        }
        Event::Exported { dir, files, .. } => format!("exported {} file(s) to {dir}", files.len()),
        Event::RunFinished { completed, reason } => {
            format!(
                "finished: {} — {reason}",
                if *completed {
                    "completed"
                } else {
                    "not completed"
                }
            )
        }
        _ => return None,
    })
}

pub async fn execute(a: RunArgs<'_>) -> anyhow::Result<(u8, Option<RunReport>)> {
    let goal_text = match (a.scenario, a.goal) {
        (Some(name), _) => match scenario(name) {
            Some(s) => Some(s.goal.to_string()),
            None => {
                err!("unknown scenario '{name}' (known: {})", names().join(", "));
                return Ok((EXIT_UNUSABLE, None));
            }
        },
        (None, Some(g)) => Some(g.to_string()),
        (None, None) => None,
    };
    let scenario_name = a.scenario.map(|s| s.to_ascii_lowercase());
    if let Some(dir) = a.resume {
        super::input::session_dir(dir)?;
    }
    let opts = pddl_forge::pipeline::EngineOptions {
        improve: a.improve,
        ..a.engine.options()?
    };
    let (backend, note) = match a.resume {
        // A resume continues with what the session was made with (refused when unavailable).
        Some(dir) => resume_backend(a.provider, dir, &Engine::recorded(dir)?)?,
        None => backend(a.provider, scenario_name.as_deref())?,
    };
    if let Some(n) = note.text() {
        err!("{n}");
    }
    let mut engine = match (a.resume, a.out, goal_text) {
        (Some(dir), _, _) => Engine::resume(dir, backend, opts)?,
        (None, Some(dir), Some(goal)) => {
            Engine::start(dir, backend, opts, &goal, scenario_name.as_deref())?
        }
        _ => {
            err!("give --scenario NAME or --goal TEXT, and --out DIR (or --resume DIR)");
            return Ok((EXIT_UNUSABLE, None));
        }
    };
    let (tx, mut rx) = mpsc::unbounded_channel();
    engine = engine.with_progress(tx);
    let quiet = a.quiet;
    let printer = tokio::spawn(async move {
        while let Some(p) = rx.recv().await {
            match p {
                Progress::Event(e) if !quiet => {
                    if let Some(line) = describe(&e) {
                        err!("{line}");
                    }
                }
                Progress::Notice(n) => err!("{n}"),
                Progress::Step4Plan { plan: p, .. } if !quiet => err!(
                    "step 4: plan {}: {}, cost {} at {:.3} s{}",
                    p.iteration,
                    pddl_forge::plan::steps(p.length),
                    p.cost,
                    p.seconds,
                    p.weight
                        .map(|w| format!(" (weight {w})"))
                        .unwrap_or_default()
                ),
                _ => {}
            }
        }
    });
    let cancel = pddl_forge::llm::CancellationToken::new();
    engine = engine.with_cancel(cancel.clone());
    let ctrl_c = tokio::spawn(async move {
        if tokio::signal::ctrl_c().await.is_ok() {
            cancel.cancel();
        }
    });
    let dir = engine.dir().to_path_buf();
    let result = engine.run().await;
    let failure = engine
        .state()
        .llm_failure
        .is_some()
        .then_some(engine.state().llm_failure_kind);
    drop(engine);
    ctrl_c.abort();
    let _ = printer.await;
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            err!(
                "{e} (resume with: pddl-forge run --resume {})",
                dir.display()
            );
            return Ok((EXIT_UNUSABLE, None));
        }
    };
    if !quiet {
        err!("wrote {}", dir.display());
    }
    match failure {
        // No resume hint: asking again fails the same way until the key is fixed.
        Some(FailureKind::Auth) => err!(
            "the provider refused the API key: fix it (OPENAI_API_KEY, ANTHROPIC_API_KEY, \
             PDDL_FORGE_API_KEY, or api_key in the config file)"
        ),
        Some(FailureKind::Other) => err!(
            "the failed step is asked again with: pddl-forge run --resume {}",
            dir.display()
        ),
        None => {}
    }
    let llm_failed_early = failure.is_some() && report.initial_error_count.is_none();
    let code = if llm_failed_early {
        EXIT_UNUSABLE
    } else if report.completed
        && report.goal_reachable == Some(true)
        && report.behaviour.as_ref().is_none_or(|b| b.all_pass())
        && report.reference.as_ref().is_none_or(|r| r.agrees())
    {
        EXIT_OK
    } else {
        EXIT_PROBLEMS
    };
    Ok((code, Some(report)))
}
