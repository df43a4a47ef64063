//! The editor overlay: the text (tui-textarea for JSON, with line numbers; the textual plan drawn
//! soft-wrapped, also numbered, with its cursor), its keys on the bottom border, the go-to-line or
//! find prompt, and the live check below.

use super::block;
use crate::tui::app::App;
use crate::tui::editor::{EditTarget, Editor, Prompt};
use crate::tui::theme::Theme;
use crate::tui::wrap::{wrap, StyledLine};
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

/// The editor's keys, on its bottom border (the rest are in the help).
const KEYS: &str = " Ctrl-S submit · Ctrl-G go to line · Ctrl-F find (Ctrl-N next) · Esc leave ";

pub fn render(app: &App, f: &mut Frame, area: Rect, ed: &Editor) {
    let t = &app.theme;
    super::clear(f, area, &app.theme);
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Min(3), Constraint::Length(7)])
        .split(area);
    let state = if ed.target == crate::tui::editor::EditTarget::PlanText {
        format!("textual plan, {} line(s)", ed.area.lines().len())
    } else if ed.parses {
        format!("parses, {} error(s)", ed.errors())
    } else {
        "does NOT parse".into()
    };
    let (row, col) = ed.area.cursor();
    let title = format!(" Editing — {state} — line {}:{} ", row + 1, col + 1);
    let frame = block(title, true, t).title_bottom(Line::styled(KEYS, t.muted()));
    if ed.target == EditTarget::PlanText {
        let inner = frame.inner(rows[0]);
        f.render_widget(frame, rows[0]);
        prose(ed, t, f, inner);
    } else {
        let mut area_widget = ed.area.clone();
        area_widget.set_block(frame);
        area_widget.set_style(t.text());
        area_widget.set_line_number_style(t.muted());
        f.render_widget(&area_widget, rows[0]);
    }
    let width = rows[1].width.saturating_sub(2).max(1);
    let mut room = rows[1].height.saturating_sub(2) as usize;
    let mut lines = Vec::new();
    if let Some((p, text)) = &ed.prompt {
        let ask = match p {
            Prompt::GoToLine => "go to line: ",
            Prompt::Find => "find: ",
        };
        let (r, _) = super::wrap_rows(
            vec![Line::from(vec![
                Span::styled(ask, t.title(true)),
                Span::styled(format!("{text}▏"), t.text()),
                Span::styled("  (Enter · Esc)", t.muted()),
            ])],
            width,
        );
        room = room.saturating_sub(r.len());
        lines.extend(r);
    }
    if let Some(m) = &ed.message {
        let (r, _) = super::wrap_rows(
            vec![Line::styled(
                m.clone(),
                t.severity(crate::diagnostic::Severity::Error),
            )],
            width,
        );
        room = room.saturating_sub(r.len());
        lines.extend(r);
    }
    // The diagnostics from the scroll position on, as many as fit whole (at least one).
    let n = ed.diagnostics.len();
    let first = ed.diag_scroll.min(n.saturating_sub(1));
    let mut last = first;
    for d in ed.diagnostics.iter().skip(first) {
        let (r, _) = super::wrap_rows(
            vec![Line::from(vec![
                Span::styled(format!("{} ", d.severity), t.severity(d.severity)),
                Span::styled(format!("{} ", d.location()), t.muted()),
                Span::styled(d.message.clone(), t.text()),
            ])],
            width,
        );
        if r.len() > room && last > first {
            break;
        }
        room = room.saturating_sub(r.len());
        lines.extend(r);
        last += 1;
    }
    let title = if ed.target == crate::tui::editor::EditTarget::PlanText {
        " the textual plan is free text: nothing to check ".to_string()
    } else if n == 0 {
        " live check: no findings ".to_string()
    } else if first == 0 && last >= n {
        format!(" live check: {n} finding(s) ")
    } else {
        format!(
            " live check: {}-{last} of {n} (Ctrl-↑ Ctrl-↓ scroll) ",
            first + 1
        )
    };
    f.render_widget(Paragraph::new(lines).block(block(title, false, t)), rows[1]);
}

/// What a cell of the soft-wrapped text is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cell {
    Text,
    Cursor,
    Number,
}

/// The textual plan soft-wrapped at the editor's width: each line numbered in a gutter (its
/// continuation rows indented under the text), the cursor drawn reversed, the rows scrolled so the
/// cursor's row is in view.
fn prose(ed: &Editor, t: &Theme, f: &mut Frame, area: Rect) {
    let lines = ed.area.lines();
    let gutter = lines.len().to_string().len() + 1;
    let width = (area.width as usize).saturating_sub(gutter).max(1) as u16;
    let (cur_row, cur_col) = ed.area.cursor();
    let mut rows: Vec<StyledLine<Cell>> = Vec::new();
    let mut cursor_row = 0;
    for (i, l) in lines.iter().enumerate() {
        let mut spans = Vec::new();
        if i == cur_row {
            let before: String = l.chars().take(cur_col).collect();
            let at: String = l.chars().nth(cur_col).map_or(" ".into(), String::from);
            let after: String = l.chars().skip(cur_col + 1).collect();
            spans.push((Cell::Text, before));
            spans.push((Cell::Cursor, at));
            spans.push((Cell::Text, after));
        } else {
            spans.push((Cell::Text, l.clone()));
        }
        let (wrapped, _) = wrap(
            vec![StyledLine {
                style: Cell::Text,
                spans,
            }],
            width,
        );
        for (k, mut r) in wrapped.into_iter().enumerate() {
            if r.spans.iter().any(|(c, _)| *c == Cell::Cursor) {
                cursor_row = rows.len();
            }
            let number = if k == 0 {
                format!("{:>w$} ", i + 1, w = gutter - 1)
            } else {
                " ".repeat(gutter)
            };
            r.spans.insert(0, (Cell::Number, number));
            rows.push(r);
        }
    }
    let h = area.height as usize;
    let scroll = (cursor_row + 1).saturating_sub(h);
    let style = |c: Cell| match c {
        Cell::Text => t.text(),
        Cell::Cursor => t.selection(),
        Cell::Number => t.muted(),
    };
    let shown: Vec<Line<'static>> = rows
        .into_iter()
        .skip(scroll)
        .take(h)
        .map(|r| {
            Line::from(
                r.spans
                    .into_iter()
                    .map(|(c, s)| Span::styled(s, style(c)))
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    f.render_widget(Paragraph::new(shown).style(t.text()), area);
}
