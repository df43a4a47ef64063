//! The diagnostics pane's actions: jumping to a diagnostic's place in the model and applying the
//! deterministic repairs.

use super::{App, Pane};
use crate::tui::json_lines::pointer_line;

impl App {
    pub(super) fn jump_to_location(&mut self) {
        let path = self
            .filtered_diagnostics()
            .get(self.diag_sel)
            .map(|d| d.path.clone());
        let (Some(path), Some(json)) = (path, self.shown_json()) else {
            return;
        };
        let line = pointer_line(json, &path);
        self.highlight_line = line;
        if let Some(l) = line {
            self.scroll[Pane::Model.index()] = l.saturating_sub(3) as u16;
            self.focus = Pane::Model;
        }
    }

    pub(super) fn apply_repairs(&mut self) {
        if self.running {
            self.notice = Some("repairs apply to a model you own: wait for the run to finish (or enable --repairs)".into());
            return;
        }
        let Some(cur) = self.current().cloned() else {
            return;
        };
        let r = crate::check::repair(&cur.model);
        if r.edits.is_empty() {
            self.notice = Some("no deterministic repair applies".into());
            return;
        }
        let json = crate::model::to_json_string(&r.model);
        let n = r.edits.len();
        if self.open_model(&json).is_ok() {
            self.step4 = None;
            self.notice = Some(format!(
                "applied {n} repair(s): {}",
                r.edits
                    .iter()
                    .map(|e| e.description.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
    }
}
