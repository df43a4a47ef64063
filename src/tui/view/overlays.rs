//! Overlays drawn over the panes: help (from the keymap table), the review of a proposal (diff plus
//! fixed, introduced and remaining diagnostics) or of an unreadable reply (the reply beside why),
//! text input, the editor, the export / final check, quit question.

use super::block;
use super::layout::centered;
use crate::pipeline::{Origin, Pending};
use crate::tui::app::{App, InputPurpose, Overlay};
use crate::tui::theme::JsonRole;
use crate::tui::{list_rows, review_rows};
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect) {
    let Some(o) = &app.overlay else { return };
    match o {
        Overlay::Help { scroll } => help(app, f, area, *scroll),
        Overlay::Messages { scroll } => messages(app, f, area, *scroll),
        Overlay::Review { scroll, right } => review(app, f, area, *scroll, *right),
        Overlay::Input { purpose, text } => input(app, f, area, *purpose, text),
        Overlay::Choose(d) => super::stage_dialog::render(app, f, area, d),
        Overlay::Align(ed) => super::align_editor::render(app, f, area, ed),
        Overlay::Editor(ed) => super::editor::render(app, f, area, ed),
        Overlay::Export {
            dir,
            exists,
            scroll,
        } => export(app, f, area, dir, exists, *scroll),
        Overlay::ConfirmRollBack { to, removes } => {
            let dir = app
                .session_dir
                .as_ref()
                .map_or(String::new(), |d| d.display().to_string());
            let text = format!(
                "Rolling back to iteration {to} rewrites the session directory {dir} for that model and \
                 removes {}, which belong only to the current model.",
                removes.join(", ")
            );
            let width = 70.min(area.width);
            let lines = vec![
                Line::raw(text),
                Line::raw(""),
                Line::styled("y roll back · n / Esc keep everything", app.theme.muted()),
            ];
            let (rows, _) = super::wrap_rows(lines, width.saturating_sub(2).max(1));
            let r = centered(area, width, rows.len() as u16 + 2);
            super::clear(f, r, &app.theme);
            let p = Paragraph::new(rows).style(app.theme.text()).block(block(
                " Roll back? ".into(),
                true,
                &app.theme,
            ));
            f.render_widget(p, r);
        }
        Overlay::ConfirmQuit => {
            let r = centered(area, 64, 7);
            super::clear(f, r, &app.theme);
            let saved = match &app.session_dir {
                Some(_) => format!("The session stays resumable: {}", app.resume_command()),
                None => "Its session has not been written yet.".to_string(),
            };
            let text = format!(
                "Work is running. Quit anyway? {saved}\n\ny / q / Ctrl-C quit · n / Esc stay"
            );
            let p = Paragraph::new(text)
                .wrap(Wrap { trim: true })
                .style(app.theme.text())
                .block(block(" Quit? ".into(), true, &app.theme));
            f.render_widget(p, r);
        }
    }
}

fn list_rows_to_lines(app: &App, rows: Vec<list_rows::Row>) -> Vec<Line<'static>> {
    use list_rows::Role;
    let t = &app.theme;
    super::styled_lines(rows, |r| match r {
        Role::Plain => ratatui::style::Style::default(),
        Role::Heading => t.title(true),
        Role::Key => t.json(JsonRole::Key),
        Role::Text => t.text(),
        Role::Muted => t.muted(),
        Role::Severity(s) => t.severity(s),
    })
}

/// A scrolling list overlay: rows already wrapped to its width, scrolled (never past the end).
fn list(
    app: &App,
    f: &mut Frame,
    area: Rect,
    title: String,
    rows: Vec<list_rows::Row>,
    scroll: u16,
) {
    let r = list_rows::area(area);
    super::clear(f, r, &app.theme);
    let shown = r.height.saturating_sub(2) as usize;
    let max = rows.len().saturating_sub(shown).min(u16::MAX as usize) as u16;
    let lines = list_rows_to_lines(app, rows);
    let p = Paragraph::new(lines)
        .scroll((scroll.min(max), 0))
        .block(block(title, true, &app.theme));
    f.render_widget(p, r);
}

fn help(app: &App, f: &mut Frame, area: Rect, scroll: u16) {
    let w = list_rows::area(area).width.saturating_sub(2).max(1);
    let title = " Keys (? or Esc closes; ↑ ↓ PgUp PgDn Home End scroll) ".to_string();
    list(app, f, area, title, list_rows::help(w), scroll);
}

fn messages(app: &App, f: &mut Frame, area: Rect, scroll: u16) {
    let w = list_rows::area(area).width.saturating_sub(2).max(1);
    let title = format!(
        " Messages ({}, newest last; M or Esc closes, ↑ ↓ scroll) ",
        app.messages.len()
    );
    list(
        app,
        f,
        area,
        title,
        list_rows::messages(&app.messages, w),
        scroll,
    );
}

