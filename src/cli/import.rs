//! `pddl-forge import`: PDDL domain (and problem) files to a JSON model.

use super::{input, EXIT_OK, EXIT_UNUSABLE};
use pddl_forge::model::to_json_string;
use pddl_forge::pddl::{import, Source};
use std::path::Path;

fn source(path: &Path) -> anyhow::Result<Source> {
    Ok(Source {
        name: path.display().to_string(),
        text: input::read_text(path)?,
    })
}

pub fn run(domain: &Path, problem: Option<&Path>, out: Option<&Path>) -> anyhow::Result<u8> {
    let d = source(domain)?;
    let p = problem.map(source).transpose()?;
    for s in std::iter::once(&d).chain(p.as_ref()) {
        if s.text.trim_start().starts_with('{') {
            err!(
                "{}: this is a JSON model, not PDDL; `import` reads PDDL files (check, compile, plan \
                 and analyze take MODEL.json as it is)",
                s.name
            );
            return Ok(EXIT_UNUSABLE);
        }
    }
    let imported = match import(&d, p.as_ref()) {
        Ok(i) => i,
        Err(e) => {
            err!("{e}");
            return Ok(EXIT_UNUSABLE);
        }
    };
    for w in &imported.warnings {
        err!("{w}");
    }
    let json = to_json_string(&imported.model);
    match out {
        Some(path) => {
            pddl_forge::atomic::write_atomic(path, json.as_bytes())?;
            err!("wrote {}", path.display());
        }
        None => super::write_stdout(&pddl_forge::text::escape_json(&json)),
    }
    Ok(EXIT_OK)
}
