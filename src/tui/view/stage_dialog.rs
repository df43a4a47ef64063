//! The behaviour stage's dialog for the test suite or the reference: what the field takes, the
//! path(s) typed, why the last ones could not be used, and its keys; as tall as its content (at
//! most the screen), so it fits 80x24 with a long error.

use super::block;
use super::layout::centered;
use crate::tui::app::{App, ChooseDialog, Choosing};
use crate::tui::theme::JsonRole;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::Paragraph;
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, d: &ChooseDialog) {
    let t = &app.theme;
    let width = area.width.saturating_sub(4).clamp(1, 76);
    let (title, what) = match d.what {
        Choosing::Suite => (
            " Behaviour test suite ",
            "A *.ptest.json manifest, run on the current model now and after every step 4:",
        ),
        Choosing::Reference => (
            " Reference domain ",
            "A PDDL domain and, if you like, its problem (both sides then run on it), compared \
             with the model now and after every step 4:",
        ),
    };
    let mut lines = vec![
        Line::styled(what, t.muted()),
        Line::styled(format!("  {}▏", d.text), t.json(JsonRole::String)),
    ];
    if d.checking {
        lines.push(Line::styled("reading the files…", t.muted()));
    }
    if let Some(e) = &d.error {
        lines.push(Line::styled(
            e.clone(),
            t.severity(crate::diagnostic::Severity::Error),
        ));
    }
    lines.push(Line::styled(
        "Enter use it (empty: none) · Ctrl-U empty the field · Esc cancel",
        t.muted(),
    ));
    let (rows, _) = super::wrap_rows(lines, width.saturating_sub(2).max(1));
    let height = (rows.len() as u16 + 2).min(area.height);
    let r = centered(area, width, height);
    super::clear(f, r, t);
    // A long error keeps the field and the keys in view: the first rows go.
    let skip = rows.len().saturating_sub(height.saturating_sub(2) as usize);
    let p = Paragraph::new(rows.into_iter().skip(skip).collect::<Vec<_>>())
        .style(t.text())
        .block(block(title.into(), true, t));
    f.render_widget(p, r);
}
