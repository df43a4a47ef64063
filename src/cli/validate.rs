//! `pddl-forge validate`: simulate a plan on a task and report the first failing step or unmet goals,
//! the plan's cost, and whether the cost the plan file states is that cost.

use super::schema::ValidateJson;
use super::{input, Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::plan::{parse_plan_file, validate_limited};
use std::path::PathBuf;

/// Validates under `--timeout` and the default memory bound (`plan::limits`); a limit that stops it
/// is said (exit 1), never a verdict.
pub fn run(files: &[PathBuf], timeout: f64, format: Format) -> anyhow::Result<u8> {
    let started = std::time::Instant::now();
    let Some((plan_file, task_files)) = files.split_last() else {
        anyhow::bail!("expected DOMAIN.pddl PROBLEM.pddl PLAN (or MODEL.json PLAN)");
    };
    let unusable = |why: &str| super::plan::unusable(format, why, ValidateJson::error);
    let task = match super::plan::task_or_exit(task_files, format, ValidateJson::error)? {
        Ok(t) => t,
        Err(code) => return Ok(code),
    };
    let text = input::read_text(plan_file)?;
    let file = match parse_plan_file(&text) {
        Ok(f) => f,
        Err(e) => {
            let why = format!("{}:{}: {}", plan_file.display(), e.line, e.message);
            err!("{why}");
            return unusable(&why);
        }
    };
    let limits = super::plan::limits(super::plan::left(timeout, started));
    let mut v = validate_limited(&task.model, &file.plan, &limits);
    v.check_stated_cost(file.stated_cost);
    match format {
        Format::Json => super::print_json(&ValidateJson::new(&v))?,
        Format::Human => out!("{}", v.summary()),
    }
    Ok(if v.model_error.is_some() {
        EXIT_UNUSABLE
    } else if v.valid {
        EXIT_OK
    } else {
        EXIT_PROBLEMS
    })
}
