//! Pane 1: the textual plan of step 1, streaming in as the LLM writes it (the pane follows the
//! text's end while it streams, as the model pane does).

use super::block;
use crate::pipeline::{Pending, Step};
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let text = app.plan_text();
    let streaming = !matches!(app.run.pending, Some(Pending::PlanText(_)))
        && app.stream_step == Some(Step::Plan)
        && app.run.plan_text.is_none()
        && app.session.running();
    let state = if matches!(app.run.pending, Some(Pending::PlanText(_))) {
        " — review: a accept, e edit"
    } else if streaming {
        " — streaming"
    } else {
        ""
    };
    let body = if text.is_empty()
        && app
            .run
            .timeline
            .first()
            .is_some_and(|it| it.origin == crate::pipeline::Origin::Opened)
    {
        "(opened model: no step 1)\n\np runs step 4, F the deterministic repairs, e edits; c starts the correction loop (with a live model).".to_string()
    } else if let (true, Some(failure)) = (text.is_empty(), &app.failure) {
        format!("{failure}\n\nM shows every message.")
    } else if text.is_empty() {
        "(waiting for step 1)".to_string()
    } else {
        text
    };
    let title = format!(" 1 Plan (step 1){state} ");
    if streaming {
        // The newest text in view: the rows wrapped as drawn, the last ones shown.
        let (w, h) = (
            area.width.saturating_sub(2).max(1),
            area.height.saturating_sub(2),
        );
        let lines: Vec<Line<'static>> = body
            .lines()
            .map(|l| Line::styled(l.to_string(), app.theme.muted()))
            .collect();
        let (rows, _) = super::wrap_rows(lines, w);
        let start = rows.len().saturating_sub(h as usize);
        let p = Paragraph::new(rows.into_iter().skip(start).collect::<Vec<_>>())
            .block(block(title, focused, &app.theme));
        f.render_widget(p, area);
        return;
    }
    let p = Paragraph::new(body)
        .style(if app.run.plan_text.is_none() {
            app.theme.muted()
        } else {
            app.theme.text()
        })
        .wrap(Wrap { trim: false })
        .scroll((app.scroll[0], 0))
        .block(block(title, focused, &app.theme));
    f.render_widget(p, area);
}
