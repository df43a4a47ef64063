//! Overlays drawn over the panes: help (from the keymap table), the review of a proposal (diff plus
//! fixed and introduced diagnostics), text input, the editor, the export / final check, quit question.

use super::block;
use super::layout::centered;
use crate::diagnostic::Diagnostic;
use crate::model::diff::{diagnostic_changes, diff_lines, diff_stats, DiffLine};
use crate::pipeline::{Origin, Pending};
use crate::tui::app::{App, InputPurpose, Overlay};
use crate::tui::keymap::{Context, BINDINGS};
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect) {
    let Some(o) = &app.overlay else { return };
    match o {
        Overlay::Help { scroll } => help(app, f, area, *scroll),
        Overlay::Review { scroll } => review(app, f, area, *scroll),
        Overlay::Input { purpose, text } => input(app, f, area, *purpose, text),
        Overlay::Editor(ed) => editor(app, f, area, ed),
        Overlay::Export { dir, exists } => export(app, f, area, dir, exists),
        Overlay::ConfirmQuit => {
            let r = centered(area, 60, 5);
            f.render_widget(Clear, r);
            let p = Paragraph::new("Work is running. Quit anyway? The session stays resumable (--resume DIR).\n\ny quit · any other key: stay")
                .wrap(Wrap { trim: true })
                .style(app.theme.text())
                .block(block(" Quit? ".into(), true, &app.theme));
            f.render_widget(p, r);
        }
    }
}

fn help(app: &App, f: &mut Frame, area: Rect, scroll: u16) {
    let t = &app.theme;
    let r = centered(area, 86, area.height.saturating_sub(2));
    f.render_widget(Clear, r);
    let mut lines = Vec::new();
    for ctx in [
        Context::Global,
        Context::Start,
        Context::Diagnostics,
        Context::Step4,
        Context::Review,
        Context::Editor,
    ] {
        lines.push(Line::styled(ctx.title(), t.title(true)));
        for b in BINDINGS
            .iter()
            .filter(|b| b.context == ctx && !b.desc.is_empty())
        {
            lines.push(Line::from(vec![
                Span::styled(format!("  {:<12}", b.keys), t.json("key")),
                Span::styled(b.desc, t.text()),
            ]));
        }
    }
    let p = Paragraph::new(lines).scroll((scroll, 0)).block(block(
        " Keys (? or Esc closes, ↑ ↓ scroll) ".into(),
        true,
        t,
    ));
    f.render_widget(p, r);
}

fn diag_line<'a>(app: &App, sign: &'a str, d: &Diagnostic) -> Line<'a> {
    Line::from(vec![
        Span::styled(sign, app.theme.severity(d.severity)),
        Span::styled(format!("[{}] {}", d.code, d.message), app.theme.text()),
    ])
}

fn review(app: &App, f: &mut Frame, area: Rect, scroll: u16) {
    let t = &app.theme;
    let r = centered(
        area,
        area.width.saturating_sub(4),
        area.height.saturating_sub(2),
    );
    f.render_widget(Clear, r);
    let keys = " a accept · r reject · n ask again with a note · e edit · Esc later ";
    match &app.run.pending {
        Some(Pending::PlanText(text)) => {
            let p = Paragraph::new(text.clone())
                .wrap(Wrap { trim: false })
                .scroll((scroll, 0))
                .style(t.text())
                .block(
                    block(" Step 1 textual plan ".to_string(), true, t)
                        .title_bottom(Line::styled(keys, t.title(true))),
                );
            f.render_widget(p, r);
        }
        Some(Pending::Model {
            iteration,
            origin,
            current,
        }) => {
            let (old_json, old_diags): (&str, &[Diagnostic]) = match &app.run.current {
                Some(c) => (&c.json, &c.diagnostics),
                None => ("", &[]),
            };
            let d = diff_lines(old_json, &current.json);
            let (added, removed) = diff_stats(&d);
            let (fixed, introduced) = diagnostic_changes(old_diags, &current.diagnostics);
            let from = match origin {
                Origin::Llm => "the LLM",
                Origin::Repair => "deterministic repairs",
                Origin::Edit => "an edit",
                Origin::Opened => "a file",
            };
            let title = format!(
                " Proposal {iteration} from {from}: +{added} −{removed} lines, {} error(s) ",
                current.errors()
            );
            let outer = block(title, true, t).title_bottom(Line::styled(keys, t.title(true)));
            let inner = outer.inner(r);
            f.render_widget(outer, r);
            let cols = Layout::default()
                .direction(Direction::Horizontal)
                .constraints([Constraint::Percentage(58), Constraint::Percentage(42)])
                .split(inner);
            let diff: Vec<Line> = d
                .iter()
                .filter(|l| !matches!(l, DiffLine::Same(_)) || d.len() < 400)
                .map(|l| match l {
                    DiffLine::Same(s) => Line::styled(format!("  {s}"), t.muted()),
                    DiffLine::Added(s) => Line::styled(format!("+ {s}"), t.diff_added()),
                    DiffLine::Removed(s) => Line::styled(format!("- {s}"), t.diff_removed()),
                })
                .collect();
            f.render_widget(
                Paragraph::new(diff)
                    .scroll((scroll, 0))
                    .block(block(" diff ".into(), false, t)),
                cols[0],
            );
            let mut lines = vec![Line::styled(format!("fixed ({})", fixed.len()), t.ok())];
            lines.extend(fixed.iter().map(|d| diag_line(app, "✓ ", d)));
            lines.push(Line::styled(
                format!("introduced ({})", introduced.len()),
                t.severity(crate::diagnostic::Severity::Error),
            ));
            lines.extend(introduced.iter().map(|d| diag_line(app, "✗ ", d)));
            f.render_widget(
                Paragraph::new(lines)
                    .wrap(Wrap { trim: false })
                    .block(block(" diagnostics ".into(), false, t)),
                cols[1],
            );
        }
        None => {
            let p = Paragraph::new("Nothing waits for review.")
                .style(t.muted())
                .block(block(" Review ".into(), true, t));
            f.render_widget(p, r);
        }
    }
}

