//! The mouse: a click focuses the pane under it, the wheel scrolls it (when the mouse is on and no
//! overlay is open); in the review, help and message overlays the wheel scrolls what is under it.

use super::{App, Overlay, Pane, Screen};
use crate::tui::geometry::main_area;
use crate::tui::msg::Effect;
use crate::tui::{list_rows, review_rows};
use crossterm::event::{MouseEvent, MouseEventKind};

impl App {
    pub(super) fn on_mouse(&mut self, m: MouseEvent) -> Vec<Effect> {
        if !self.opts.mouse {
            return Vec::new();
        }
        let wheel = match m.kind {
            MouseEventKind::ScrollDown => 3,
            MouseEventKind::ScrollUp => -3,
            _ => 0,
        };
        // In an overlay the wheel scrolls what is under the pointer; clicks do nothing.
        match self.overlay.take() {
            Some(Overlay::Review { scroll, right }) => {
                let (_, cols) = review_rows::columns(main_area(self.size));
                let at = ratatui::layout::Position::new(m.column, m.row);
                let right = if cols[1].contains(at)
                    && matches!(
                        self.run.pending,
                        Some(crate::pipeline::Pending::Model { .. })
                    ) {
                    true
                } else if cols[0].contains(at) {
                    false
                } else {
                    right
                };
                if wheel == 0 {
                    self.overlay = Some(Overlay::Review { scroll, right });
                    return Vec::new();
                }
                return self.scroll_review(scroll, right, wheel);
            }
            Some(Overlay::Help { scroll }) => {
                let max = list_rows::help_max_scroll(self.size) as i32;
                let scroll = (scroll as i32 + wheel).clamp(0, max) as u16;
                self.overlay = Some(Overlay::Help { scroll });
                return Vec::new();
            }
            Some(Overlay::Messages { scroll }) => {
                let max = list_rows::messages_max_scroll(&self.messages, self.size) as i32;
                let scroll = (scroll as i32 + wheel).clamp(0, max) as u16;
                self.overlay = Some(Overlay::Messages { scroll });
                return Vec::new();
            }
            Some(o) => {
                self.overlay = Some(o);
                return Vec::new();
            }
            None => {}
        }
        if self.screen != Screen::Main {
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
