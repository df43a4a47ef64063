//! The behaviour stage (5): the suite's cases and the comparison with the reference on the current
//! model, the model named in the title and the first line. Draws the rows of
//! `crate::tui::behaviour_rows` with the styles the step-4 pane uses.

use super::block;
use crate::tui::app::{App, Pane};
use crate::tui::behaviour_rows::{rows, title};
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let t = &app.theme;
    let stage = app.stage();
    let title = title(stage.summary);
    if stage.summary.is_none() {
        let p = Paragraph::new(Line::styled(app.stage_placeholder(), t.muted()))
            .wrap(Wrap { trim: false })
            .block(block(title, focused, t));
        f.render_widget(p, area);
        return;
    }
    let (w, h) = (area.width.saturating_sub(2), area.height.saturating_sub(2));
    let r = rows(&stage, w);
    let scroll = crate::tui::step4_rows::first_shown_of(
        app.scroll[Pane::Behaviour.index()],
        r.rows.len(),
        h,
    );
    let lines: Vec<Line<'static>> = r
        .rows
        .into_iter()
        .map(|row| super::step4::to_line(t, row))
        .collect();
    let p = Paragraph::new(lines)
        .scroll((scroll, 0))
        .block(block(title, focused, t));
    f.render_widget(p, area);
}
