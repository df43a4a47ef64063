//! Pane 4: step 4 — the plan, unreachable actions and goals, unused actions, the involved-actions rate
//! and the verdict; stepping through the plan shows the state after each action.

use super::{block, wrap_rows};
use crate::tui::app::{App, Pane};
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;
use std::ops::Range;

/// The pane's text, one entry per logical line, and which lines are the selected plan step with the
/// state after it (`None` when no step is selected). `None` as a whole before step 4 ran.
fn content(app: &App) -> Option<(Vec<Line<'static>>, Option<Range<usize>>)> {
    let t = &app.theme;
    let s = app.step4_summary()?;
    let mut lines: Vec<Line<'static>> = Vec::new();
    let mut selected = None;
    let ok = s.status == crate::plan::Status::Solved
        && s.unused_actions.is_empty()
        && s.unreachable_actions.is_empty();
    lines.push(Line::from(vec![
        Span::styled("verdict: ", t.muted()),
        Span::styled(
            s.verdict_text.clone(),
            if ok {
                t.plan("verdict_ok")
            } else {
                t.plan("verdict_bad")
            },
        ),
    ]));
    let rate = s
        .involved_actions_rate
        .map(|r| format!(", {:.0}% of the actions involved", r * 100.0))
        .unwrap_or_default();
    lines.push(Line::styled(
        format!("{}: {} in {:.3} s{rate}", s.planner, s.message, s.seconds),
        t.muted(),
    ));
    for a in &s.unreachable_actions {
        lines.push(Line::styled(
            format!("unreachable action: {a}"),
            t.plan("unreachable"),
        ));
    }
    for g in &s.unreachable_goals {
        lines.push(Line::styled(
            format!("unreachable goal: {g}"),
            t.plan("unreachable"),
        ));
    }
    if !s.unused_actions.is_empty() {
        lines.push(Line::styled(
            format!("unused actions: {}", s.unused_actions.join(", ")),
            t.plan("unused"),
        ));
    }
    for d in s
        .findings
        .iter()
        .filter(|d| {
            d.code.as_str() == "unreachable-action" || d.code.as_str() == "unreachable-goal"
        })
        .take(4)
    {
        lines.push(Line::styled(format!("  → {}", d.message), t.muted()));
    }
    if !s.plan.is_empty() {
        lines.push(Line::styled(
            format!("plan ({} steps; ← → step through):", s.plan.len()),
            t.title(false),
        ));
        for (i, step) in s.plan.iter().enumerate() {
            let sel = app.plan_step == i + 1;
            let style = if sel { t.selection() } else { t.plan("step") };
            let first = lines.len();
            lines.push(Line::styled(
                format!("{}{:>3} {step}", if sel { "▶" } else { " " }, i + 1),
                style,
            ));
            if !sel {
                continue;
            }
            // The state right under its step, so stepping shows both together.
            let heading = Span::styled(format!("  state after step {}: ", i + 1), t.title(false));
            lines.push(
                match app.trace.as_ref().and_then(|tr| tr.get(app.plan_step)) {
                    Some(state) => {
                        Line::from(vec![heading, Span::styled(state.join("  "), t.text())])
                    }
                    None => Line::from(vec![
                        heading,
                        Span::styled("(the plan does not replay on this model)", t.muted()),
                    ]),
                },
            );
            selected = Some(first..lines.len());
        }
    }
    Some((lines, selected))
}

/// The pane's rows wrapped to `width` columns, and the rows of the selected step with its state.
pub fn rows(app: &App, width: u16) -> (Vec<Line<'static>>, Option<Range<usize>>) {
    let Some((lines, selected)) = content(app) else {
        return (Vec::new(), None);
    };
    let n = lines.len();
    let (rows, first_row) = wrap_rows(lines, width);
    let row_of = |line: usize| first_row.get(line).copied().unwrap_or(rows.len());
    let selected = selected.map(|r| {
        row_of(r.start)..if r.end >= n {
            rows.len()
        } else {
            row_of(r.end)
        }
    });
    (rows, selected)
}

/// The first row shown in a pane of `width` x `height` inner cells: the requested scroll
/// (`app.scroll` of this pane) moved as little as needed to keep the selected plan step, and as much
/// of the state after it as fits, on screen; never past the end.
pub fn offset(app: &App, width: u16, height: u16) -> u16 {
    let (rows, selected) = rows(app, width);
    first_shown(app, rows.len(), selected, height)
}

fn first_shown(app: &App, rows: usize, selected: Option<Range<usize>>, height: u16) -> u16 {
    let h = height as usize;
    let mut off = app.scroll[Pane::Step4.index()] as usize;
    if let Some(sel) = selected {
        let lo = sel.end.saturating_sub(h).min(sel.start);
        off = off.clamp(lo, sel.start);
    }
    off.min(rows.saturating_sub(h)) as u16
}

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let t = &app.theme;
    let title = if app.step4_running {
        " 4 Step 4 — planning… ".to_string()
    } else {
        " 4 Step 4: plan and reachability ".to_string()
    };
    if app.step4_summary().is_none() {
        let line = Line::styled(
            "not run yet — p: built-in planner, P: Fast Downward",
            t.muted(),
        );
        f.render_widget(Paragraph::new(line).block(block(title, focused, t)), area);
        return;
    }
    let (w, h) = (area.width.saturating_sub(2), area.height.saturating_sub(2));
    let (rows, selected) = rows(app, w);
    let scroll = first_shown(app, rows.len(), selected, h);
    let p = Paragraph::new(rows)
        .scroll((scroll, 0))
        .block(block(title, focused, t));
    f.render_widget(p, area);
}
