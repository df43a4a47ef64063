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
