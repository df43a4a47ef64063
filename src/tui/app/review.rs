//! The review overlay's keys: accept, reject, ask again with a note, edit the proposal, scroll,
//! switch to automatic mode, hide.

use super::{App, InputPurpose, Overlay};
use crate::pipeline::{Command, Decision, Pending};
use crate::tui::editor::EditTarget;
use crate::tui::keymap::{lookup, Action, Context};
use crate::tui::msg::Effect;
use crossterm::event::KeyEvent;

impl App {
    pub(super) fn on_review_key(&mut self, scroll: u16, k: KeyEvent) -> Vec<Effect> {
        let Some(a) = lookup(&[Context::Review], &k) else {
            self.overlay = Some(Overlay::Review { scroll });
            return Vec::new();
        };
        let decide = |app: &mut App, d: Decision| {
            app.review_waiting = false;
            vec![Effect::Command(Command::Decide(d))]
        };
        match a {
            Action::Accept => decide(self, Decision::Accept),
            Action::Reject => decide(
                self,
                Decision::Reject {
                    note: None,
                    ask_again: false,
                },
            ),
            Action::AskAgain => {
                self.overlay = Some(Overlay::Input {
                    purpose: InputPurpose::Note,
                    text: String::new(),
                });
                Vec::new()
            }
            Action::EditProposal => {
                let target = if matches!(self.run.pending, Some(Pending::PlanText(_))) {
                    EditTarget::PlanText
                } else {
                    EditTarget::Proposal
                };
                self.open_editor(target);
                Vec::new()
            }
            Action::Up => {
                self.overlay = Some(Overlay::Review {
                    scroll: scroll.saturating_sub(1),
                });
                Vec::new()
            }
            Action::Down => {
                self.overlay = Some(Overlay::Review {
                    scroll: scroll.saturating_add(1),
                });
                Vec::new()
            }
            Action::ToggleAuto => self.on_main_action(Action::ToggleAuto),
            _ => Vec::new(), // Close: the overlay stays hidden; `v` brings it back
        }
    }
}
