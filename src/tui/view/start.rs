//! The start screen: pick one of the paper's scenarios, type a goal, or resume a recent session.

use super::block;
use crate::pipeline::scenario::SCENARIOS;
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect) {
    let t = &app.theme;
    let mut lines = vec![
        // One line, so it wraps at the terminal's width.
        Line::styled(
            "From a goal to a consistent PDDL domain: step 1 textual plan → step 2 JSON model → step 3 checks and corrections (you review each) → step 4 planner and reachability.",
            t.text(),
        ),
        Line::raw(""),
    ];
    if let Some(n) = &app.opts.demo_note {
        lines.push(Line::styled(
            n.clone(),
            t.severity(crate::diagnostic::Severity::Warning),
        ));
        lines.push(Line::raw(""));
    }
    lines.push(Line::styled(
        if app.opts.recent.is_empty() {
            "Choose a scenario (↑ ↓, Enter) or press g to type a goal:"
        } else {
            "Choose a scenario or a session (↑ ↓, Enter), or press g to type a goal:"
        },
        t.title(false),
    ));
    // The selected row is marked with `▶` as well as coloured, so it shows without colour
    // (NO_COLOR, a monochrome terminal).
    let row = |selected: bool, text: String| {
        let (mark, style) = if selected {
            ("▶ ", t.selection())
        } else {
            ("  ", t.text())
        };
        Line::styled(format!("{mark}{text}"), style)
    };
    for (i, s) in SCENARIOS.iter().enumerate() {
        lines.push(row(
            i == app.start_sel,
            format!("{:<10} {}", s.name, s.title),
        ));
    }
    lines.push(row(
        app.start_sel == SCENARIOS.len(),
        "(your own goal…)".to_string(),
    ));
    // Recent sessions, one row each (the label cut to the row), resumed with Enter.
    for (i, s) in app.opts.recent.iter().enumerate() {
        let room = usize::from(area.width).saturating_sub(s.name.chars().count() + 14);
        let mut label: String = s.label.chars().take(room).collect();
        if label.chars().count() < s.label.chars().count() {
            label.pop();
            label.push('…');
        }
        lines.push(row(
            app.start_sel == SCENARIOS.len() + 1 + i,
            format!("resume {}  {label}", s.name),
        ));
    }
    if let Some(s) = app
        .start_sel
        .checked_sub(SCENARIOS.len() + 1)
        .and_then(|r| app.opts.recent.get(r))
    {
        lines.push(Line::raw(""));
        lines.push(Line::styled(
            format!("Enter resumes the session in {}", s.dir.display()),
            t.muted(),
        ));
    } else if let Some(s) = SCENARIOS.get(app.start_sel) {
        lines.push(Line::raw(""));
        lines.push(Line::styled(format!("Goal: {}", s.goal), t.muted()));
    } else if app.opts.demo && app.start_sel == SCENARIOS.len() {
        lines.push(Line::raw(""));
        lines.push(Line::styled(
            crate::tui::app::DEMO_GOAL,
            t.severity(crate::diagnostic::Severity::Warning),
        ));
    }
    let p = Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(block(" pddl-forge ".into(), true, t));
    f.render_widget(p, area);
}
