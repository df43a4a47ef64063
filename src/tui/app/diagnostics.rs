//! The diagnostics pane's actions: jumping to a diagnostic's place in the model, asking for the
//! deterministic repairs, and choosing and applying the selected finding's fix (each proposed by the
//! engine and reviewed).

use super::{App, Pane};
use crate::diagnostic::{Applicability, Diagnostic, Fix};
use crate::pipeline::Command;
use crate::tui::json_lines::pointer_line;
use crate::tui::msg::Effect;

impl App {
    pub(super) fn jump_to_location(&mut self) {
        let at = self
            .filtered_diagnostics()
            .get(self.diag_sel)
            .map(|d| (d.path.clone(), d.line));
        let (Some((path, line)), Some(json)) = (at, self.shown_json()) else {
            return;
        };
        // A diagnostic with a line (an unreadable reply) is at that line of the text shown; else
        // its JSON pointer says where.
        let line = match line {
            Some(l) if l >= 1 && l <= json.lines().count() => Some(l - 1),
            Some(_) => None,
            None => pointer_line(json, &path),
        };
        self.highlight_line = line;
        match line {
            Some(l) => {
                self.scroll[Pane::Model.index()] = l.saturating_sub(3) as u16;
                self.focus = Pane::Model;
            }
            None => self.warn("this diagnostic has no place in the text shown"),
        }
    }

    /// `Enter` in the step-4 pane: the first step-4 finding (an unreachable goal before an
    /// unreachable action before the rest) is selected in the diagnostics pane and its root's
    /// entry shown in the model, as `Enter` there does.
    pub(super) fn jump_to_step4_finding(&mut self) {
        use crate::diagnostic::Code;
        let rank = |d: &crate::diagnostic::Diagnostic| match d.code {
            Code::UnreachableGoal => 0,
            Code::UnreachableAction => 1,
            _ => 2,
        };
        let Some(first) = self
            .shown_step4_findings()
            .iter()
            .enumerate()
            .min_by_key(|(i, d)| (rank(d), *i))
            .map(|(_, d)| d.clone())
        else {
            self.warn("step 4 found nothing to show in the model");
            return;
        };
        let at = |a: &App| a.filtered_diagnostics().iter().position(|d| **d == first);
        if at(self).is_none() {
            self.filter = super::Filter::All;
        }
        self.diag_sel = at(self).unwrap_or(0);
        self.jump_to_location();
        let n = self.shown_step4_findings().len();
        self.info(format!(
            "step 4: finding 1 of {n} shown in the model — 3 lists each"
        ));
    }

    /// `F`: the engine proposes the deterministic repairs, reviewed like any other proposal.
    pub(super) fn apply_repairs(&mut self) -> Vec<Effect> {
        if self.session.running() {
            self.warn("the engine is working: ask for repairs when it waits (or enable --repairs)");
            return Vec::new();
        }
        if self.session.review_waiting() {
            self.warn("decide the pending proposal first (v shows it)");
            return Vec::new();
        }
        if !self.session.engine_open() || self.current().is_none() {
            self.warn("no model to repair");
            return Vec::new();
        }
        vec![Effect::Command(Command::Repair)]
    }
}

/// Which finding an alternative fix was chosen for: its code, place and message.
fn finding_key(d: &Diagnostic) -> String {
    format!("{}\u{0}{}\u{0}{}", d.code, d.path, d.message)
}

impl App {
    /// The index of the fix shown for `d` (its diff in the pane, what `a` applies): the
    /// alternative chosen with `n` for this finding, else the first.
    pub fn shown_fix_index(&self, d: &Diagnostic) -> usize {
        match &self.shown_fix {
            Some((key, i)) if *key == finding_key(d) && *i < d.fixes.len() => *i,
            _ => 0,
        }
    }

    /// The selected finding and the fix shown for it.
    fn selected_fix(&self) -> Option<(Diagnostic, Fix)> {
        let d = self.filtered_diagnostics().get(self.diag_sel).copied()?;
        let f = d.fixes.get(self.shown_fix_index(d))?;
        Some((d.clone(), f.clone()))
    }

    /// `n`: the selected finding's next fix is shown (after the last, the first again).
    pub(super) fn next_fix(&mut self) {
        let Some(d) = self.filtered_diagnostics().get(self.diag_sel).copied() else {
            self.warn("no finding selected");
            return;
        };
        let n = d.fixes.len();
        if n < 2 {
            self.warn(match n {
                0 => "this finding has no fix (e edits the model by hand)",
                _ => "this finding has one fix only",
            });
            return;
        }
        let i = (self.shown_fix_index(d) + 1) % n;
        let (key, title) = (finding_key(d), d.fixes[i].title.clone());
        self.shown_fix = Some((key, i));
        self.info(format!("fix {} of {n}: {title} (a applies it)", i + 1));
    }

    /// `a`: the shown fix is applied to a draft of the current model by the engine, which checks it
    /// and proposes it for review like a correction. A placeholder fix is refused, naming what
    /// only the human can fill in (`e` edits the entry by hand).
    pub(super) fn apply_fix(&mut self) -> Vec<Effect> {
        if self.session.running() {
            self.warn("the engine is working: apply a fix when it waits");
            return Vec::new();
        }
        if self.session.review_waiting() {
            self.warn("decide the pending proposal first (v shows it)");
            return Vec::new();
        }
        if let Some(i) = self.viewing_other_iteration() {
            self.warn(format!(
                "iteration {i} is shown: fixes apply to the current model (L returns to it)"
            ));
            return Vec::new();
        }
        let Some(fingerprint) = self.current().map(|c| c.fingerprint.clone()) else {
            self.warn("no model to apply a fix to");
            return Vec::new();
        };
        if !self.session.engine_open() {
            self.warn("no session is open");
            return Vec::new();
        }
        let Some((d, fix)) = self.selected_fix() else {
            self.warn("this finding has no fix (e edits the model by hand)");
            return Vec::new();
        };
        if fix.applicability == Applicability::Placeholder {
            let what: Vec<String> = fix
                .patch
                .iter()
                .filter_map(|op| match op {
                    crate::patch::Op::Add {
                        path,
                        placeholder: Some(p),
                        ..
                    }
                    | crate::patch::Op::Replace {
                        path,
                        placeholder: Some(p),
                        ..
                    } => Some(format!("{p} at {path}")),
                    _ => None,
                })
                .collect();
            self.warn(format!(
                "\"{}\" needs a value only you know: {} — e edits the model (n shows another fix)",
                fix.title,
                what.join("; ")
            ));
            return Vec::new();
        }
        self.info(format!(
            "applying \"{}\" to a draft: review it (a accepts, r rejects)",
            fix.title
        ));
        vec![Effect::Command(Command::ApplyFix {
            fingerprint,
            code: d.code,
            path: d.path.clone(),
            fix,
        })]
    }
}
