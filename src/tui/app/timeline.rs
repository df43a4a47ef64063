//! The iteration timeline: stepping back and forth through the run's iterations and rolling back
//! to the one shown (a command the engine journals).

use super::{App, Overlay};
use crate::pipeline::Command;
use crate::tui::keymap::Action;
use crate::tui::msg::Effect;

impl App {
    pub(super) fn step_iteration(&mut self, a: Action) {
        let n = self.run.timeline.len();
        if n == 0 {
            self.warn("no iterations yet");
            return;
        }
        // Stepping starts from what is shown: the viewed iteration, else the current model (after
        // a roll back that is not the latest proposal). `None` means "the current model".
        let here = self.current().map(|c| c.at);
        let cur = self.view_iter.or(here).unwrap_or(n - 1);
        let next = match a {
            Action::IterPrev => cur.saturating_sub(1),
            Action::IterNext => (cur + 1).min(n - 1),
            _ => here.unwrap_or(n - 1),
        };
        self.view_iter = if Some(next) == here || (here.is_none() && next == n - 1) {
            None
        } else {
            Some(next)
        };
        self.diag_sel = 0;
        self.highlight_line = None;
    }

    pub(super) fn roll_back(&mut self) -> Vec<Effect> {
        let Some(i) = self.view_iter else {
            self.warn("step back with [ to the iteration to roll back to");
            return Vec::new();
        };
        if self
            .run
            .timeline
            .get(i)
            .and_then(|it| it.json.as_ref())
            .is_none()
        {
            self.warn("that iteration has no readable model");
            return Vec::new();
        }
        if self.session.running() {
            self.warn("the engine is working; roll back when it waits for a review");
            return Vec::new();
        }
        if !self.session.engine_open() {
            self.warn("no session is open");
            return Vec::new();
        }
        if self.run.pending.is_some() {
            // The engine refuses too; said here at once, before anything is sent.
            self.warn(
                "a proposal waits for your review: accept or reject it first (v shows it), then roll back",
            );
            return Vec::new();
        }
        // The session directory is rewritten for the model rolled back to: files that belong only
        // to the current model (its PDDL, its plan) would go. Asked first, naming them.
        let removes = self.removed_by_roll_back(i);
        if !removes.is_empty() {
            self.overlay = Some(Overlay::ConfirmRollBack { to: i, removes });
            return Vec::new();
        }
        self.confirmed_roll_back(i)
    }

    pub(super) fn confirmed_roll_back(&mut self, i: usize) -> Vec<Effect> {
        self.view_iter = None;
        self.info(format!("rolled back to iteration {i}"));
        vec![Effect::Command(Command::RollBack { to: i })]
    }

    /// The session directory's files a roll back to `to` would remove: the state after it is the
    /// fold of the journal with that event, and its files are what the engine writes.
    fn removed_by_roll_back(&self, to: usize) -> Vec<String> {
        let Some(dir) = &self.session_dir else {
            return Vec::new();
        };
        let mut after = self.run.clone();
        after.apply(&crate::pipeline::Event::RolledBack {
            to,
            by: crate::pipeline::event::Actor::Human,
        });
        let files = crate::pipeline::outputs::files(&after);
        crate::pipeline::export_set::removed_by(dir, &files)
    }
}
