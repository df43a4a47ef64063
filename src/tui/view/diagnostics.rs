//! Pane 3: diagnostics grouped by Table I kind with counts, each with its message and suggestion; the
//! error count per iteration as a bar line; a severity filter.

use super::block;
use crate::diagnostic::Diagnostic;
use crate::tui::app::{App, Filter};
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];

/// How an iteration of the timeline stands, as the bar line marks it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Accepted (or the opened model): no mark.
    Accepted,
    /// Rejected: `✗`.
    Rejected,
    /// Waiting for a review: `?`.
    Pending,
    /// The reply could not be read as a model: `!`.
    Unreadable,
}

impl Mark {
    fn sign(self) -> &'static str {
        match self {
            Mark::Accepted => "",
            Mark::Rejected => "✗",
            Mark::Pending => "?",
            Mark::Unreadable => "!",
        }
    }
}

/// The marks of the timeline's iterations.
pub fn marks(app: &App) -> Vec<Mark> {
    let last = app.run.timeline.len().saturating_sub(1);
    app.run
        .timeline
        .iter()
        .enumerate()
        .map(|(i, it)| match (it.json.is_some(), it.accepted) {
            (false, _) => Mark::Unreadable,
            (true, Some(false)) => Mark::Rejected,
            (true, None) if i == last && app.run.pending.is_some() => Mark::Pending,
            _ => Mark::Accepted,
        })
        .collect()
}

