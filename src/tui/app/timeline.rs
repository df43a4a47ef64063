//! The iteration timeline: stepping back and forth through the run's iterations and rolling back
//! to the one shown (a command the engine journals).

use super::App;
use crate::pipeline::Command;
use crate::tui::keymap::Action;
use crate::tui::msg::Effect;

impl App {
    pub(super) fn step_iteration(&mut self, a: Action) {
        let n = self.run.timeline.len();
        if n == 0 {
            self.notice = Some("no iterations yet".into());
            return;
        }
        let cur = self.view_iter.unwrap_or(n - 1);
        self.view_iter = match a {
            Action::IterPrev => Some(cur.saturating_sub(1)),
            Action::IterNext if cur + 1 >= n - 1 => None,
            Action::IterNext => Some(cur + 1),
            _ => None,
        };
        self.diag_sel = 0;
        self.highlight_line = None;
    }

    pub(super) fn roll_back(&mut self) -> Vec<Effect> {
        let Some(i) = self.view_iter else {
            self.notice = Some("step back with [ to the iteration to roll back to".into());
            return Vec::new();
        };
        if self
            .run
            .timeline
            .get(i)
            .and_then(|it| it.json.as_ref())
            .is_none()
        {
            self.notice = Some("that iteration has no readable model".into());
            return Vec::new();
        }
        if self.running {
            self.notice =
                Some("the engine is working; roll back when it waits for a review".into());
            return Vec::new();
        }
        if !self.engine {
            self.notice = Some("no session is open".into());
            return Vec::new();
        }
        self.view_iter = None;
        if self.review_waiting {
            self.review_waiting = false;
            self.overlay = None;
        }
        self.notice = Some(format!("rolled back to iteration {i}"));
        vec![Effect::Command(Command::RollBack { to: i })]
    }
}
