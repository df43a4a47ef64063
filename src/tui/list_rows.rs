//! The row models of the two list overlays, help (from the keymap table) and the message history:
//! where they go, their rows wrapped at their width, and how far they scroll. The view draws these
//! rows; the app scrolls by them, so neither scrolls into blank rows. No drawing here.

use crate::diagnostic::Severity;
use crate::tui::app::Notice;
use crate::tui::keymap::{Context, BINDINGS};
use crate::tui::wrap::{wrap, StyledLine};
use ratatui::layout::Rect;

/// What a run of text is, for the view to pick its style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Plain,
    Heading,
    Key,
    Text,
    Muted,
    Severity(Severity),
}

pub type Row = StyledLine<Role>;

/// The contexts in the order the help lists them.
pub const HELP_CONTEXTS: [Context; 8] = [
    Context::Global,
    Context::Start,
    Context::Diagnostics,
    Context::Step4,
    Context::Behaviour,
    Context::Review,
    Context::Editor,
    Context::Alignment,
];

/// A list overlay's rectangle in the main area (at most 100 columns wide).
pub fn area(main: Rect) -> Rect {
    let w = 100.min(main.width);
    let h = main.height.saturating_sub(2);
    Rect::new(
        main.x + (main.width - w) / 2,
        main.y + (main.height - h) / 2,
        w,
        h,
    )
}

fn inner(main: Rect) -> (u16, u16) {
    let r = area(main);
    (r.width.saturating_sub(2).max(1), r.height.saturating_sub(2))
}

/// The help's rows at `width`: each context's title, then its keys and what they do.
pub fn help(width: u16) -> Vec<Row> {
    let mut lines = Vec::new();
    let keys = BINDINGS
        .iter()
        .map(|b| b.keys.chars().count())
        .max()
        .unwrap_or(0)
        + 1;
    for ctx in HELP_CONTEXTS {
        lines.push(StyledLine::styled(ctx.title(), Role::Heading, Role::Plain));
        for b in BINDINGS
            .iter()
            .filter(|b| b.context == ctx && !b.desc.is_empty())
        {
            lines.push(StyledLine {
                style: Role::Plain,
                spans: vec![
                    (Role::Key, format!("  {:<keys$}", b.keys)),
                    (Role::Text, b.desc.to_string()),
                ],
            });
        }
    }
    wrap(lines, width).0
}

/// The message history's rows at `width`, oldest first.
pub fn messages(messages: &[Notice], width: u16) -> Vec<Row> {
    if messages.is_empty() {
        return vec![StyledLine::styled(
            "no messages yet",
            Role::Muted,
            Role::Plain,
        )];
    }
    let lines = messages
        .iter()
        .map(|n| StyledLine {
            style: Role::Plain,
            spans: vec![
                (
                    Role::Severity(n.severity),
                    format!("{:<8}", n.severity.to_string()),
                ),
                (Role::Text, n.text.clone()),
            ],
        })
        .collect();
    wrap(lines, width).0
}

/// How far the help scrolls in a terminal of `size`.
pub fn help_max_scroll(size: (u16, u16)) -> u16 {
    let (w, h) = inner(crate::tui::geometry::main_area(size));
    fit(help(w).len(), h)
}

/// The help's scroll position that shows `ctx`'s heading first (clamped to the end).
pub fn help_scroll_to(size: (u16, u16), ctx: crate::tui::keymap::Context) -> u16 {
    let (w, _) = inner(crate::tui::geometry::main_area(size));
    let heading = ctx.title();
    let at = help(w)
        .iter()
        .position(|r| r.spans.iter().map(|(_, t)| t.as_str()).collect::<String>() == heading)
        .unwrap_or(0);
    (at.min(u16::MAX as usize) as u16).min(help_max_scroll(size))
}

/// How far the message history scrolls in a terminal of `size`.
pub fn messages_max_scroll(history: &[Notice], size: (u16, u16)) -> u16 {
    let (w, h) = inner(crate::tui::geometry::main_area(size));
    fit(messages(history, w).len(), h)
}

fn fit(rows: usize, shown: u16) -> u16 {
    rows.saturating_sub(shown as usize).min(u16::MAX as usize) as u16
}
