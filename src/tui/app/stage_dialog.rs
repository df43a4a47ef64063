//! The behaviour stage's dialog for the run's test suite (`t`) and reference (`d`): a path field
//! prefilled with what the run has, sent to the engine on `Enter` (which reads the files, journals
//! the choice and runs the behaviour checks again), kept open with the engine's reason when the
//! files cannot be used; an empty field clears the choice.

use super::{App, Overlay};
use crate::pipeline::Command;
use crate::tui::msg::Effect;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::PathBuf;

/// What the dialog chooses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choosing {
    Suite,
    Reference,
}

/// The dialog: the path(s) typed, why the last ones could not be used, and whether the engine is
/// reading them now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChooseDialog {
    pub what: Choosing,
    pub text: String,
    pub error: Option<String>,
    pub checking: bool,
}

/// The longest text the field takes.
const MAX_FIELD: usize = 4000;

impl App {
    /// `t` / `d` in the stage: the dialog, prefilled with the run's suite or reference.
    pub(super) fn open_choose(&mut self, what: Choosing) {
        if !self.session.engine_open() {
            self.warn("no session is open: start or resume one first");
            return;
        }
        let text = match what {
            Choosing::Suite => self.run.tests.as_deref().map(quote).unwrap_or_default(),
            Choosing::Reference => self
                .run
                .reference
                .iter()
                .map(|p| quote(p))
                .collect::<Vec<_>>()
                .join(" "),
        };
        self.overlay = Some(Overlay::Choose(ChooseDialog {
            what,
            text,
            error: None,
            checking: false,
        }));
    }

    pub(super) fn on_choose_key(&mut self, mut d: ChooseDialog, k: KeyEvent) -> Vec<Effect> {
        let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
        match k.code {
            KeyCode::Esc => return Vec::new(),
            KeyCode::Enter if !d.checking => return self.submit_choice(d),
            KeyCode::Backspace => {
                d.text.pop();
            }
            KeyCode::Char('u') if ctrl => d.text.clear(),
            KeyCode::Char(c) if !ctrl && d.text.len() < MAX_FIELD => d.text.push(c),
            _ => {}
        }
        self.overlay = Some(Overlay::Choose(d));
        Vec::new()
    }

    /// The typed paths to the engine (`~` is the home directory); the dialog waits for its answer.
    fn submit_choice(&mut self, mut d: ChooseDialog) -> Vec<Effect> {
        if self.run.in_flight.is_some() {
            d.error =
                Some("an LLM call is running: choose once it has answered (Esc cancels it)".into());
            self.overlay = Some(Overlay::Choose(d));
            return Vec::new();
        }
        let words = split_paths(&d.text);
        let paths = words
            .iter()
            .map(|w| super::input::expand_home(w, self.opts.home.as_deref()))
            .collect::<Option<Vec<PathBuf>>>();
        let Some(paths) = paths else {
            d.error = Some(
                "cannot expand ~: the home directory is not known (type the full path)".into(),
            );
            self.overlay = Some(Overlay::Choose(d));
            return Vec::new();
        };
        let command = match d.what {
            Choosing::Suite if paths.len() > 1 => {
                d.error = Some(format!(
                    "{} paths: a suite is one manifest (quote a path with spaces)",
                    paths.len()
                ));
                self.overlay = Some(Overlay::Choose(d));
                return Vec::new();
            }
            Choosing::Suite => Command::ChooseSuite(paths.into_iter().next()),
            Choosing::Reference => Command::ChooseReference(paths),
        };
        d.error = None;
        d.checking = true;
        self.overlay = Some(Overlay::Choose(d));
        vec![Effect::Command(command)]
    }

    /// The engine's answer: the dialog closes on success (said on the message line), or shows why
    /// the files cannot be used.
    pub(super) fn on_behaviour_chosen(&mut self, r: Result<String, String>) {
        if let Some(Overlay::Align(ed)) = &mut self.overlay {
            match r {
                Ok(said) => {
                    self.overlay = None;
                    self.info(said);
                }
                Err(why) => {
                    ed.checking = false;
                    ed.error = Some(why.clone());
                    self.error(why);
                }
            }
            return;
        }
        let open = match &mut self.overlay {
            Some(Overlay::Choose(d)) => Some(d),
            _ => None,
        };
        match r {
            Ok(said) => {
                if open.is_some() {
                    self.overlay = None;
                }
                self.info(said);
            }
            Err(why) => {
                if let Some(d) = open {
                    d.checking = false;
                    d.error = Some(why.clone());
                }
                self.error(why);
            }
        }
    }
}

/// A path as the field shows it: in double quotes when it has a space.
fn quote(p: &str) -> String {
    if p.contains(char::is_whitespace) {
        format!("\"{p}\"")
    } else {
        p.to_string()
    }
}

/// The paths typed: separated by blanks, a path with blanks in double quotes.
pub fn split_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in text.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            c => {
                word.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(word);
    }
    out.retain(|w| !w.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::{quote, split_paths};

    #[test]
    fn paths_split_on_blanks_and_keep_quoted_blanks() {
        assert_eq!(split_paths("  a.pddl   b.pddl "), ["a.pddl", "b.pddl"]);
        assert_eq!(
            split_paths("\"/my dir/d.pddl\" p.pddl"),
            ["/my dir/d.pddl", "p.pddl"]
        );
        assert!(split_paths("   ").is_empty());
        assert!(split_paths("\"\"").is_empty());
        let p = "/a b/suite.ptest.json";
        assert_eq!(split_paths(&quote(p)), [p]);
    }
}
