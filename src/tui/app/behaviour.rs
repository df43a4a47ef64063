//! The behaviour stage from the app's side: which case or witness is selected, keeping it in view,
//! and what the stage's rows are made of (the current model's step-4 result only: a verdict is
//! never shown beside another model's).

use super::{App, Pane};
use crate::tui::behaviour_rows::{self, Stage};

/// The stage's selection.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageState {
    /// The selected entry (cases, then witnesses), clamped to what there is.
    pub sel: usize,
}

impl App {
    /// What the behaviour stage's rows are made of.
    pub fn stage(&self) -> Stage<'_> {
        Stage {
            summary: self.step4_summary(),
            sel: self.stage.sel,
        }
    }

    /// What the stage says when it has no result to show.
    pub fn stage_placeholder(&self) -> String {
        let has = self.run.tests.is_some() || !self.run.reference.is_empty();
        let (why, _) = crate::tui::step4_rows::placeholder(
            &self.run,
            self.viewing_other_iteration(),
            self.step4_elapsed(),
        );
        behaviour_rows::placeholder(has, &why)
    }

    /// ↑ ↓ in the stage: the previous or next case or witness, kept in view.
    pub(super) fn select_stage_entry(&mut self, delta: i32) {
        let n = self
            .step4_summary()
            .map_or(0, |s| behaviour_rows::entries(s).len());
        let sel = self.stage.sel.min(n.saturating_sub(1)) as i64 + delta as i64;
        self.stage.sel = sel.clamp(0, n.saturating_sub(1) as i64) as usize;
        self.follow_stage_entry();
    }

    /// Keeps the selected entry on screen (the view derives the same offset when it draws).
    pub(super) fn follow_stage_entry(&mut self) {
        let (w, h) = self.pane_inner(Pane::Behaviour);
        if h == 0 {
            return;
        }
        let i = Pane::Behaviour.index();
        self.scroll[i] = behaviour_rows::offset(&self.stage(), self.scroll[i], w, h);
    }
}
