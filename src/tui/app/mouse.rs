//! The mouse: a click focuses the pane under it, the wheel scrolls it (when the mouse is on and no
//! overlay is open).

use super::{App, Pane, Screen};
use crate::tui::geometry::main_area;
use crate::tui::msg::Effect;
use crossterm::event::{MouseEvent, MouseEventKind};

impl App {
    pub(super) fn on_mouse(&mut self, m: MouseEvent) -> Vec<Effect> {
        if !self.opts.mouse || self.screen != Screen::Main || self.overlay.is_some() {
            return Vec::new();
        }
        let rects = self.pane_rects(main_area(self.size));
        let hit = Pane::ALL.into_iter().zip(rects).find(|(_, r)| {
            r.width > 0 && r.contains(ratatui::layout::Position::new(m.column, m.row))
        });
        let Some((pane, _)) = hit else {
            return Vec::new();
        };
        match m.kind {
            MouseEventKind::Down(_) => self.focus = pane,
            MouseEventKind::ScrollDown => {
                self.focus = pane;
                self.scroll_focus(3);
            }
            MouseEventKind::ScrollUp => {
                self.focus = pane;
                self.scroll_focus(-3);
            }
            _ => {}
        }
        Vec::new()
    }
}
