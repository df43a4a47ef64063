//! The panes and where they go: a 2x2 grid (plan | model over diagnostics | step 4), or one zoomed
//! pane; the behaviour stage after step 4 is always shown on its own (it is never in the grid).
//! Shared by the view (to draw) and the app (mouse hits, scroll limits); no drawing here.

use ratatui::layout::{Constraint, Direction, Layout, Rect};

/// The panes of the main screen: the four of the grid, then the behaviour stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Plan,
    Model,
    Diagnostics,
    Step4,
    Behaviour,
}

/// How many panes there are.
pub const PANES: usize = 5;

impl Pane {
    pub const ALL: [Pane; PANES] = [
        Pane::Plan,
        Pane::Model,
        Pane::Diagnostics,
        Pane::Step4,
        Pane::Behaviour,
    ];
    pub fn index(self) -> usize {
        Pane::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }
}

/// The pane rectangles in `Pane::ALL` order; a zoomed pane takes the whole area, others get
/// an empty rectangle (the behaviour stage gets one unless it is zoomed).
pub fn panes(area: Rect, zoom: Option<Pane>) -> [Rect; PANES] {
    let mut r = [Rect::default(); PANES];
    if let Some(z) = zoom {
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
    r[..4].copy_from_slice(&[top[0], top[1], bottom[0], bottom[1]]);
    r
}

/// Rows under the panes: the message line, then the status line.
pub const BOTTOM_ROWS: u16 = 2;

/// The screen without its message and status lines: where the panes are laid out for a terminal
/// of `size`.
pub fn main_area(size: (u16, u16)) -> Rect {
    Rect::new(0, 0, size.0, size.1.saturating_sub(BOTTOM_ROWS))
}
