//! `pddl-forge check`: diagnostics for a JSON model with their fixes, optionally applying the
//! `machine` ones (`--fix`).

use super::{input, Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::check::check_text;
use pddl_forge::check::fixes::{apply_machine_fixes, Applied};
use pddl_forge::diagnostic::{has_errors, Counts, Diagnostic};
use std::path::Path;

pub fn run(path: &Path, format: Format, fix: bool, out: Option<&Path>) -> anyhow::Result<u8> {
    let text = input::read_text(path)?;
    if looks_like_pddl(&text) {
        err!(
            "{}: this is PDDL, not a JSON model; `check` reads a JSON model: convert it with \
             `pddl-forge import DOMAIN.pddl [PROBLEM.pddl] --out MODEL.json` (plan and analyze \
             take the PDDL files as they are)",
            path.display()
        );
        return Ok(EXIT_UNUSABLE);
    }
    let (model, diags) = check_text(&text);
    let unusable = input::unusable(model.is_some(), &diags);
    let mut edits = Vec::new();
    let mut final_diags = diags.clone();
    if fix {
        if let (Some(_), Some(out)) = (&model, out) {
            if !unusable {
                let json = pddl_forge::model::extract::extract_json(&text).1;
                let source: serde_json::Value = serde_json::from_str(json)?;
                let run = apply_machine_fixes(&source);
                // Nothing applied: the copy is the file as it was, byte for byte.
                let bytes = if run.applied.is_empty() {
                    text.clone().into_bytes()
                } else {
                    let mut t = serde_json::to_string_pretty(&run.document)?;
                    t.push('\n');
                    t.into_bytes()
                };
                pddl_forge::atomic::write_atomic(out, &bytes)?;
                final_diags = run.diagnostics;
                edits = run.applied;
            }
        }
    }
    match format {
        Format::Json => {
            let applied = (fix && !unusable).then_some(edits.as_slice());
            super::print_json(&super::schema::CheckJson::new(&final_diags, applied))?;
        }
        Format::Human => print_human(path, &diags, fix.then_some((&edits, &final_diags)), out),
    }
    Ok(if unusable {
        EXIT_UNUSABLE
    } else if has_errors(&final_diags) {
        EXIT_PROBLEMS
    } else {
        EXIT_OK
    })
}

/// PDDL text: its first token (after `;` comments) is `(`; a JSON model never starts so (the model
/// reader finds an object inside prose, but not one opening with a parenthesis).
fn looks_like_pddl(text: &str) -> bool {
    let mut rest = text.trim_start_matches('\u{feff}');
    loop {
        rest = rest.trim_start();
        if let Some(comment) = rest.strip_prefix(';') {
            rest = comment.split_once('\n').map_or("", |(_, r)| r);
        } else {
            return rest.starts_with('(');
        }
    }
}

/// The suggestion as a person reads it: the reader's advice for invalid JSON is written for the
/// LLM ("Answer with ..."); a person is told what the file must be.
fn human_suggestion(d: &Diagnostic) -> std::borrow::Cow<'_, str> {
    if d.code == pddl_forge::diagnostic::Code::InvalidJson {
        "Make the file one complete JSON object (double-quoted keys and strings, commas between \
         entries, no comments, every bracket closed), as in the model format."
            .into()
    } else {
        d.suggestion.as_str().into()
    }
}

fn print_human(
    path: &Path,
    diags: &[Diagnostic],
    fixed: Option<(&Vec<Applied>, &Vec<Diagnostic>)>,
    out: Option<&Path>,
) {
    let file = path.display();
    for d in diags {
        out!(
            "{file}:{}: {}[{}] {}",
            d.location(),
            d.severity,
            d.code,
            d.message
        );
        out!("    suggestion: {}", human_suggestion(d));
        for f in &d.fixes {
            out!("    fix ({}): {}", f.applicability, f.title);
        }
    }
    let c = Counts::of(diags);
    out!("{file}: {} error(s), {} warning(s)", c.errors, c.warnings);
    if let Some((edits, after)) = fixed {
        let out = out.map(|p| p.display().to_string()).unwrap_or_default();
        if edits.is_empty() {
            out!("no machine-applicable fix; wrote an unchanged copy to {out}");
        } else {
            out!("applied {} fix(es), wrote {out}:", edits.len());
            for e in edits {
                out!("  {} [{}] {}", e.path, e.code, e.title);
                let patch = serde_json::to_string(&e.patch).unwrap_or_default();
                out!("    patch: {}", pddl_forge::text::sanitize(&patch));
            }
        }
        let c = Counts::of(after);
        out!(
            "{out}: {} error(s), {} warning(s) after the fixes",
            c.errors,
            c.warnings
        );
    }
}

#[cfg(test)]
mod tests {
    use super::looks_like_pddl;

    #[test]
    fn pddl_is_told_from_a_json_model() {
        assert!(looks_like_pddl("(define (domain x))"));
        assert!(looks_like_pddl(
            "; a comment\n  ; another\n(in-package \"PDDL\")"
        ));
        assert!(!looks_like_pddl("{\"domain\": \"x\"}"));
        assert!(!looks_like_pddl("Here is the model:\n```json\n{}\n```"));
        assert!(!looks_like_pddl(""));
    }
}
