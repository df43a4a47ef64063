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
    let busy = (app.running && !app.review_waiting) || app.step4_running;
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
    let step = if app.review_waiting {
        "waiting for your review (v)".to_string()
    } else {
        app.working.clone().unwrap_or_else(|| {
            if app.running {
                "working".into()
            } else {
                "idle".into()
            }
        })
    };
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
