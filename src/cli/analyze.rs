//! `pddl-forge analyze`: step 4 in one bounded run (plan, validate the plan, the reachability
//! analysis over the same grounding) with its verdict.

use super::plan::{planner_or_exit, task_or_exit};
use super::schema::AnalyzeJson;
use super::{Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::plan::{step4, Analysis, Status, Step4Report};
use pddl_forge::planner_kind::PlannerKind;
use std::path::PathBuf;

pub fn run(
    files: &[PathBuf],
    kind: PlannerKind,
    timeout: f64,
    format: Format,
) -> anyhow::Result<u8> {
    let started = std::time::Instant::now();
    let doc = |why: &str| AnalyzeJson::unusable(kind.name(), why);
    let task = match task_or_exit(files, format, doc)? {
        Ok(t) => t,
        Err(code) => return Ok(code),
    };
    let planner = match planner_or_exit(kind, format, doc)? {
        Ok(p) => p,
        Err(code) => return Ok(code),
    };
    let work = tempfile::Builder::new()
        .prefix("pddl-forge-analyze-")
        .tempdir()?;
    let mut report = step4(
        &task.model,
        &planner,
        &super::plan::limits(super::plan::left(timeout, started)),
        work.path(),
    );
    if let Some(a) = &mut report.analysis {
        pddl_forge::check::fixes::propose_for_step4(&task.model, &mut a.diagnostics);
    }
    let plan = report.outcome.plan();
    match format {
        Format::Json => super::print_json(&AnalyzeJson::new(&report))?,
        Format::Human => print_human(&report),
    }
    Ok(if plan.is_some() {
        EXIT_OK
    } else if matches!(report.outcome.status(), Status::Unsupported | Status::Error) {
        EXIT_UNUSABLE
    } else {
        EXIT_PROBLEMS
    })
}

fn print_human(report: &Step4Report) {
    match &report.analysis {
        Some(a) => out!("verdict: {}", a.verdict_text),
        None => out!(
            "no verdict: the analysis stopped ({}: {})",
            report.analysis_stopped.unwrap_or(Status::Error),
            report.analysis_stop_message
        ),
    }
    match report.outcome.plan() {
        Some(p) => {
            out!(
                "plan ({}, {}, {:.3} s):",
                pddl_forge::plan::steps(p.steps.len()),
                report.planner,
                report.planner_seconds
            );
            for s in &p.steps {
                out!("  {s}");
            }
        }
        None => out!(
            "no plan ({}: {} — {})",
            report.planner,
            report.outcome.status(),
            report.outcome.message()
        ),
    }
    if let Some(a) = &report.analysis {
        print_findings(a);
    }
}

fn print_findings(a: &Analysis) {
    if !a.unreachable_actions.is_empty() {
        out!("unreachable actions:");
        for u in &a.unreachable_actions {
            out!("  {} ({})", u.action, u.path);
            for r in &u.reasons {
                out!("    - {}", r.message);
            }
        }
    }
    if !a.unreachable_goals.is_empty() {
        out!("unreachable goals:");
        for g in &a.unreachable_goals {
            out!("  {} ({}): {}", g.goal, g.path, g.reason);
        }
    }
    if !a.dead_conditional_effects.is_empty() {
        out!("conditional effects that never fire:");
        for d in &a.dead_conditional_effects {
            out!("  {} of {} ({}): {}", d.effect, d.action, d.path, d.reason);
        }
    }
    if let Some(rate) = a.involved_actions_rate {
        out!("involved actions: {:.0}%", rate * 100.0);
    }
    if !a.unused_actions.is_empty() {
        out!("unused actions: {}", a.unused_actions.join(", "));
    }
    if !a.never_produced.is_empty() {
        out!(
            "predicates never produced (only from init, or nowhere): {}",
            a.never_produced.join(", ")
        );
    }
    if !a.never_required.is_empty() {
        out!(
            "predicates produced but never required: {}",
            a.never_required.join(", ")
        );
    }
}
