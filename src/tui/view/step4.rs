//! Pane 4: step 4 — the plan, unreachable actions and goals, unused actions, the involved-actions rate
//! and the verdict; stepping through the plan shows the state after each action. Draws the rows of
//! `crate::tui::step4_rows` with the theme's styles.

use super::block;
use crate::tui::app::{App, Pane};
use crate::tui::step4_rows::{first_shown, rows, Role, Row};
use crate::tui::theme::{PlanRole, Theme};
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

fn style(t: &Theme, role: Role) -> Style {
    match role {
        Role::Plain => Style::default(),
        Role::Muted => t.muted(),
        Role::VerdictOk => t.plan(PlanRole::VerdictOk),
        Role::VerdictBad => t.plan(PlanRole::VerdictBad),
        Role::Unreachable => t.plan(PlanRole::Unreachable),
        Role::Unused => t.plan(PlanRole::Unused),
        Role::Heading => t.title(false),
        Role::Step => t.plan(PlanRole::Step),
        Role::Selected => t.selection(),
        Role::Text => t.text(),
        Role::Added => t.diff_added(),
        Role::Removed => t.diff_removed(),
    }
}

pub(super) fn to_line(t: &Theme, row: Row) -> Line<'static> {
    Line::from(
        row.spans
            .into_iter()
            .map(|(role, text)| Span::styled(text, style(t, role)))
            .collect::<Vec<_>>(),
    )
    .style(style(t, row.style))
}

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let t = &app.theme;
    let pane = app.step4_pane();
    let title = crate::tui::step4_rows::title(&app.run, pane.summary);
    // While step 4 improves its plan, what it found so far (over an earlier result it replaces).
    let improving =
        crate::tui::step4_rows::improving(&app.run, &app.step4_plans, app.step4_elapsed());
    if pane.summary.is_none() || improving.is_some() {
        let lines: Vec<Line<'static>> = match improving {
            Some(rows) => rows.into_iter().map(|row| to_line(t, row)).collect(),
            None => {
                let (text, role) = crate::tui::step4_rows::placeholder(
                    &app.run,
                    app.viewing_other_iteration(),
                    app.step4_elapsed(),
                );
                vec![Line::styled(text, style(t, role))]
            }
        };
        let p = Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block(title, focused, t));
        f.render_widget(p, area);
        return;
    }
    let (w, h) = (area.width.saturating_sub(2), area.height.saturating_sub(2));
    let r = rows(&pane, w);
    let scroll = first_shown(app.scroll[Pane::Step4.index()], &r, h);
    let lines: Vec<Line<'static>> = r.rows.into_iter().map(|row| to_line(t, row)).collect();
    let p = Paragraph::new(lines)
        .scroll((scroll, 0))
        .block(block(title, focused, t));
    f.render_widget(p, area);
}