/// `8 ▇ 1 ▁ 0 ▁`-style error counts per iteration, each with its mark (`✗` rejected, `?` waiting
/// for review, `!` unreadable); the viewed one in brackets.
pub fn sparkline(counts: &[(usize, Mark)], viewed: Option<usize>) -> String {
    let max = counts.iter().map(|c| c.0).max().unwrap_or(0).max(1);
    counts
        .iter()
        .enumerate()
        .map(|(i, &(c, mark))| {
            let bar = BARS[(c * 7).div_ceil(max).min(7)];
            let bar = if c == 0 { '·' } else { bar };
            let sign = mark.sign();
            if viewed == Some(i) {
                format!("[{sign}{bar}{c}]")
            } else {
                format!("{sign}{bar}{c}")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The legend of the marks the bar line shows (none when it shows none).
fn legend(counts: &[(usize, Mark)]) -> String {
    let said: Vec<&str> = [
        (Mark::Rejected, "✗ rejected"),
        (Mark::Pending, "? waiting"),
        (Mark::Unreadable, "! unreadable"),
    ]
    .into_iter()
    .filter(|(m, _)| counts.iter().any(|c| c.1 == *m))
    .map(|(_, s)| s)
    .collect();
    if said.is_empty() {
        String::new()
    } else {
        format!(" ({})", said.join(", "))
    }
}

pub fn render(app: &App, f: &mut Frame, area: Rect, focused: bool) {
    let t = &app.theme;
    let all = app.shown_diagnostics();
    let errors = all.iter().filter(|d| d.is_error()).count();
    let shown = app.filtered_diagnostics();
    let filter = match app.filter {
        Filter::All => "",
        Filter::Errors => ", errors only",
        Filter::Warnings => ", warnings only",
    };
    let title = format!(
        " 3 Diagnostics: {errors} error(s), {} warning(s){filter} ",
        all.len() - errors
    );
    let mut lines: Vec<Line> = Vec::new();
    let counts: Vec<(usize, Mark)> = app
        .run
        .timeline
        .iter()
        .map(|i| i.errors)
        .zip(marks(app))
        .collect();
    if !counts.is_empty() {
        lines.push(Line::from(vec![
            Span::styled("errors per iteration: ", t.muted()),
            Span::styled(sparkline(&counts, app.view_iter), t.text()),
            Span::styled(legend(&counts), t.muted()),
        ]));
    }
    // The filtered list is already grouped by kind (in the order the app selects through it):
    // one heading per run of a kind, keeping each diagnostic's index for selection.
    let mut groups: Vec<(&str, Vec<(usize, &Diagnostic)>)> = Vec::new();
    for (i, d) in shown.iter().enumerate() {
        match groups.last_mut() {
            Some((kind, ds)) if *kind == d.kind() => ds.push((i, d)),
            _ => groups.push((d.kind(), vec![(i, d)])),
        }
    }
    let step4 = app.shown_step4_findings();
    let mut selected_line = 0;
    for (kind, ds) in &groups {
        // Step 4's findings (the only ones of their kind) hold for this problem file only.
        let of = if ds.iter().any(|(_, d)| step4.contains(d)) {
            ": step 4, this problem"
        } else {
            ""
        };
        lines.push(Line::styled(
            format!("{kind}{of} ({})", ds.len()),
            t.title(false),
        ));
        for (i, d) in ds {
            let sel = *i == app.diag_sel;
            if sel {
                selected_line = lines.len();
            }
            let marker = if sel && focused { "▶ " } else { "  " };
            let mut head = Line::from(vec![
                Span::raw(marker),
                Span::styled(format!("{} ", d.severity), t.severity(d.severity)),
                Span::styled(format!("{} ", d.location()), t.muted()),
                Span::styled(d.message.clone(), t.text()),
            ]);
            if sel {
                head = head.style(t.selection());
            }
            lines.push(head);
            lines.push(Line::styled(format!("    → {}", d.suggestion), t.muted()));
            if sel {
                fix_lines(d, app.shown_fix_index(d), &mut lines, t);
            }
        }
    }
    if shown.is_empty() {
        lines.push(Line::styled(
            if app.shown_json().is_some() {
                "no findings"
            } else {
                "(no model yet)"
            },
            t.muted(),
        ));
    }
    let inner_h = area.height.saturating_sub(2) as usize;
    let (rows, first_row) = super::wrap_rows(lines, area.width.saturating_sub(2));
    // Keep the selected diagnostic (its head, suggestion and fixes) on screen.
    let sel_lines = 2 + app
        .filtered_diagnostics()
        .get(app.diag_sel)
        .map_or(0, |d| shown_fixes(d, app.shown_fix_index(d)));
    let sel_top = first_row.get(selected_line).copied().unwrap_or(0);
    let sel_end = first_row
        .get(selected_line + sel_lines)
        .copied()
        .unwrap_or(rows.len());
    let scroll = if sel_end > inner_h {
        (sel_end - inner_h).min(sel_top)
    } else {
        0
    };
    f.render_widget(
        Paragraph::new(rows)
            .scroll((scroll as u16, 0))
            .block(block(title, focused, t)),
        area,
    );
}

/// The most fixes listed under the selected finding, and the most edits shown of the shown one.
const MAX_FIXES_SHOWN: usize = 3;

/// The fixes listed: at most `MAX_FIXES_SHOWN` of the `n`, always with the shown one.
fn fix_window(n: usize, shown: usize) -> std::ops::Range<usize> {
    let start = shown
        .saturating_sub(MAX_FIXES_SHOWN - 1)
        .min(n.saturating_sub(MAX_FIXES_SHOWN));
    start..(start + MAX_FIXES_SHOWN).min(n)
}

/// Lines the selected finding's fixes take: a line per fix listed, and the shown fix's edits.
fn shown_fixes(d: &crate::diagnostic::Diagnostic, shown: usize) -> usize {
    fix_window(d.fixes.len(), shown).len()
        + d.fixes
            .get(shown)
            .map_or(0, |f| f.patch.len().min(MAX_FIXES_SHOWN))
}

/// The selected finding's fixes, best first, with how sure each is (several: numbered, the shown
/// one marked `▸`); under the shown one (`n` picks it, `a` applies it), its edits as a small diff
/// (`+` add, `-` remove, `~` replace, `→` move) on the model as written.
fn fix_lines(
    d: &crate::diagnostic::Diagnostic,
    shown: usize,
    lines: &mut Vec<Line<'static>>,
    t: &super::Theme,
) {
    use crate::patch::Op;
    let n = d.fixes.len();
    for i in fix_window(n, shown) {
        let f = &d.fixes[i];
        let head = match (n, i == shown) {
            (1, _) => format!("    fix ({}): {}", f.applicability, f.title),
            (_, true) => format!("    ▸ fix {}/{n} ({}): {}", i + 1, f.applicability, f.title),
            (_, false) => format!("      fix {}/{n} ({}): {}", i + 1, f.applicability, f.title),
        };
        lines.push(Line::styled(head, t.text()));
        if i != shown {
            continue;
        }
        for op in f.patch.iter().take(MAX_FIXES_SHOWN) {
            let value =
                |v: &serde_json::Value| crate::text::sanitize_line(&v.to_string()).into_owned();
            let edit = match op {
                Op::Add { path, value: v, .. } => format!("      + {path}: {}", value(v)),
                Op::Remove { path } => format!("      - {path}"),
                Op::Replace { path, value: v, .. } => format!("      ~ {path}: {}", value(v)),
                Op::Move { from, path } => format!("      → {from} to {path}"),
            };
            lines.push(Line::styled(edit, t.muted()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{fix_window, legend, sparkline, Mark};

    #[test]
    fn the_fixes_listed_always_hold_the_shown_one() {
        assert_eq!(fix_window(1, 0), 0..1);
        assert_eq!(fix_window(5, 0), 0..3);
        assert_eq!(fix_window(5, 2), 0..3);
        assert_eq!(fix_window(5, 3), 1..4);
        assert_eq!(fix_window(5, 4), 2..5);
        assert_eq!(fix_window(0, 0), 0..0);
    }

    #[test]
    fn sparkline_marks_the_viewed_iteration() {
        let a = Mark::Accepted;
        assert_eq!(sparkline(&[(8, a), (1, a), (0, a)], Some(1)), "█8 [▂1] ·0");
    }

    #[test]
    fn sparkline_marks_rejected_waiting_and_unreadable_iterations() {
        let counts = [
            (8, Mark::Accepted),
            (3, Mark::Rejected),
            (0, Mark::Unreadable),
            (1, Mark::Pending),
        ];
        assert_eq!(sparkline(&counts, Some(1)), "█8 [✗▄3] !·0 ?▂1");
        assert_eq!(legend(&counts), " (✗ rejected, ? waiting, ! unreadable)");
        assert_eq!(legend(&counts[..1]), "");
    }
}
