//! `pddl-forge plan`: run the built-in planner or the real Fast Downward and print the plan.

use super::schema::PlanJson;
use super::task_input::{self, Task};
use super::{Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::pddl::{compile_domain, compile_problem};
use pddl_forge::plan::{self, fast_downward, Limits, Outcome, PlanReport, Planner, Status};
use pddl_forge::planner_kind::PlannerKind;
use std::path::PathBuf;
use std::time::Duration;

/// Runs the chosen planner on a loaded task. Fast Downward reads the original PDDL files when the task
/// came from PDDL, else the compiled model.
pub fn solve(task: &Task, planner: PlannerKind, limits: &Limits) -> anyhow::Result<PlanReport> {
    match planner {
        PlannerKind::Builtin => Ok(plan::solve(&task.model, limits)),
        PlannerKind::FastDownward => {
            let driver = driver()?;
            match &task.pddl {
                Some((d, p)) => Ok(fast_downward::run(&driver, d, p, limits)),
                None => {
                    let dir = tempfile::tempdir()?;
                    let (d, p) = (
                        dir.path().join("domain.pddl"),
                        dir.path().join("problem.pddl"),
                    );
                    std::fs::write(&d, compile_domain(&task.model))?;
                    std::fs::write(&p, compile_problem(&task.model))?;
                    Ok(fast_downward::run(&driver, &d, &p, limits))
                }
            }
        }
    }
}

/// The planner `kind` names, with Fast Downward's driver found ([`driver`]).
pub fn planner(kind: PlannerKind) -> anyhow::Result<Planner> {
    Ok(match kind {
        PlannerKind::Builtin => Planner::Builtin,
        PlannerKind::FastDownward => Planner::FastDownward(driver()?),
    })
}

/// An input or a planner a command cannot use (already reported on stderr): with `--format json`
/// the command's document for it, `doc(why)`, on stdout; exit 2.
pub fn unusable<J: serde::Serialize>(
    format: Format,
    why: &str,
    doc: impl FnOnce(&str) -> J,
) -> anyhow::Result<u8> {
    if format == Format::Json {
        super::print_json(&doc(why))?;
    }
    Ok(EXIT_UNUSABLE)
}

/// An error that stops `plan` or `analyze` before the planner runs: with `--format json` it is
/// reported on stderr and as the command's document (exit 2); otherwise it ends the command.
fn refused<J: serde::Serialize>(
    format: Format,
    e: anyhow::Error,
    doc: impl FnOnce(&str) -> J,
) -> anyhow::Result<u8> {
    if format != Format::Json {
        return Err(e);
    }
    err!("{e:#}");
    unusable(format, &format!("{e:#}"), doc)
}

/// The task `files` name, or the exit code when it cannot be used ([`unusable`]).
pub fn task_or_exit<J: serde::Serialize>(
    files: &[PathBuf],
    format: Format,
    doc: impl FnOnce(&str) -> J,
) -> anyhow::Result<Result<Task, u8>> {
    Ok(match task_input::load_reported(files)? {
        Ok(t) => Ok(t),
        Err(u) => Err(unusable(format, &u.0, doc)?),
    })
}

/// The planner `kind` names, or the exit code when it cannot run ([`refused`]).
pub fn planner_or_exit<J: serde::Serialize>(
    kind: PlannerKind,
    format: Format,
    doc: impl FnOnce(&str) -> J,
) -> anyhow::Result<Result<Planner, u8>> {
    Ok(match planner(kind) {
        Ok(p) => Ok(p),
        Err(e) => Err(refused(format, e, doc)?),
    })
}

/// The Fast Downward driver, or why there is none: `FAST_DOWNWARD` must name the driver script
/// (`fast-downward.py`, or an executable wrapper), not its directory; without it, PATH is searched.
pub fn driver() -> anyhow::Result<PathBuf> {
    if let Some(p) = std::env::var_os("FAST_DOWNWARD") {
        let p = PathBuf::from(p);
        if p.is_dir() {
            anyhow::bail!(
                "FAST_DOWNWARD={} is a directory; it must name the driver script itself, e.g. {}",
                p.display(),
                p.join("fast-downward.py").display()
            );
        }
        if !p.is_file() {
            anyhow::bail!(
                "FAST_DOWNWARD={}: no such file; it must name Fast Downward's driver script \
                 fast-downward.py (install: scripts/install-fast-downward.sh prints its path)",
                p.display()
            );
        }
    }
    fast_downward::find_driver().ok_or_else(|| {
        anyhow::anyhow!(
            "Fast Downward not found: set FAST_DOWNWARD=/path/to/fast-downward.py or put fast-downward.py on PATH \
             (install: pip install up-fast-downward, or scripts/install-fast-downward.sh)"
        )
    })
}

/// What is left of `timeout` seconds since `started` (the command's start: loading and checking
/// the task count against its limit too), at least a millisecond.
pub fn left(timeout: f64, started: std::time::Instant) -> f64 {
    (timeout - started.elapsed().as_secs_f64()).max(0.001)
}

/// The planner limits for `--timeout` (already checked by `duration::seconds`; out-of-rule values
/// are clamped into it rather than trusted).
pub fn limits(timeout: f64) -> Limits {
    let t = if timeout.is_finite() {
        timeout.clamp(0.001, pddl_forge::llm::config::MAX_SECONDS)
    } else {
        pddl_forge::llm::config::MAX_SECONDS
    };
    Limits::standard(Duration::from_secs_f64(t))
}

/// The planner's run and, for a plan it found, the plan validated on the model within what is left
/// of the time limit (as step 4 asks). The built-in planner's plans come from simulating the
/// model's own ground actions, so for them this is a guard (over the task the planner compiled).
fn solve_validated(
    task: &Task,
    planner: PlannerKind,
    timeout: f64,
) -> anyhow::Result<(PlanReport, Option<Result<plan::Validation, Outcome>>)> {
    if planner == PlannerKind::Builtin {
        return Ok(plan::solve_validated(&task.model, &limits(timeout)));
    }
    let report = solve(task, planner, &limits(timeout))?;
    let v = report.outcome.plan().map(|p| {
        let left = (timeout - report.seconds).max(0.001);
        plan::validate_within(&task.model, p, &limits(left))
    });
    Ok((report, v))
}

/// The outcome once the plan's validation is read: a plan that does not validate, or (Fast
/// Downward's) whose plan file states another cost, is an error, never printed as solved. With the
/// plan's cost on the model when it counts as solved.
fn accepted(
    report: &PlanReport,
    validation: Option<Result<plan::Validation, Outcome>>,
) -> (Outcome, Option<plan::PlanCost>) {
    match validation {
        None => (report.outcome.clone(), None),
        Some(Err(o)) => (o, None),
        Some(Ok(mut v)) => match v.accept(&report.planner, report.stated_cost) {
            Ok(()) => (report.outcome.clone(), v.cost),
            Err(e) => (Outcome::Error(e.to_string()), None),
        },
    }
}

/// 0 solved; 1 unsolvable or a limit (time, memory, cancel); 2 unsupported or a planner error.
pub fn exit_code(status: Status) -> u8 {
    match status {
        Status::Solved => EXIT_OK,
        Status::Unsolvable | Status::TimeLimit | Status::MemoryLimit | Status::Cancelled => {
            EXIT_PROBLEMS
        }
        Status::Unsupported | Status::Error => EXIT_UNUSABLE,
    }
}

pub fn run(
    files: &[PathBuf],
    planner: PlannerKind,
    timeout: f64,
    format: Format,
    improve: bool,
) -> anyhow::Result<u8> {
    let started = std::time::Instant::now();
    let doc = |why: &str| PlanJson::unusable(planner.name(), why);
    if improve && planner != PlannerKind::Builtin {
        let why = "--improve is the built-in planner's (Fast Downward's anytime search is its \
                   `--alias lama`, which this command does not run)";
        return refused(format, anyhow::anyhow!(why), doc);
    }
    let task = match task_or_exit(files, format, doc)? {
        Ok(t) => t,
        Err(code) => return Ok(code),
    };
    let mut improvement = None;
    let solved = if improve {
        let quiet = format == Format::Json;
        let (r, v, i) =
            plan::solve_improving(&task.model, &limits(left(timeout, started)), |_, p| {
                if !quiet {
                    err!(
                        "plan {}: {} steps, cost {} at {:.3} s{}",
                        p.iteration,
                        p.length,
                        p.cost,
                        p.seconds,
                        p.weight
                            .map(|w| format!(" (weight {w})"))
                            .unwrap_or_default()
                    );
                }
            });
        improvement = i;
        Ok((r, v))
    } else {
        solve_validated(&task, planner, left(timeout, started))
    };
    let (mut report, validation) = match solved {
        Ok(r) => r,
        Err(e) => return refused(format, e, doc),
    };
    let cost;
    (report.outcome, cost) = accepted(&report, validation);
    if report.outcome.status() != Status::Solved {
        improvement = None;
    }
    if let (Some(i), Format::Human) = (&improvement, format) {
        err!(
            "improvement: {} plan(s), reporting plan {}; {}",
            i.plans.len(),
            i.chosen,
            i.ended_message
        );
    }
    match format {
        Format::Json => super::print_json(&PlanJson::new(&report, cost).with(improvement))?,
        Format::Human => match &report.outcome {
            Outcome::Solved(p) => {
                for s in &p.steps {
                    out!("{s}");
                }
                if let Some(c) = cost {
                    out!("; cost = {c}");
                }
                err!(
                    "{}: solved in {:.3} s ({}, {} states expanded); the plan validates on the model",
                    report.planner,
                    report.seconds,
                    plan::steps(p.steps.len()),
                    report.expanded
                );
            }
            o => err!(
                "{}: {} after {:.3} s: {}",
                report.planner,
                o.status(),
                report.seconds,
                o.message()
            ),
        },
    }
    Ok(exit_code(report.outcome.status()))
}
