//! The status line: provider and model, step and iteration, elapsed time, tokens, a spinner while
//! anything runs and the automatic-mode flag, fitted to the width (fields dropped by priority);
//! and the message line above it (the latest message, styled by its severity).

use crate::diagnostic::Severity;
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

const SPINNER: [&str; 8] = ["⠋", "⠙", "⠹", "⠸", "⠼", "⠴", "⠦", "⠧"];

/// A field of the status line: its text, a shorter form, and when it goes as the line narrows.
struct Field {
    text: String,
    short: Option<String>,
    /// Lower goes first; the step (the highest) is never dropped, only cut.
    keep: u8,
}

/// Fits the fields into `width` columns: shorten or drop them, lowest `keep` first; the last field
/// left is cut with `…`.
fn fit(mut fields: Vec<Field>, width: usize) -> String {
    let join = |fs: &[Field]| {
        fs.iter()
            .map(|f| f.text.as_str())
            .collect::<Vec<_>>()
            .join(" │ ")
    };
    loop {
        let line = join(&fields);
        if line.chars().count() <= width || fields.len() <= 1 {
            break;
        }
        let Some(i) = (0..fields.len())
            .filter(|&i| fields[i].keep < u8::MAX)
            .min_by_key(|&i| fields[i].keep)
        else {
            break;
        };
        match fields[i].short.take() {
            Some(short) => {
                fields[i].text = short;
                fields[i].keep = fields[i].keep.saturating_add(40);
            }
            None => {
                fields.remove(i);
            }
        }
    }
    let line = join(&fields);
    if line.chars().count() <= width {
        return line;
    }
    let mut cut: String = line.chars().take(width.saturating_sub(1)).collect();
    cut.push('…');
    cut
}

/// Who writes the models: the configured provider (the one `c` and a new run use), or for an opened
/// model no LLM at all until one is called (it was not made with the demo, nor with anyone).
fn provider_label(app: &App) -> (String, String) {
    let opened = app.run.started
        && app.run.calls.is_empty()
        && app
            .run
            .timeline
            .first()
            .is_some_and(|i| i.origin == crate::pipeline::Origin::Opened);
    match (opened, app.opts.demo) {
        (true, true) => ("opened file · no LLM".into(), "no LLM".into()),
        (true, false) => (
            format!(
                "opened file · c asks {} {}",
                app.opts.provider, app.opts.model
            ),
            "no LLM yet".into(),
        ),
        (false, true) => ("DEMO (scripted replay)".into(), "DEMO".into()),
        (false, false) => (
            format!("{} {}", app.opts.provider, app.opts.model),
            app.opts.model.clone(),
        ),
    }
}

/// Which iteration the current model is (the timeline's numbering, which every pane, the review
/// and step 4 use) and how many of the run's LLM corrections are spent.
fn iteration_field(app: &App) -> Field {
    if !app.run.started {
        return Field {
            text: "no run".into(),
            short: None,
            keep: 50,
        };
    }
    let (used, max) = (app.run.iterations, app.run.max_iterations);
    let at = app
        .run
        .current
        .as_ref()
        .map_or("–".to_string(), |c| c.at.to_string());
    Field {
        text: format!("iteration {at} · corrections {used}/{max}"),
        short: Some(format!("it {at} · {used}/{max}")),
        keep: 50,
    }
}

pub fn render(app: &App, f: &mut Frame, area: Rect) {
    let t = &app.theme;
    let busy =
        (app.session.running() && !app.session.review_waiting()) || app.run.step4_running.is_some();
    let spinner = if busy {
        format!(" {} ", SPINNER[(app.tick as usize) % SPINNER.len()])
    } else {
        "   ".into()
    };
    let (provider, short) = provider_label(app);
    let secs = app.elapsed.as_secs();
    let field = |text: String, short: Option<String>, keep: u8| Field { text, short, keep };
    let fields = vec![
        field(provider, Some(short), 30),
        field(step_text(app), None, u8::MAX),
        iteration_field(app),
        field(clock(secs), None, 20),
        field(tokens(&app.run), None, 10),
        field(if app.auto { "AUTO" } else { "review" }.into(), None, 60),
    ];
    let width = (area.width as usize).saturating_sub(3);
    let line = Line::from(vec![
        Span::styled(spinner, t.spinner()),
        Span::styled(fit(fields, width), t.status()),
    ]);
    f.render_widget(Paragraph::new(line).style(t.status()), area);
}

