//! `pddl-forge validate`: simulate a plan on a task and report the first failing step or unmet goals.

use super::task_input;
use super::{input, Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::plan::{parse_plan, validate};
use std::path::PathBuf;

pub fn run(files: &[PathBuf], format: Format) -> anyhow::Result<u8> {
    let Some((plan_file, task_files)) = files.split_last() else {
        anyhow::bail!("expected DOMAIN.pddl PROBLEM.pddl PLAN (or MODEL.json PLAN)");
    };
    let Ok(task) = task_input::load_reported(task_files)? else {
        return Ok(EXIT_UNUSABLE);
    };
    let text = input::read_text(plan_file)?;
    let plan = match parse_plan(&text) {
        Ok(p) => p,
        Err(e) => {
            err!("{}:{}: {}", plan_file.display(), e.line, e.message);
            return Ok(EXIT_UNUSABLE);
        }
    };
    let v = validate(&task.model, &plan);
    match format {
        Format::Json => super::print_json(&v)?,
        Format::Human => out!("{}", v.summary()),
    }
    Ok(if v.valid { EXIT_OK } else { EXIT_PROBLEMS })
}