fn review_lines(app: &App, rows: Vec<review_rows::Row>) -> Vec<Line<'static>> {
    use review_rows::Role;
    let t = &app.theme;
    super::styled_lines(rows, |r| match r {
        Role::Plain => ratatui::style::Style::default(),
        Role::Same | Role::Folded => t.muted(),
        Role::Added => t.diff_added(),
        Role::Removed => t.diff_removed(),
        Role::Fixed => t.ok(),
        Role::Severity(s) => t.severity(s),
        Role::Text => t.text(),
    })
}

/// The focused column's title starts with `▶` (its border is styled too; this shows without colour).
fn mark(focused: bool) -> &'static str {
    if focused {
        "▶ "
    } else {
        ""
    }
}

/// A scroll position shown in a column's title: "12-30/140".
fn position(scroll: u16, shown: u16, rows: usize) -> String {
    if rows <= shown as usize {
        return String::new();
    }
    let first = scroll as usize + 1;
    let last = (scroll as usize + shown as usize).min(rows);
    format!("{first}-{last}/{rows} ")
}

fn review(app: &App, f: &mut Frame, area: Rect, scroll: [u16; 2], right: bool) {
    let t = &app.theme;
    let (r, cols) = review_rows::columns(area);
    super::clear(f, r, &app.theme);
    let keys = " a accept · r reject+stop · n ask again · e edit · Tab column · Esc later ";
    match &app.run.pending {
        Some(Pending::PlanText(text)) => {
            let keys = " a accept · r reject+stop · n ask again · e edit · ↑ ↓ scroll · Esc later ";
            let max = app.review_max_scroll()[0];
            let p = Paragraph::new(text.clone())
                .wrap(Wrap { trim: false })
                .scroll((scroll[0].min(max), 0))
                .style(t.text())
                .block(
                    block(" Step 1 textual plan ".to_string(), true, t)
                        .title_bottom(Line::styled(keys, t.title(true))),
                );
            f.render_widget(p, r);
        }
        Some(Pending::Model {
            origin, current, ..
        }) => {
            let Some(review) = &app.review_diff else {
                return;
            };
            let (added, removed) = (review.added, review.removed);
            let from = match origin {
                Origin::Llm => "the LLM",
                Origin::Repair => "deterministic repairs",
                Origin::Edit => "your edit",
                Origin::Opened => "a file",
            };
            // Numbered as the timeline numbers it (the panes, step 4 and the export do too).
            let title = format!(
                " Iteration {}, proposed by {from}: +{added} −{removed} lines, {} error(s) ",
                current.at,
                current.errors()
            );
            let outer = block(title, true, t).title_bottom(Line::styled(keys, t.title(true)));
            f.render_widget(outer, r);
            columns(app, f, review, cols, scroll, right, ["diff", "diagnostics"]);
        }
        None if app.review_diff.as_ref().is_some_and(|r| r.unreadable) => {
            unreadable_review(app, f, r, cols, scroll, right)
        }
        None => {
            let p = Paragraph::new("Nothing waits for review.")
                .style(t.muted())
                .block(block(" Review ".into(), true, t));
            f.render_widget(p, r);
        }
    }
}

/// The review of an LLM reply that could not be read: the reply (capped, control characters
/// removed) beside why it could not be read; it can only be rejected.
fn unreadable_review(
    app: &App,
    f: &mut Frame,
    r: Rect,
    cols: [Rect; 2],
    scroll: [u16; 2],
    right: bool,
) {
    let t = &app.theme;
    let (Some(review), Some(it)) = (&app.review_diff, app.run.unreadable_waiting()) else {
        return;
    };
    let keys = " n reject+ask again · r reject+stop · Tab column · Esc later ";
    let bytes = it.raw.as_deref().map_or(0, str::len);
    let title = format!(
        " Iteration {}, from the LLM: UNREADABLE reply ({bytes} bytes) ",
        app.run.unreadable_review.unwrap_or(0)
    );
    let outer = block(title, true, t).title_bottom(Line::styled(keys, t.title(true)));
    f.render_widget(outer, r);
    columns(app, f, review, cols, scroll, right, ["reply", "why"]);
}

/// A review's two columns, each scrolled and titled with its name and position; `right`: the
/// second has the focus.
fn columns(
    app: &App,
    f: &mut Frame,
    review: &review_rows::ReviewDiff,
    cols: [Rect; 2],
    scroll: [u16; 2],
    right: bool,
    names: [&str; 2],
) {
    let t = &app.theme;
    let inner = [review_rows::inner(cols[0]), review_rows::inner(cols[1])];
    let rows = review.rows([inner[0].0, inner[1].0]);
    let max = app.review_max_scroll();
    for (i, rows) in rows.into_iter().enumerate() {
        let focused = right == (i == 1);
        let s = scroll[i].min(max[i]);
        let n = rows.len();
        f.render_widget(
            Paragraph::new(review_lines(app, rows))
                .scroll((s, 0))
                .block(block(
                    format!(
                        " {}{} {}",
                        mark(focused),
                        names[i],
                        position(s, inner[i].1, n)
                    ),
                    focused,
                    t,
                )),
            cols[i],
        );
    }
}

