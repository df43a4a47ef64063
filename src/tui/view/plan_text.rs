//! Pane 1: the textual plan of step 1, streaming in as the LLM writes it.

use super::block;
use crate::pipeline::{Pending, Step};
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let text = app.plan_text();
    let state = if matches!(app.run.pending, Some(Pending::PlanText(_))) {
        " — review: a accept, e edit"
    } else if app.stream_step == Some(Step::Plan)
        && app.run.plan_text.is_none()
        && app.session.running()
    {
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
    let p = Paragraph::new(body)
        .style(if app.run.plan_text.is_none() {
            app.theme.muted()
        } else {
            app.theme.text()
        })
        .wrap(Wrap { trim: false })
        .scroll((app.scroll[0], 0))
        .block(block(
            format!(" 1 Plan (step 1){state} "),
            focused,
            &app.theme,
        ));
    f.render_widget(p, area);
}
