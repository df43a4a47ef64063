//! `pddl-forge compile`: a JSON model without errors to `domain.pddl` and `problem.pddl`.

use super::{input, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::check::findings_of_text;
use pddl_forge::diagnostic::has_errors;
use pddl_forge::pddl::{compile_domain, compile_problem};
use std::path::Path;

pub fn run(path: &Path, out: &Path) -> anyhow::Result<u8> {
    let text = input::read_text(path)?;
    let (model, diags) = findings_of_text(&text);
    let errors = input::error_lines(path, &diags);
    let unusable = input::unusable(model.is_some(), &diags);
    let model = match model {
        Some(m) if !unusable && !has_errors(&diags) => m,
        _ => {
            for e in &errors {
                err!("{e}");
            }
            if unusable {
                return Ok(EXIT_UNUSABLE);
            }
            err!(
                "{}: {} error(s); not compiled (run `pddl-forge check` for suggestions)",
                path.display(),
                errors.len()
            );
            return Ok(EXIT_PROBLEMS);
        }
    };
    let domain = out.join("domain.pddl");
    let problem = out.join("problem.pddl");
    pddl_forge::atomic::write_atomic(&domain, compile_domain(&model).as_bytes())?;
    pddl_forge::atomic::write_atomic(&problem, compile_problem(&model).as_bytes())?;
    let warnings = diags.len() - errors.len();
    out!(
        "wrote {} and {} ({warnings} warning(s))",
        domain.display(),
        problem.display()
    );
    Ok(EXIT_OK)
}
