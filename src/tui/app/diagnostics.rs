//! The diagnostics pane's actions: jumping to a diagnostic's place in the model and asking for the
//! deterministic repairs (proposed by the engine and reviewed).

use super::{App, Pane};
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