/// The message line: the latest message (errors and warnings in their severity's style), else a
/// failure that still stands, else where help and the messages are.
pub fn render_message(app: &App, f: &mut Frame, area: Rect) {
    let t = &app.theme;
    let width = area.width as usize;
    let shown = app
        .notice
        .as_ref()
        .map(|n| (n.severity, n.text.clone()))
        // Else a failure's first line (the rest is in the plan pane and the history).
        .or_else(|| {
            let first = app.failure.as_ref()?.lines().next()?.to_string();
            Some((Severity::Error, first))
        });
    let line = match shown {
        Some((sev, text)) => {
            let sign = match sev {
                Severity::Error => "✗ ",
                Severity::Warning => "! ",
                Severity::Info => "· ",
            };
            let more = " (M: all)";
            let full = format!(" {sign}{text}");
            let text = if full.chars().count() <= width {
                full
            } else {
                let keep = width.saturating_sub(more.chars().count() + 1);
                let mut cut: String = full.chars().take(keep).collect();
                cut.push('…');
                cut.push_str(more);
                cut
            };
            Line::styled(
                text,
                match sev {
                    Severity::Info => t.text(),
                    s => t.severity(s),
                },
            )
        }
        None => Line::styled(" ? help · M messages", t.muted()),
    };
    f.render_widget(Paragraph::new(line).style(t.base()), area);
}

/// What the session is doing, or where it stands. A verdict is named only for the current model:
/// after a roll back or an edit the line says step 4 is stale instead.
fn step_text(app: &App) -> String {
    if app.session.review_waiting() {
        return "waiting for your review (v)".into();
    }
    if app.run.step4_running.is_some() {
        let s = app.step4_elapsed().as_secs();
        return format!("step 4 running {:02}:{:02} (Esc)", s / 60, s % 60);
    }
    if app.session.running() {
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
    if let Some(i) = app.viewing_other_iteration() {
        return format!("viewing it {i}: L returns");
    }
    if let Some(p) = app.step4_summary() {
        return match p.status {
            crate::plan::Status::Solved => {
                format!("step 4: plan of {}", crate::plan::steps(p.plan.len()))
            }
            s => format!("step 4: {s}"),
        };
    }
    match &app.run.finished {
        Some((true, _)) => "finished".into(),
        Some((false, _)) => "stopped".into(),
        None => "idle".into(),
    }
}

/// `input+output tok`, marked `≥` when a provider did not report some call's usage (the sum is then
/// a lower bound).
fn tokens(run: &crate::pipeline::RunState) -> String {
    let (i, o) = run.tokens();
    let at_least = if run.calls_without_usage() > 0 {
        "≥"
    } else {
        ""
    };
    format!("{at_least}{i}+{o} tok")
}

/// `mm:ss`, or `h:mm:ss` from an hour on.
fn clock(secs: u64) -> String {
    match secs / 3600 {
        0 => format!("{:02}:{:02}", secs / 60, secs % 60),
        h => format!("{h}:{:02}:{:02}", secs / 60 % 60, secs % 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_a_lower_bound_when_a_call_reported_none() {
        use crate::pipeline::state::CallStat;
        let mut run = crate::pipeline::RunState::default();
        let call = |i, o| CallStat {
            input_tokens: i,
            output_tokens: o,
            ..CallStat::default()
        };
        run.calls.push(call(Some(100), Some(50)));
        assert_eq!(tokens(&run), "100+50 tok");
        // A failed call has no usage and is no unknown.
        run.calls.push(CallStat {
            failed: true,
            ..CallStat::default()
        });
        assert_eq!(tokens(&run), "100+50 tok");
        run.calls.push(call(None, Some(7)));
        assert_eq!(tokens(&run), "≥100+57 tok");
    }

    fn fld(text: &str, short: Option<&str>, keep: u8) -> Field {
        Field {
            text: text.into(),
            short: short.map(str::to_string),
            keep,
        }
    }

    #[test]
    fn fields_go_lowest_first_and_the_step_stays() {
        let fields = || {
            vec![
                fld("DEMO (scripted replay)", Some("DEMO"), 30),
                fld("waiting for your review (v)", None, u8::MAX),
                fld("it 0/15", None, 50),
                fld("0+0 tok", None, 10),
            ]
        };
        let all = fit(fields(), 200);
        assert_eq!(
            all,
            "DEMO (scripted replay) │ waiting for your review (v) │ it 0/15 │ 0+0 tok"
        );
        assert_eq!(
            fit(fields(), all.chars().count() - 1),
            "DEMO (scripted replay) │ waiting for your review (v) │ it 0/15"
        );
        assert_eq!(
            fit(fields(), 45),
            "DEMO │ waiting for your review (v) │ it 0/15"
        );
        assert_eq!(fit(fields(), 34), "DEMO │ waiting for your review (v)");
        assert_eq!(fit(fields(), 27), "waiting for your review (v)");
        assert_eq!(fit(fields(), 10), "waiting f…");
    }
}
