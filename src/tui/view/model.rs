//! Pane 2: the JSON model of the current (or viewed) iteration with syntax colouring; the location of
//! the selected diagnostic is highlighted; long lines wrap onto rows marked `↪`. While step 2/3
//! streams, the incoming reply is shown.

use super::{block, json};
use crate::pipeline::Step;
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::Paragraph;
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let streaming = app.session.running()
        && matches!(
            app.stream_step,
            Some(Step::Model | Step::Correct | Step::Feedback | Step::Behaviour)
        )
        && app.run.unprocessed.is_none()
        && !app.session.review_waiting()
        && app.run.in_flight.is_some();
    let inner_h = area.height.saturating_sub(2) as usize;
    let scroll = app.scroll[1] as usize;
    let (title, lines): (String, Vec<Line>) = if streaming {
        let text = app.stream.as_str();
        let all: Vec<&str> = text.lines().collect();
        let start = all.len().saturating_sub(inner_h);
        (
            " 2 Model — LLM writing… ".into(),
            all[start..]
                .iter()
                .map(|l| Line::styled(l.to_string(), app.theme.muted()))
                .collect(),
        )
    } else {
        // Iterations are numbered by their place in the timeline, as everywhere (step 4 and
        // roll back name the same numbers).
        let iter = match (app.view_iter, app.current()) {
            (Some(i), _) => format!(
                " (iteration {i} of {})",
                app.run.timeline.len().saturating_sub(1)
            ),
            (None, Some(c)) => format!(" — iteration {}", c.at),
            (None, None) if !app.run.timeline.is_empty() => " — proposal".to_string(),
            (None, None) => String::new(),
        };
        match app.shown_json() {
            None => (
                " 2 Model (step 2) ".into(),
                vec![Line::styled("(no model yet)", app.theme.muted())],
            ),
            Some(text) => {
                // Long lines wrap; their continuation rows start with `↪`.
                let width = area.width.saturating_sub(2).max(1);
                let mut lines: Vec<Line> = Vec::new();
                for (n, l) in text.lines().enumerate().skip(scroll) {
                    if lines.len() >= inner_h {
                        break;
                    }
                    let line = json::highlight(l, &app.theme);
                    let line = if app.highlight_line == Some(n) {
                        line.style(app.theme.highlight())
                    } else {
                        line
                    };
                    lines.extend(continued(app, line, width));
                }
                lines.truncate(inner_h);
                (format!(" 2 Model{iter} "), lines)
            }
        }
    };
    f.render_widget(
        Paragraph::new(lines).block(block(title, focused, &app.theme)),
        area,
    );
}

/// One model line as its rows at `width` (see `crate::tui::wrap::continued`).
fn continued(app: &App, line: Line<'_>, width: u16) -> Vec<Line<'static>> {
    use crate::tui::wrap::StyledLine;
    use ratatui::text::Span;
    let styled = StyledLine {
        style: line.style,
        spans: line
            .spans
            .into_iter()
            .map(|s| (s.style, s.content.into_owned()))
            .collect(),
    };
    crate::tui::wrap::continued(styled, width, app.theme.muted())
        .into_iter()
        .map(|r| {
            Line::from(
                r.spans
                    .into_iter()
                    .map(|(st, t)| Span::styled(t, st))
                    .collect::<Vec<_>>(),
            )
            .style(r.style)
        })
        .collect()
}
