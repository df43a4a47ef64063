//! Pane 4: step 4 — the plan, unreachable actions and goals, unused actions, the involved-actions rate
//! and the verdict; stepping through the plan shows the state after each action.

use super::block;
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let t = &app.theme;
    let mut lines: Vec<Line> = Vec::new();
    let title = if app.step4_running {
        " 4 Step 4 — planning… ".to_string()
    } else {
        " 4 Step 4: plan and reachability ".to_string()
    };
    let Some(s) = app.step4_summary() else {
        lines.push(Line::styled(
            "not run yet — p: built-in planner, P: Fast Downward",
            t.muted(),
        ));
        f.render_widget(Paragraph::new(lines).block(block(title, focused, t)), area);
        return;
    };
    let ok =
        s.status == "solved" && s.unused_actions.is_empty() && s.unreachable_actions.is_empty();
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
        if app.plan_step > 0 {
            let step = s.plan.get(app.plan_step - 1).cloned().unwrap_or_default();
            lines.push(Line::styled(
                format!("state after step {} {step}:", app.plan_step),
                t.title(false),
            ));
            match app.trace.as_ref().and_then(|tr| tr.get(app.plan_step)) {
                Some(state) => lines.push(Line::styled(state.join("  "), t.text())),
                None => lines.push(Line::styled(
                    "(the plan does not replay on this model)",
                    t.muted(),
                )),
            }
        }
        lines.push(Line::styled(
            format!("plan ({} steps; ← → step through):", s.plan.len()),
            t.title(false),
        ));
        for (i, step) in s.plan.iter().enumerate() {
            let sel = app.plan_step == i + 1;
            let style = if sel { t.selection() } else { t.plan("step") };
            lines.push(Line::styled(
                format!("{}{:>3} {step}", if sel { "▶" } else { " " }, i + 1),
                style,
            ));
        }
    }
    let p = Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .scroll((app.scroll[3], 0))
        .block(block(title, focused, t));
    f.render_widget(p, area);
}
