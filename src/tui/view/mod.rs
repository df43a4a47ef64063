//! Side-effect-free drawing: `render(app, frame)` draws the whole screen from the app state.
//! One file per pane or overlay; none of them names a colour (they ask the theme for a role).

pub mod diagnostics;
pub mod json;
pub mod layout;
pub mod model;
pub mod overlays;
pub mod plan_text;
pub mod start;
pub mod status;
pub mod step4;

use super::app::{App, Pane, Screen, MIN_HEIGHT, MIN_WIDTH};
use super::theme::Theme;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};
use ratatui::Frame;

/// Word-wraps lines into rows of at most `width` display columns (styles kept), so a caller knows
/// exactly which row each line starts on (a wrapping Paragraph would hide that). Returns the rows and
/// the first row of every input line.
pub fn wrap_rows(lines: Vec<Line<'static>>, width: u16) -> (Vec<Line<'static>>, Vec<usize>) {
    use ratatui::style::Style;
    use ratatui::text::Span;
    use unicode_width::UnicodeWidthChar;
    let width = width.max(1) as usize;
    let to_line = |cells: &[(char, Style)], style: Style| -> Line<'static> {
        let mut spans: Vec<Span<'static>> = Vec::new();
        let mut buf = String::new();
        let mut cur: Option<Style> = None;
        for &(c, st) in cells {
            if cur != Some(st) {
                if let Some(prev) = cur {
                    spans.push(Span::styled(std::mem::take(&mut buf), prev));
                }
                cur = Some(st);
            }
            buf.push(c);
        }
        if let Some(prev) = cur {
            spans.push(Span::styled(buf, prev));
        }
        Line::from(spans).style(style)
    };
    let mut rows = Vec::new();
    let mut first_row = Vec::with_capacity(lines.len());
    for line in lines {
        first_row.push(rows.len());
        let style = line.style;
        let cells: Vec<(char, Style)> = line
            .spans
            .iter()
            .flat_map(|sp| sp.content.chars().map(move |c| (c, sp.style)))
            .collect();
        let mut row: Vec<(char, Style)> = Vec::new();
        let mut used = 0;
        for cell in cells {
            let w = cell.0.width().unwrap_or(0);
            if used + w > width && used > 0 {
                // Break after the last space of the row when there is one, else mid-word.
                let cut = row
                    .iter()
                    .rposition(|(c, _)| *c == ' ')
                    .filter(|&i| i > 0)
                    .map(|i| i + 1)
                    .unwrap_or(row.len());
                let rest: Vec<(char, Style)> = row.split_off(cut);
                rows.push(to_line(&row, style));
                row = rest;
                used = row.iter().map(|(c, _)| c.width().unwrap_or(0)).sum();
            }
            row.push(cell);
            used += w;
        }
        rows.push(to_line(&row, style));
    }
    (rows, first_row)
}

/// A bordered block whose border and title show focus.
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
    let main = Rect::new(area.x, area.y, area.width, area.height - 1);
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
                }
            }
        }
    }
    status::render(app, f, status);
    overlays::render(app, f, main);
}
