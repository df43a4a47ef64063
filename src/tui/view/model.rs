//! Pane 2: the JSON model of the current (or viewed) iteration with syntax colouring; the location of
//! the selected diagnostic is highlighted. While step 2/3 streams, the incoming reply is shown.

use super::{block, json};
use crate::pipeline::Step;
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::Paragraph;
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let streaming = app.running
        && matches!(
            app.stream_step,
            Some(Step::Model | Step::Correct | Step::Feedback)
        )
        && app.run.unprocessed.is_none()
        && !app.review_waiting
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
                let lines: Vec<Line> = text
                    .lines()
                    .enumerate()
                    .skip(scroll)
                    .take(inner_h)
                    .map(|(n, l)| {
                        let line = json::highlight(l, &app.theme);
                        if app.highlight_line == Some(n) {
                            line.style(app.theme.highlight())
                        } else {
                            line
                        }
                    })
                    .collect();
                (format!(" 2 Model{iter} "), lines)
            }
        }
    };
    f.render_widget(
        Paragraph::new(lines).block(block(title, focused, &app.theme)),
        area,
    );
}
