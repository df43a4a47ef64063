//! The status line: provider and model, step and iteration, elapsed time, tokens, a spinner while
//! anything runs, the automatic-mode flag, and the latest notice.

use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

const SPINNER: [&str; 8] = ["⠋", "⠙", "⠹", "⠸", "⠼", "⠴", "⠦", "⠧"];

pub fn render(app: &App, f: &mut Frame, area: Rect) {
    let t = &app.theme;
    let mut spans = Vec::new();
    let busy = (app.running && !app.review_waiting) || app.run.step4_running.is_some();
    spans.push(Span::styled(
        if busy {
            format!(" {} ", SPINNER[(app.tick as usize) % SPINNER.len()])
        } else {
            "   ".into()
        },
        t.spinner(),
    ));
    let provider = if app.opts.demo {
        "DEMO (scripted replay)".to_string()
    } else {
        format!("{} {}", app.opts.provider, app.opts.model)
    };
    spans.push(Span::styled(provider, t.status()));
    let (i, o) = app.run.tokens();
    let step = step_text(app);
    let secs = app.elapsed.as_secs();
    spans.push(Span::styled(
        format!(
            " │ {step} │ {} │ {:02}:{:02} │ {i}+{o} tok │ {}",
            if app.run.started {
                format!("it {}/{}", app.run.iterations, app.run.max_iterations)
            } else {
                "no run".into()
            },
            secs / 60,
            secs % 60,
            if app.auto { "AUTO" } else { "review" }
        ),
        t.status(),
    ));
    let notice = app.notice.clone().unwrap_or_else(|| " ? help".into());
    spans.push(Span::styled(format!(" │ {notice}"), t.status()));
    f.render_widget(Paragraph::new(Line::from(spans)).style(t.status()), area);
}

/// What the session is doing, or where it stands. A verdict is named only for the current model:
/// after a roll back or an edit the line says step 4 is stale instead.
fn step_text(app: &App) -> String {
    if app.review_waiting {
        return "waiting for your review (v)".into();
    }
    if app.run.step4_running.is_some() {
        let s = app.step4_elapsed().as_secs();
        return format!("step 4 running {:02}:{:02} (Esc)", s / 60, s % 60);
    }
    if app.running {
        return app.working.clone().unwrap_or_else(|| "working".into());
    }
    if app.run.step4_stale() {
        let ran = app
            .run
            .step4
            .as_ref()
            .and_then(|p| p.model_at)
            .map_or("another model".into(), |i| format!("it {i}"));
        return format!("step 4 stale (ran on {ran}): p");
    }
    if let Some(p) = app.run.plan_for_current() {
        return match p.status {
            crate::plan::Status::Solved => format!("step 4: plan of {} steps", p.plan.len()),
            s => format!("step 4: {s}"),
        };
    }
    match &app.run.finished {
        Some((true, _)) => "finished".into(),
        Some((false, _)) => "stopped".into(),
        None => "idle".into(),
    }
}
