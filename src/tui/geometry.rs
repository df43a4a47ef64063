//! The panes and where they go: a 2x2 grid (plan | model over diagnostics | step 4), or one zoomed pane.
//! Shared by the view (to draw) and the app (mouse hits, scroll limits); no drawing here.

use ratatui::layout::{Constraint, Direction, Layout, Rect};

/// The four panes of the main screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Plan,
    Model,
    Diagnostics,
    Step4,
}

impl Pane {
    pub const ALL: [Pane; 4] = [Pane::Plan, Pane::Model, Pane::Diagnostics, Pane::Step4];
    pub fn index(self) -> usize {
        Pane::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }
}

/// The four pane rectangles in `Pane::ALL` order; a zoomed pane takes the whole area, others get
/// an empty rectangle.
pub fn panes(area: Rect, zoom: Option<Pane>) -> [Rect; 4] {
    if let Some(z) = zoom {
        let mut r = [Rect::default(); 4];
        r[z.index()] = area;
        return r;
    }
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Percentage(50), Constraint::Percentage(50)])
        .split(area);
    let top = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(40), Constraint::Percentage(60)])
        .split(rows[0]);
    let bottom = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(55), Constraint::Percentage(45)])
        .split(rows[1]);
    [top[0], top[1], bottom[0], bottom[1]]
}

/// Rows under the panes: the message line, then the status line.
pub const BOTTOM_ROWS: u16 = 2;

/// The screen without its message and status lines: where the panes are laid out for a terminal
/// of `size`.
pub fn main_area(size: (u16, u16)) -> Rect {
    Rect::new(0, 0, size.0, size.1.saturating_sub(BOTTOM_ROWS))
}
