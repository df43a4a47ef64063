//! The in-TUI editor (tui-textarea) for a proposal, the current model or the textual plan; a model
//! is re-checked as the user types, and only one that parses can be submitted. It opens at a given
//! line (the entry a diagnostic jumped to), goes to a line and finds text (a one-line prompt of its
//! own, case-insensitive, forward from the cursor and round the end).

use crate::check::read_and_check;
use crate::diagnostic::{Code, Diagnostic};
use crossterm::event::KeyEvent;
use tui_textarea::{CursorMove, TextArea};

/// Above this size the model is checked on Ctrl-R only, not on every key.
const LIVE_CHECK_LIMIT: usize = 256 * 1024;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EditTarget {
    /// The step-1 text, before step 2 runs.
    PlanText,
    /// The LLM's pending proposal.
    Proposal,
    /// The current model.
    Model,
}

/// What the editor's one-line prompt asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prompt {
    GoToLine,
    Find,
}

/// Longest text the prompt takes (a line number or a search).
const PROMPT_MAX: usize = 200;

#[derive(Debug)]
pub struct Editor {
    pub target: EditTarget,
    pub area: TextArea<'static>,
    pub diagnostics: Vec<Diagnostic>,
    pub parses: bool,
    pub message: Option<String>,
    /// The text it was opened with (leaving with other text asks first).
    pub original: String,
    /// `Esc` was pressed once with unsubmitted edits: a second one leaves.
    pub confirm_leave: bool,
    /// The first diagnostic the live-check list shows.
    pub diag_scroll: usize,
    /// The prompt being typed (go to line, find) and its text.
    pub prompt: Option<(Prompt, String)>,
    /// The last text searched for (`Ctrl-N` finds it again).
    pub last_find: Option<String>,
}

impl Editor {
    pub fn new(target: EditTarget, text: &str) -> Editor {
        let lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut area = TextArea::new(if lines.is_empty() {
            vec![String::new()]
        } else {
            lines
        });
        area.set_tab_length(2);
        let mut e = Editor {
            target,
            area,
            diagnostics: Vec::new(),
            parses: true,
            message: None,
            original: String::new(),
            confirm_leave: false,
            diag_scroll: 0,
            prompt: None,
            last_find: None,
        };
        e.original = e.text();
        e.recheck();
        e
    }

    pub fn text(&self) -> String {
        let mut s = self.area.lines().join("\n");
        s.push('\n');
        s
    }

    pub fn recheck(&mut self) {
        self.message = None;
        if self.target == EditTarget::PlanText {
            self.parses = true;
            return;
        }
        let (json, diags) = read_and_check(&self.text());
        self.diag_scroll = self.diag_scroll.min(diags.len().saturating_sub(1));
        self.parses = json.is_some()
            && !diags
                .iter()
                .any(|d| matches!(d.code, Code::InvalidJson | Code::WrongShape));
        self.diagnostics = diags;
    }

    pub fn input(&mut self, k: KeyEvent) {
        if self.area.input(k) && self.target != EditTarget::PlanText {
            let size: usize = self.area.lines().iter().map(|l| l.len() + 1).sum();
            if size <= LIVE_CHECK_LIMIT {
                self.recheck();
            }
        }
    }

    /// Whether the text differs from what the editor was opened with.
    pub fn edited(&self) -> bool {
        self.text() != self.original
    }

    /// Scrolls the live-check list by `delta` diagnostics, keeping `shown` of them in view.
    pub fn scroll_diagnostics(&mut self, delta: i64, shown: usize) {
        let max = self.diagnostics.len().saturating_sub(shown.max(1)) as i64;
        self.diag_scroll = (self.diag_scroll as i64 + delta).clamp(0, max) as usize;
    }

    /// Opens at `line` (0-based; clamped to the text), its first column.
    pub fn at_line(mut self, line: usize) -> Editor {
        self.go_to(line);
        self
    }

    fn go_to(&mut self, line: usize) {
        let last = self.area.lines().len().saturating_sub(1);
        let row = line.min(last).min(u16::MAX as usize) as u16;
        self.area.move_cursor(CursorMove::Jump(row, 0));
    }

    /// Starts typing the prompt `p`.
    pub fn open_prompt(&mut self, p: Prompt) {
        self.message = None;
        self.prompt = Some((p, String::new()));
    }

    /// A key while the prompt is open: typed text, Backspace, Enter (go or find; the prompt closes)
    /// or Esc (closes it, nothing done).
    pub fn prompt_key(&mut self, k: KeyEvent) {
        use crossterm::event::{KeyCode, KeyModifiers};
        let Some((p, mut text)) = self.prompt.take() else {
            return;
        };
        match k.code {
            KeyCode::Esc => {}
            KeyCode::Enter => match p {
                Prompt::GoToLine => match text.trim().parse::<usize>() {
                    Ok(n) if n >= 1 => {
                        self.go_to(n - 1);
                        let (row, _) = self.area.cursor();
                        self.message = Some(format!("line {}", row + 1));
                    }
                    _ => {
                        self.message = Some(format!("not a line number: {text:?}"));
                        self.prompt = Some((p, text));
                    }
                },
                Prompt::Find if text.is_empty() => {}
                Prompt::Find => {
                    self.last_find = Some(text.clone());
                    self.find_next();
                }
            },
            KeyCode::Backspace => {
                text.pop();
                self.prompt = Some((p, text));
            }
            KeyCode::Char(c)
                if !k.modifiers.contains(KeyModifiers::CONTROL)
                    && text.chars().count() < PROMPT_MAX
                    && (p == Prompt::Find || c.is_ascii_digit()) =>
            {
                text.push(c);
                self.prompt = Some((p, text));
            }
            _ => self.prompt = Some((p, text)),
        }
    }

    /// Moves the cursor to the next place of the last search after it (round the end); says where,
    /// or that it is nowhere.
    pub fn find_next(&mut self) {
        let Some(needle) = self.last_find.clone() else {
            self.message = Some("nothing to find again: Ctrl-F finds".into());
            return;
        };
        let needle = needle.to_lowercase();
        let lines: Vec<String> = self.area.lines().iter().map(|l| l.to_lowercase()).collect();
        let (row, col) = self.area.cursor();
        let n = lines.len();
        // Char offsets: the cursor's column is in chars; the search starts one past it.
        let found = (0..=n).find_map(|k| {
            let r = (row + k) % n.max(1);
            let line = lines.get(r)?;
            let from_char = if k == 0 { col + 1 } else { 0 };
            let from = line
                .char_indices()
                .nth(from_char)
                .map_or(line.len(), |(b, _)| b);
            let from = if k == n { 0 } else { from };
            line[from..]
                .find(&needle)
                .map(|b| (r, line[..from + b].chars().count()))
        });
        match found {
            Some((r, c)) => {
                self.area.move_cursor(CursorMove::Jump(
                    r.min(u16::MAX as usize) as u16,
                    c.min(u16::MAX as usize) as u16,
                ));
                self.message = Some(format!("found on line {} (Ctrl-N: the next)", r + 1));
            }
            None => self.message = Some(format!("{needle:?} is not in the text")),
        }
    }

    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }
}
