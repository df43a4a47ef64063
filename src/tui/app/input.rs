//! The one-line inputs (a note for "ask again", a goal of one's own) and the export dialog: its
//! keys, the export effect and its result.

use super::{App, InputPurpose, Overlay};
use crate::pipeline::{Command, Decision};
use crate::tui::msg::{Effect, ExportError};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::PathBuf;

impl App {
    pub(super) fn on_input_key(
        &mut self,
        purpose: InputPurpose,
        mut text: String,
        k: KeyEvent,
    ) -> Vec<Effect> {
        match k.code {
            KeyCode::Esc => {
                if purpose == InputPurpose::Note {
                    self.overlay = Some(Overlay::Review {
                        scroll: [0, 0],
                        right: false,
                    });
                }
                Vec::new()
            }
            KeyCode::Enter => match purpose {
                InputPurpose::Note => {
                    self.session.decided();
                    let note = (!text.trim().is_empty()).then(|| text.trim().to_string());
                    vec![Effect::Command(Command::Decide(Decision::Reject {
                        note,
                        ask_again: true,
                    }))]
                }
                InputPurpose::Goal if text.trim().is_empty() => {
                    self.overlay = Some(Overlay::Input { purpose, text });
                    Vec::new()
                }
                InputPurpose::Goal => self.start_run(text.trim().to_string(), None),
            },
            KeyCode::Backspace => {
                text.pop();
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
            KeyCode::Char(c) if !k.modifiers.contains(KeyModifiers::CONTROL) => {
                if text.len() < 4000 {
                    text.push(c);
                }
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
            _ => {
                self.overlay = Some(Overlay::Input { purpose, text });
                Vec::new()
            }
        }
    }

    pub(super) fn open_export(&mut self) {
        if self.current().is_none() {
            self.warn("nothing to export yet");
            return;
        }
        self.export_error = None;
        self.overlay = Some(Overlay::Export {
            dir: self.opts.export_dir.display().to_string(),
            exists: Vec::new(),
            scroll: 0,
        });
    }

    /// Keys of the export dialog: typing edits the destination, the scroll keys move through the
    /// final check's findings (the view clamps the position), Enter exports, Esc leaves.
    pub(super) fn on_export_key(
        &mut self,
        mut dir: String,
        exists: Vec<String>,
        scroll: u16,
        k: KeyEvent,
    ) -> Vec<Effect> {
        let page = 5;
        let scrolled = match k.code {
            KeyCode::Up => Some(scroll.saturating_sub(1)),
            KeyCode::Down => Some(scroll.saturating_add(1)),
            KeyCode::PageUp => Some(scroll.saturating_sub(page)),
            KeyCode::PageDown => Some(scroll.saturating_add(page)),
            KeyCode::Home => Some(0),
            KeyCode::End => Some(u16::MAX),
            _ => None,
        };
        if let Some(scroll) = scrolled.filter(|_| exists.is_empty()) {
            self.overlay = Some(Overlay::Export {
                dir,
                exists,
                scroll,
            });
            return Vec::new();
        }
        match k.code {
            KeyCode::Esc => Vec::new(),
            KeyCode::Char('y') if !exists.is_empty() => self.export(dir, true, scroll),
            KeyCode::Enter if exists.is_empty() => self.export(dir, false, scroll),
            KeyCode::Backspace if exists.is_empty() => {
                dir.pop();
                self.overlay = Some(Overlay::Export {
                    dir,
                    exists,
                    scroll,
                });
                Vec::new()
            }
            KeyCode::Char(c)
                if exists.is_empty() && !k.modifiers.contains(KeyModifiers::CONTROL) =>
            {
                dir.push(c);
                self.overlay = Some(Overlay::Export {
                    dir,
                    exists,
                    scroll,
                });
                Vec::new()
            }
            _ => {
                // Any other key on the overwrite question means no.
                self.overlay = Some(Overlay::Export {
                    dir,
                    exists: Vec::new(),
                    scroll,
                });
                Vec::new()
            }
        }
    }

    /// The engine writes the files (the same writer as `run`) and journals the export. A leading
    /// `~` is the home directory, as in a shell.
    fn export(&mut self, dir: String, overwrite: bool, scroll: u16) -> Vec<Effect> {
        if !self.session.engine_open() {
            self.warn("no session is open: nothing to export");
            return Vec::new();
        }
        self.overlay = Some(Overlay::Export {
            dir: dir.clone(),
            exists: Vec::new(),
            scroll,
        });
        if dir.trim().is_empty() {
            self.warn("type the directory to export to");
            return Vec::new();
        }
        let Some(path) = expand_home(dir.trim(), self.opts.home.as_deref()) else {
            self.error("cannot expand ~: the home directory is not known (type the full path)");
            return Vec::new();
        };
        vec![Effect::Command(Command::Export {
            dir: path,
            overwrite,
        })]
    }

    pub(super) fn on_exported(&mut self, r: Result<String, ExportError>) {
        match r {
            Ok(dir) => {
                self.overlay = None;
                self.export_error = None;
                self.info(format!("exported to {dir}"));
            }
            Err(ExportError::Exists(files)) => {
                if let Some(Overlay::Export { exists, .. }) = &mut self.overlay {
                    *exists = files;
                }
            }
            Err(ExportError::Failed(e)) => {
                // Shown in the dialog (and on the message line): fix the directory and try again.
                if let Some(Overlay::Export { exists, .. }) = &mut self.overlay {
                    exists.clear();
                }
                self.export_error = Some(format!("export failed: {e}"));
                self.error(format!("export failed: {e}"));
            }
        }
    }
}

/// `~` and `~/...` as a shell reads them (`None` when they are used and the home is unknown);
/// `~user` and a `~` later in the path are left as typed.
pub fn expand_home(dir: &str, home: Option<&std::path::Path>) -> Option<PathBuf> {
    match dir.strip_prefix('~') {
        Some(rest) if rest.is_empty() || rest.starts_with('/') => {
            let home = home?;
            Some(home.join(rest.trim_start_matches('/')))
        }
        _ => Some(PathBuf::from(dir)),
    }
}
