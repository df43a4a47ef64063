//! Loading a planning task for `plan`, `analyze` and `validate`: either one JSON model or a PDDL domain
//! and problem, always ending as a checked `Model` (or a reported reason why it cannot be used).

use super::input;
use pddl_forge::check::findings_of_text;
use pddl_forge::diagnostic::Diagnostic;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use std::path::{Path, PathBuf};

/// Where the task came from: the PDDL files are kept so Fast Downward can read the originals.
pub struct Task {
    pub model: Model,
    pub pddl: Option<(PathBuf, PathBuf)>,
    pub warnings: Vec<String>,
}

/// Why a task could not be used; printed as is, exit code 2.
pub struct Unusable(pub String);

pub fn is_json(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

fn errors_text(path: &Path, diags: &[Diagnostic]) -> String {
    let errors = input::error_lines(path, diags);
    format!(
        "{}\n{}: {} error(s); run `pddl-forge check` for suggestions",
        errors.join("\n"),
        path.display(),
        errors.len()
    )
}

/// The errors of an imported domain and problem, located in the model made from them.
fn pair_errors_text(domain: &Path, problem: &Path, diags: &[Diagnostic]) -> String {
    let label = PathBuf::from(format!("{} + {}", domain.display(), problem.display()));
    let errors = input::error_lines(&label, diags);
    format!(
        "{}\n{}: {} consistency error(s) in the task these files make; not planned (for \
         suggestions: pddl-forge import {} {} --out MODEL.json, then pddl-forge check MODEL.json)",
        errors.join("\n"),
        label.display(),
        errors.len(),
        domain.display(),
        problem.display()
    )
}

/// Loads the task as `load` does and reports on stderr: why it is unusable, or its import warnings.
pub fn load_reported(files: &[PathBuf]) -> anyhow::Result<Result<Task, Unusable>> {
    let task = load(files)?;
    match &task {
        Ok(t) => t.warnings.iter().for_each(|w| err!("{w}")),
        Err(u) => err!("{}", u.0),
    }
    Ok(task)
}

/// Loads `[MODEL.json]` or `[DOMAIN.pddl, PROBLEM.pddl]`.
fn load(files: &[PathBuf]) -> anyhow::Result<Result<Task, Unusable>> {
    match files {
        [model] if is_json(model) => {
            let text = input::read_text(model)?;
            let (m, diags) = findings_of_text(&text);
            match m {
                Some(m) if !pddl_forge::diagnostic::has_errors(&diags) => Ok(Ok(Task {
                    model: m,
                    pddl: None,
                    warnings: Vec::new(),
                })),
                _ => Ok(Err(Unusable(errors_text(model, &diags)))),
            }
        }
        [domain, problem] => {
            let d = Source::new(domain.display().to_string(), input::read_text(domain)?);
            let p = Source::new(problem.display().to_string(), input::read_text(problem)?);
            match import(&d, Some(&p)) {
                Ok(i) => {
                    // One verdict for one input: the pair is checked as `check` checks a model, and
                    // a task with errors is refused here rather than reported "unreachable".
                    let diags = pddl_forge::check::findings(&i.model);
                    if pddl_forge::diagnostic::has_errors(&diags) {
                        let mut text: Vec<String> =
                            i.warnings.iter().map(ToString::to_string).collect();
                        text.push(pair_errors_text(domain, problem, &diags));
                        return Ok(Err(Unusable(text.join("\n"))));
                    }
                    let warnings = i.warnings.iter().map(ToString::to_string).collect();
                    Ok(Ok(Task {
                        model: i.model,
                        pddl: Some((domain.clone(), problem.clone())),
                        warnings,
                    }))
                }
                Err(e) => Ok(Err(Unusable(e.to_string()))),
            }
        }
        _ => Ok(Err(Unusable(
            "expected MODEL.json, or DOMAIN.pddl PROBLEM.pddl".to_string(),
        ))),
    }
}
