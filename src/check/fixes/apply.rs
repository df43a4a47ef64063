//! Applying the `machine` fixes of a model file one at a time (`check --fix`): each is applied to the
//! JSON as written, the result checked again, and a fix that adds an error taken back. What the
//! reader could not read stays as written: the patches touch only the entries they name.

use super::verify::Tally;
use crate::diagnostic::{Applicability, Code, Diagnostic};
use crate::patch::{self, Op};
use serde::Serialize;
use serde_json::Value;
use std::collections::HashSet;

/// At most this many fixes are applied to one model.
pub const MAX_APPLIED: usize = 200;

/// One fix applied to the model.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Applied {
    /// The code of the finding it resolves.
    pub code: Code,
    /// The finding's pointer (in the document as it was when the fix was applied).
    pub path: String,
    pub title: String,
    pub patch: Vec<Op>,
}

/// The document after the fixes, what was applied (in order) and the findings of the result.
#[derive(Clone, Debug)]
pub struct FixRun {
    pub document: Value,
    pub applied: Vec<Applied>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Applies the `machine` fixes of the document's findings, first finding first, checking again
/// after each; a fix after which an error count rose is taken back and not tried again.
pub fn apply_machine_fixes(source: &Value) -> FixRun {
    let mut doc = source.clone();
    let mut diags = super::super::check_value(&doc).1;
    let mut applied = Vec::new();
    let mut refused: HashSet<String> = HashSet::new();
    while applied.len() < MAX_APPLIED {
        let next = diags.iter().find_map(|d| {
            d.fixes
                .iter()
                .filter(|f| f.applicability == Applicability::Machine)
                .find(|f| !refused.contains(&key(&f.patch)))
                .map(|f| (d, f))
        });
        let Some((d, f)) = next else {
            break;
        };
        let mut new = doc.clone();
        let after = match patch::apply(&mut new, &f.patch) {
            Ok(()) => super::super::check_value(&new).1,
            Err(_) => {
                refused.insert(key(&f.patch));
                continue;
            }
        };
        if !Tally::of(&after).improves_on(&Tally::of(&diags), d.code) {
            refused.insert(key(&f.patch));
            continue;
        }
        applied.push(Applied {
            code: d.code,
            path: d.path.clone(),
            title: f.title.clone(),
            patch: f.patch.clone(),
        });
        doc = new;
        diags = after;
    }
    FixRun {
        document: doc,
        applied,
        diagnostics: diags,
    }
}

fn key(ops: &[Op]) -> String {
    serde_json::to_string(ops).unwrap_or_default()
}