fn input(app: &App, f: &mut Frame, area: Rect, purpose: InputPurpose, text: &str) {
    let r = centered(area, 76, 5);
    super::clear(f, r, &app.theme);
    let title = match purpose {
        InputPurpose::Note => " Note for the LLM (Enter sends and asks again, Esc back) ",
        InputPurpose::Goal => " Your goal (Enter starts, Esc cancels) ",
    };
    // A text longer than the box shows its end, where the cursor is.
    let (rows, _) = super::wrap_rows(
        vec![Line::raw(format!("{text}▏"))],
        r.width.saturating_sub(2).max(1),
    );
    let shown = r.height.saturating_sub(2) as usize;
    let skip = rows.len().saturating_sub(shown);
    let p = Paragraph::new(rows.into_iter().skip(skip).collect::<Vec<_>>())
        .style(app.theme.text())
        .block(block(title.into(), true, &app.theme));
    f.render_widget(p, r);
}

/// The final check and export. Its bottom part (what is written, the destination being typed, an
/// error, the keys) is always shown whole; the findings above it take what room is left and scroll
/// (`↑ ↓ PgUp PgDn Home End`), so at 80x24 no key goes into a field the user cannot see. The dialog
/// is as tall as its content, up to the screen.
fn export(app: &App, f: &mut Frame, area: Rect, dir: &str, exists: &[String], scroll: u16) {
    let t = &app.theme;
    let width = area.width.saturating_sub(8).max(1);
    let mut bottom = vec![
        Line::raw(""),
        Line::styled(
            match crate::pipeline::outputs::plan_missing(&app.run) {
                None => "Writes model.json, domain.pddl, problem.pddl, plan.txt, report.json and report.md to:".to_string(),
                Some(why) => format!("Writes model.json, report.json, report.md (and the PDDL if the model has no errors) — no plan.txt: {why}. To:"),
            },
            t.muted(),
        ),
        Line::styled(format!("  {dir}▏"), t.json(JsonRole::String)),
    ];
    if let Some(e) = &app.export_error {
        bottom.push(Line::styled(
            e.clone(),
            t.severity(crate::diagnostic::Severity::Error),
        ));
    }
    bottom.push(if exists.is_empty() {
        Line::styled(
            "Enter export · ↑ ↓ scroll the check · Esc cancel",
            t.muted(),
        )
    } else {
        Line::styled(
            format!(
                "These files exist: {}. Overwrite? y yes · any other key no",
                exists.join(", ")
            ),
            t.severity(crate::diagnostic::Severity::Warning),
        )
    });
    let (bottom, _) = super::wrap_rows(bottom, width);
    let todo = crate::pipeline::outputs::findings(&app.run);
    let mut items = Vec::new();
    if todo.is_empty() {
        items.push(Line::styled(
            "  nothing: no warnings, a plan exists and uses every action",
            t.ok(),
        ));
    }
    for item in todo {
        items.push(Line::styled(format!("  • {item}"), t.text()));
    }
    let (items, _) = super::wrap_rows(items, width);
    let wanted = (1 + items.len() + bottom.len() + 2).min(u16::MAX as usize) as u16;
    let r = centered(area, width + 2, wanted.min(area.height.saturating_sub(2)));
    super::clear(f, r, &app.theme);
    let outer = block(" Export ".into(), true, t);
    let inner = outer.inner(r);
    f.render_widget(outer, r);
    // The findings keep at least their heading and one row; the bottom part gets the rest, and on
    // a tiny screen keeps its last rows (the field and the keys) rather than its first.
    let bottom_h = (bottom.len() as u16).min(inner.height.saturating_sub(2));
    let skip = bottom.len() - bottom_h as usize;
    let parts = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Min(0), Constraint::Length(bottom_h)])
        .split(inner);
    f.render_widget(
        Paragraph::new(bottom.into_iter().skip(skip).collect::<Vec<_>>()),
        parts[1],
    );
    let shown = parts[0].height.saturating_sub(1);
    let max = items
        .len()
        .saturating_sub(shown as usize)
        .min(u16::MAX as usize) as u16;
    let at = scroll.min(max);
    let heading = if items.len() > shown as usize {
        let last = (at as usize + shown as usize).min(items.len());
        format!(
            "Final check, rows {}-{last} of {} (↑ ↓) — what needs a human look:",
            at + 1,
            items.len()
        )
    } else {
        "Final check — what still needs a human look before deployment:".to_string()
    };
    let (mut lines, _) = super::wrap_rows(vec![Line::styled(heading, t.title(true))], width);
    lines.truncate(1);
    lines.extend(items.into_iter().skip(at as usize).take(shown as usize));
    f.render_widget(Paragraph::new(lines), parts[0]);
}
