//! Deciding how sure a fix is by applying it: a patch that does not apply to the model as written
//! is dropped; a `machine` fix stays `machine` only when the checked result has fewer findings of
//! its code and no more errors of any code; then the fixes go best first and the suggestion names
//! the first.

use super::trial::Trier;
use crate::diagnostic::{Applicability, Code, Diagnostic, Severity};
use crate::model::ReadOutcome;
use std::collections::HashMap;

/// Errors by code, and findings of every severity by code.
#[derive(Default)]
pub(crate) struct Tally {
    errors: HashMap<Code, usize>,
    all: HashMap<Code, usize>,
}

impl Tally {
    pub(crate) fn of(diags: &[Diagnostic]) -> Tally {
        let mut t = Tally::default();
        for d in diags {
            *t.all.entry(d.code).or_default() += 1;
            if d.severity == Severity::Error {
                *t.errors.entry(d.code).or_default() += 1;
            }
        }
        t
    }
    /// `self` (after a fix) lost a finding of `code` and gained no error.
    pub(crate) fn improves_on(&self, before: &Tally, code: Code) -> bool {
        let n = |m: &HashMap<Code, usize>, c: &Code| m.get(c).copied().unwrap_or(0);
        n(&self.all, &code) < n(&before.all, &code)
            && self.errors.iter().all(|(c, k)| *k <= n(&before.errors, c))
    }
}

/// Verifies the fixes of `diags`, the findings of the model `trier` applies patches to; `recheck`
/// checks what reading a patched document gives (without proposing fixes).
pub(crate) fn verify<T: Trier>(
    trier: &T,
    diags: &mut [Diagnostic],
    recheck: &dyn Fn(ReadOutcome) -> Vec<Diagnostic>,
) {
    let before = Tally::of(diags);
    for d in diags.iter_mut() {
        let code = d.code;
        d.fixes.retain_mut(|f| {
            let Some(doc) = trier.apply(&f.patch) else {
                return false;
            };
            if f.applicability == Applicability::Machine
                && !Tally::of(&recheck(trier.read(doc))).improves_on(&before, code)
            {
                f.applicability = Applicability::Maybe;
            }
            true
        });
        d.fixes.sort_by_key(|f| f.applicability);
    }
    name_first_fixes(diags);
}

/// Without the document as written the fixes cannot be tried: none stays `machine`.
pub(crate) fn unverified(diags: &mut [Diagnostic]) {
    for d in diags.iter_mut() {
        for f in &mut d.fixes {
            if f.applicability == Applicability::Machine {
                f.applicability = Applicability::Maybe;
            }
        }
        d.fixes.sort_by_key(|f| f.applicability);
    }
    name_first_fixes(diags);
}

/// The suggestion keeps the paper's words and names the first fix.
fn name_first_fixes(diags: &mut [Diagnostic]) {
    for d in diags.iter_mut() {
        if let Some(f) = d.fixes.first() {
            d.suggestion = format!(
                "{} First fix ({}): {}.",
                d.suggestion, f.applicability, f.title
            );
        }
    }
}
