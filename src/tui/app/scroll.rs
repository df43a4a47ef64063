//! Scrolling: the pane rectangles and their inner sizes at the terminal size, how far a pane
//! scrolls, and keeping the selected plan step in view.

use super::{App, Pane};
use crate::tui::{geometry, step4_rows};
use ratatui::layout::Rect;

impl App {
    /// The pane rectangles for this screen size (shared by the view and the mouse handler). The
    /// behaviour stage, when focused, takes the whole area (it is a stage, not one of the grid's).
    pub fn pane_rects(&self, area: Rect) -> [Rect; geometry::PANES] {
        let zoom = self.zoom || self.focus == Pane::Behaviour;
        geometry::panes(area, zoom.then_some(self.focus))
    }

    pub(super) fn scroll_focus(&mut self, delta: i32) {
        if self.focus == Pane::Diagnostics {
            let n = self.filtered_diagnostics().len();
            let sel =
                (self.diag_sel as i64 + delta as i64).clamp(0, n.saturating_sub(1) as i64) as usize;
            self.diag_sel = sel;
            self.highlight_line = None;
            return;
        }
        if self.focus == Pane::Behaviour && delta.abs() == 1 {
            self.select_stage_entry(delta);
            return;
        }
        let max = self.max_scroll(self.focus) as i32;
        let s = &mut self.scroll[self.focus.index()];
        *s = (*s as i32 + delta).clamp(0, max) as u16;
    }

    /// A pane's inner size (inside its border) at the current terminal size.
    pub(super) fn pane_inner(&self, pane: Pane) -> (u16, u16) {
        let r = self.pane_rects(geometry::main_area(self.size))[pane.index()];
        (r.width.saturating_sub(2).max(1), r.height.saturating_sub(2))
    }

    /// Keeps the selected plan step on screen: the step-4 scroll becomes what the pane shows (the
    /// view derives the same offset at render time, so this only lets ↑ ↓ go on from there).
    pub(super) fn follow_plan_step(&mut self) {
        let (w, h) = self.pane_inner(Pane::Step4);
        if h == 0 {
            return; // hidden (another pane is zoomed): nothing is shown to follow
        }
        let scroll = self.scroll[Pane::Step4.index()];
        self.scroll[Pane::Step4.index()] = step4_rows::offset(&self.step4_pane(), scroll, w, h);
    }

    /// The furthest a text pane scrolls: its content (rows, after wrapping) minus the rows it shows.
    pub(super) fn max_scroll(&self, pane: Pane) -> usize {
        let (w, h) = self.pane_inner(pane);
        let (w, h) = (w as usize, h as usize);
        let rows = |text: &str| {
            text.lines()
                .map(|l| l.chars().count().max(1).div_ceil(w))
                .sum::<usize>()
        };
        let content = match pane {
            Pane::Model => {
                // Scrolled by lines: the furthest is the first line from which the rest fits.
                let Some(j) = self.shown_json() else { return 0 };
                let lines: Vec<&str> = j.lines().collect();
                let mut rows = 0;
                let mut first = lines.len();
                while first > 0 {
                    let r = crate::tui::wrap::continued_rows(lines[first - 1], w as u16);
                    if rows + r > h {
                        break;
                    }
                    rows += r;
                    first -= 1;
                }
                return first;
            }
            Pane::Plan => rows(&self.plan_text()),
            Pane::Step4 => step4_rows::rows(&self.step4_pane(), w as u16).rows.len(),
            Pane::Behaviour => crate::tui::behaviour_rows::rows(&self.stage(), w as u16)
                .rows
                .len(),
            Pane::Diagnostics => 0,
        };
        content.saturating_sub(h)
    }
}
