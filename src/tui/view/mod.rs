//! Side-effect-free drawing: `render(app, frame)` draws the whole screen from the app state.
//! One file per pane or overlay; none of them names a colour (they ask the theme for a role).

pub mod align_editor;
pub mod behaviour;
pub mod diagnostics;
pub mod editor;
pub mod json;
pub mod layout;
pub mod model;
pub mod overlays;
pub mod plan_text;
pub mod stage_dialog;
pub mod start;
pub mod status;
pub mod step4;

use super::app::{App, Pane, Screen, MIN_HEIGHT, MIN_WIDTH};
use super::theme::Theme;
use super::wrap::{wrap, StyledLine};
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};
use ratatui::Frame;

/// Word-wraps lines into rows of at most `width` display columns (styles kept), so a caller knows
/// exactly which row each line starts on (a wrapping Paragraph would hide that). Returns the rows and
/// the first row of every input line. The wrapping itself is `crate::tui::wrap`.
pub fn wrap_rows(lines: Vec<Line<'static>>, width: u16) -> (Vec<Line<'static>>, Vec<usize>) {
    use ratatui::text::Span;
    let lines = lines
        .into_iter()
        .map(|l| StyledLine {
            style: l.style,
            spans: l
                .spans
                .into_iter()
                .map(|s| (s.style, s.content.into_owned()))
                .collect(),
        })
        .collect();
    let (rows, first_row) = wrap(lines, width);
    let rows = rows
        .into_iter()
        .map(|r| {
            Line::from(
                r.spans
                    .into_iter()
                    .map(|(st, text)| Span::styled(text, st))
                    .collect::<Vec<_>>(),
            )
            .style(r.style)
        })
        .collect();
    (rows, first_row)
}

/// A bordered block whose border and title show focus.
/// Rows of semantic roles as ratatui lines, each role through `style`.
pub fn styled_lines<R: Copy>(
    rows: Vec<crate::tui::wrap::StyledLine<R>>,
    style: impl Fn(R) -> ratatui::style::Style,
) -> Vec<Line<'static>> {
    rows.into_iter()
        .map(|r| {
            Line::from(
                r.spans
                    .into_iter()
                    .map(|(role, text)| ratatui::text::Span::styled(text, style(role)))
                    .collect::<Vec<_>>(),
            )
            .style(style(r.style))
        })
        .collect()
}

/// Clears `area` for an overlay in the theme's own colours (ratatui's `Clear` alone leaves the
/// terminal's default background: a light theme's dark text on a dark terminal's black).
pub fn clear(f: &mut Frame, area: Rect, theme: &Theme) {
    f.render_widget(ratatui::widgets::Clear, area);
    f.render_widget(Block::default().style(theme.base()), area);
}

pub fn block<'a>(title: String, focused: bool, theme: &Theme) -> Block<'a> {
    Block::default()
        .borders(Borders::ALL)
        .border_style(theme.border(focused))
        .title(Line::styled(title, theme.title(focused)))
}

pub fn render(app: &App, f: &mut Frame) {
    let area = f.area();
    f.render_widget(Block::default().style(app.theme.base()), area);
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let msg = format!(
            "pddl-forge needs at least {MIN_WIDTH}x{MIN_HEIGHT}; this terminal is {}x{}.",
            area.width, area.height
        );
        f.render_widget(
            Paragraph::new(msg)
                .style(app.theme.text())
                .wrap(Wrap { trim: true }),
            area,
        );
        return;
    }
    let main = super::geometry::main_area((area.width, area.height));
    let message = Rect::new(area.x, area.y + area.height - 2, area.width, 1);
    let status = Rect::new(area.x, area.y + area.height - 1, area.width, 1);
    match app.screen {
        Screen::Start => start::render(app, f, main),
        Screen::Main => {
            let rects = app.pane_rects(main);
            for (pane, r) in Pane::ALL.into_iter().zip(rects) {
                if r.width == 0 || r.height == 0 {
                    continue;
                }
                let focused = app.focus == pane;
                match pane {
                    Pane::Plan => plan_text::render(app, f, r, focused),
                    Pane::Model => model::render(app, f, r, focused),
                    Pane::Diagnostics => diagnostics::render(app, f, r, focused),
                    Pane::Step4 => step4::render(app, f, r, focused),
                    Pane::Behaviour => behaviour::render(app, f, r, focused),
                }
            }
        }
    }
    status::render_message(app, f, message);
    status::render(app, f, status);
    overlays::render(app, f, main);
}
