//! The review overlay's keys: accept, reject, ask again with a note, edit the proposal, scroll,
//! switch to automatic mode, hide.

use super::{App, InputPurpose, Overlay};
use crate::pipeline::{Command, Decision, Pending};
use crate::tui::editor::EditTarget;
use crate::tui::keymap::{lookup, Action, Context};
use crate::tui::msg::Effect;
use crate::tui::review_rows::{self, ReviewDiff};
use crossterm::event::KeyEvent;

impl App {
    pub(super) fn on_review_key(
        &mut self,
        scroll: [u16; 2],
        right: bool,
        k: KeyEvent,
    ) -> Vec<Effect> {
        self.overlay = Some(Overlay::Review { scroll, right });
        let Some(a) = lookup(&[Context::Review], &k) else {
            // Keys of every screen (help, quit, messages, suspend) work here too.
            return match lookup(&[Context::Global], &k) {
                Some(a @ (Action::Quit | Action::Help | Action::Messages | Action::Suspend)) => {
                    self.on_action(a)
                }
                _ => Vec::new(),
            };
        };
        let decide = |app: &mut App, d: Decision| {
            app.overlay = None;
            app.session.decided();
            vec![Effect::Command(Command::Decide(d))]
        };
        let page = (self.size.1 / 3).max(3) as i32;
        let unreadable = self.run.pending.is_none() && self.run.unreadable_review.is_some();
        match a {
            Action::Accept | Action::EditProposal if unreadable => {
                self.warn("the reply could not be read: nothing to accept or edit — n rejects it and asks again, r rejects it and stops");
                Vec::new()
            }
            Action::Accept => decide(self, Decision::Accept),
            Action::Reject => decide(self, Decision::RejectAndStop),
            Action::AskAgain => {
                self.overlay = Some(Overlay::Input {
                    purpose: InputPurpose::Note,
                    text: String::new(),
                });
                Vec::new()
            }
            Action::EditProposal => {
                self.overlay = None;
                let target = if matches!(self.run.pending, Some(Pending::PlanText(_))) {
                    EditTarget::PlanText
                } else {
                    EditTarget::Proposal
                };
                self.open_editor(target);
                Vec::new()
            }
            Action::FocusOther => {
                let model = matches!(self.run.pending, Some(Pending::Model { .. })) || unreadable;
                self.overlay = Some(Overlay::Review {
                    scroll,
                    right: model && !right,
                });
                Vec::new()
            }
            Action::Up => self.scroll_review(scroll, right, -1),
            Action::Down => self.scroll_review(scroll, right, 1),
            Action::PageUp => self.scroll_review(scroll, right, -page),
            Action::PageDown => self.scroll_review(scroll, right, page),
            Action::Top => self.scroll_review(scroll, right, -100_000),
            Action::Bottom => self.scroll_review(scroll, right, 100_000),
            Action::ToggleAuto => {
                self.overlay = None;
                self.on_main_action(Action::ToggleAuto)
            }
            _ => {
                // Close: the overlay stays hidden; `v` brings it back
                self.overlay = None;
                Vec::new()
            }
        }
    }

    /// What automatic mode decides about the review that waits: accept a proposal; reject an
    /// unreadable reply and ask again (it is fed back, as headless runs do).
    pub(super) fn auto_decision(&self) -> Decision {
        if self.run.pending.is_none() && self.run.unreadable_review.is_some() {
            Decision::Reject {
                note: None,
                ask_again: true,
            }
        } else {
            Decision::Accept
        }
    }

    /// Scrolls the focused review column, never past its last row.
    pub(super) fn scroll_review(
        &mut self,
        mut scroll: [u16; 2],
        right: bool,
        delta: i32,
    ) -> Vec<Effect> {
        let max = self.review_max_scroll();
        let i = usize::from(right);
        scroll[i] = (scroll[i] as i32 + delta).clamp(0, max[i] as i32) as u16;
        self.overlay = Some(Overlay::Review { scroll, right });
        Vec::new()
    }

    /// The run changed: a pending proposal's review is computed when it arrives, and kept while
    /// the same proposal waits.
    pub(super) fn refresh_review(&mut self) {
        self.review_diff = ReviewDiff::of(&self.run, self.review_diff.take());
        self.step4_findings = match (self.run.current.as_ref(), self.run.plan_for_current()) {
            (Some(c), Some(s)) => crate::pipeline::step4_findings::explained(&c.model, s),
            _ => Vec::new(),
        };
    }

    /// The furthest each review column scrolls at the terminal size.
    pub fn review_max_scroll(&self) -> [u16; 2] {
        review_rows::max_scroll(
            self.review_diff.as_ref(),
            self.run.pending.as_ref(),
            self.size,
        )
    }
}
