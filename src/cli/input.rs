//! Reading the command line's input files: UTF-8 text or a clear error naming the file.

use anyhow::{bail, Context};
use std::path::Path;

/// Reads a text file; a missing file or bytes that are not UTF-8 are errors naming the file and the
/// byte offset of the first invalid sequence.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    match String::from_utf8(bytes) {
        Ok(s) => Ok(s),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            bail!(
                "{}: not UTF-8 text (invalid byte sequence at byte offset {at})",
                path.display()
            )
        }
    }
}

/// A directory a session was journaled in, or a clear error naming it (before the journal is read).
pub fn session_dir(dir: &Path) -> anyhow::Result<()> {
    if !dir.is_dir() {
        bail!(
            "{}: no such directory; --resume takes the directory a run wrote (its --out)",
            dir.display()
        );
    }
    if !dir.join("journal.jsonl").is_file() {
        bail!(
            "{}: not a session directory (no journal.jsonl in it); --resume takes the directory a run wrote (its --out)",
            dir.display()
        );
    }
    Ok(())
}

/// `file:location: severity[code] message` for each error, as `check` and `compile` print them.
pub fn error_lines(path: &Path, diags: &[pddl_forge::diagnostic::Diagnostic]) -> Vec<String> {
    diags
        .iter()
        .filter(|d| d.is_error())
        .map(|d| {
            format!(
                "{}:{}: {}[{}] {}",
                path.display(),
                d.location(),
                d.severity,
                d.code,
                d.message
            )
        })
        .collect()
}

/// True when the text could not be used as a model at all (not JSON, or the wrong shape).
pub fn unusable(model_read: bool, diags: &[pddl_forge::diagnostic::Diagnostic]) -> bool {
    use pddl_forge::diagnostic::Code;
    !model_read
        || diags
            .iter()
            .any(|d| matches!(d.code, Code::InvalidJson | Code::WrongShape))
}
