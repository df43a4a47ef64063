//! The editor overlay: opening it on the model, the textual plan or a proposal, and its keys
//! (re-check, submit only what parses, leave).

use super::{App, Overlay};
use crate::pipeline::{Command, Decision, Pending};
use crate::tui::editor::{EditTarget, Editor, Prompt};
use crate::tui::keymap::{lookup, Action, Context};
use crate::tui::msg::Effect;
use crossterm::event::KeyEvent;

fn decide(d: Decision) -> Effect {
    Effect::Command(Command::Decide(d))
}

impl App {
    pub(super) fn open_editor(&mut self, target: EditTarget) {
        let text = match target {
            EditTarget::PlanText => {
                match &self.run.pending {
                    Some(Pending::PlanText(t)) if self.session.review_waiting() => t.clone(),
                    _ => {
                        self.warn("the textual plan can be edited while it waits for review, before step 2");
                        return;
                    }
                }
            }
            EditTarget::Model => match self.current() {
                Some(c) if !self.session.running() || self.session.review_waiting() => {
                    c.json.clone()
                }
                Some(_) => {
                    self.warn("the engine is working; edit when it waits for a review");
                    return;
                }
                None => return,
            },
            EditTarget::Proposal => match &self.run.pending {
                Some(Pending::Model { current, .. }) => current.json.clone(),
                _ => return,
            },
        };
        // Reached by Enter from a diagnostic, it opens at that entry (the line highlighted in the
        // model pane, when the pane shows this text).
        let at = self
            .highlight_line
            .filter(|_| self.shown_json() == Some(text.as_str()));
        let mut ed = Editor::new(target, &text);
        if let Some(line) = at {
            ed = ed.at_line(line);
        }
        self.overlay = Some(Overlay::Editor(Box::new(ed)));
    }

    pub(super) fn on_editor_key(&mut self, mut ed: Box<Editor>, k: KeyEvent) -> Vec<Effect> {
        // The go-to-line or find prompt takes every key until Enter or Esc closes it.
        if ed.prompt.is_some() {
            ed.prompt_key(k);
            self.overlay = Some(Overlay::Editor(ed));
            return Vec::new();
        }
        let action = lookup(&[Context::Editor], &k);
        if action != Some(Action::Close) {
            ed.confirm_leave = false;
        }
        match action {
            Some(Action::Close) if ed.edited() && !ed.confirm_leave => {
                ed.confirm_leave = true;
                ed.message =
                    Some("unsubmitted edits: Esc again discards them · Ctrl-S submits".into());
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(a @ (Action::Up | Action::Down)) => {
                ed.scroll_diagnostics(if a == Action::Up { -1 } else { 1 }, 1);
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(Action::Close) => {
                if ed.target != EditTarget::Model && self.session.review_waiting() {
                    self.overlay = Some(Overlay::Review {
                        scroll: [0, 0],
                        right: false,
                    });
                }
                Vec::new()
            }
            Some(a @ (Action::GoToLine | Action::Find)) => {
                ed.open_prompt(if a == Action::GoToLine {
                    Prompt::GoToLine
                } else {
                    Prompt::Find
                });
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(Action::FindNext) => {
                ed.find_next();
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(Action::Recheck) => {
                ed.recheck();
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
            Some(Action::Submit) => {
                ed.recheck();
                let text = ed.text();
                match ed.target {
                    EditTarget::PlanText => {
                        self.session.decided();
                        vec![decide(Decision::Replace(text))]
                    }
                    _ if !ed.parses => {
                        ed.message = Some(
                            "the model does not parse yet; fix the errors marked below".into(),
                        );
                        self.overlay = Some(Overlay::Editor(ed));
                        Vec::new()
                    }
                    EditTarget::Proposal => {
                        self.session.decided();
                        vec![decide(Decision::Replace(text))]
                    }
                    // The engine replaces a waiting proposal, or keeps the edit as the current
                    // model, and journals it.
                    EditTarget::Model => {
                        self.session.decided();
                        self.info("edited model sent: it is checked and kept");
                        vec![Effect::Command(Command::Edit(text))]
                    }
                }
            }
            _ => {
                ed.input(k);
                self.overlay = Some(Overlay::Editor(ed));
                Vec::new()
            }
        }
    }
}
