//! The in-TUI editor (tui-textarea) for a proposal, the current model or the textual plan; a model
//! is re-checked as the user types, and only one that parses can be submitted.

use crate::check::read_and_check;
use crate::diagnostic::{Code, Diagnostic};
use crossterm::event::KeyEvent;
use tui_textarea::TextArea;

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

    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }
}