fn input(app: &App, f: &mut Frame, area: Rect, purpose: InputPurpose, text: &str) {
    let r = centered(area, 76, 5);
    f.render_widget(Clear, r);
    let title = match purpose {
        InputPurpose::Note => " Note for the LLM (Enter sends and asks again, Esc back) ",
        InputPurpose::Goal => " Your goal (Enter starts, Esc cancels) ",
    };
    let p = Paragraph::new(format!("{text}▏"))
        .wrap(Wrap { trim: false })
        .style(app.theme.text())
        .block(block(title.into(), true, &app.theme));
    f.render_widget(p, r);
}

fn editor(app: &App, f: &mut Frame, area: Rect, ed: &crate::tui::editor::Editor) {
    let t = &app.theme;
    f.render_widget(Clear, area);
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Min(3), Constraint::Length(7)])
        .split(area);
    let state = if ed.parses {
        format!("parses, {} error(s)", ed.errors())
    } else {
        "does NOT parse".into()
    };
    let mut area_widget = ed.area.clone();
    area_widget.set_block(block(
        format!(" Editing — {state} — Ctrl-S submit · Ctrl-R re-check · Esc leave "),
        true,
        t,
    ));
    area_widget.set_style(t.text());
    f.render_widget(&area_widget, rows[0]);
    let mut lines = Vec::new();
    if let Some(m) = &ed.message {
        lines.push(Line::styled(
            m.clone(),
            t.severity(crate::diagnostic::Severity::Error),
        ));
    }
    for d in ed.diagnostics.iter().take(5) {
        lines.push(Line::from(vec![
            Span::styled(format!("{} ", d.severity), t.severity(d.severity)),
            Span::styled(format!("{} ", d.location()), t.muted()),
            Span::styled(d.message.clone(), t.text()),
        ]));
    }
    if ed.diagnostics.len() > 5 {
        lines.push(Line::styled(
            format!("… and {} more", ed.diagnostics.len() - 5),
            t.muted(),
        ));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(block(" live check ".into(), false, t)),
        rows[1],
    );
}

fn export(app: &App, f: &mut Frame, area: Rect, dir: &str, exists: &[String]) {
    let t = &app.theme;
    let r = centered(
        area,
        area.width.saturating_sub(6),
        area.height.saturating_sub(2),
    );
    f.render_widget(Clear, r);
    let mut lines = vec![Line::styled(
        "Final check — what still needs a human look before deployment:",
        t.title(true),
    )];
    let todo = crate::pipeline::outputs::findings(&app.run);
    if todo.is_empty() {
        lines.push(Line::styled(
            "  nothing: no warnings, a plan exists and uses every action",
            t.ok(),
        ));
    }
    for item in todo {
        lines.push(Line::styled(format!("  • {item}"), t.text()));
    }
    lines.push(Line::raw(""));
    lines.push(Line::styled(
        match crate::pipeline::outputs::plan_missing(&app.run) {
            None => "Writes model.json, domain.pddl, problem.pddl, plan.txt, report.json and report.md to:".to_string(),
            Some(why) => format!("Writes model.json, report.json, report.md (and the PDDL if the model has no errors) — no plan.txt: {why}. To:"),
        },
        t.muted(),
    ));
    lines.push(Line::styled(format!("  {dir}▏"), t.json("string")));
    if exists.is_empty() {
        lines.push(Line::styled("Enter export · Esc cancel", t.muted()));
    } else {
        lines.push(Line::styled(
            format!(
                "These files exist: {}. Overwrite? y yes · any other key no",
                exists.join(", ")
            ),
            t.severity(crate::diagnostic::Severity::Warning),
        ));
    }
    let p = Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(block(" Export ".into(), true, t));
    f.render_widget(p, r);
}
