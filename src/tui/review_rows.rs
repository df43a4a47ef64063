//! The review overlay's row model: where its two columns go, the diff's rows (changes with three
//! lines of context, long unchanged runs folded, long lines wrapped onto rows marked `↪`) and the
//! diagnostics' rows (fixed, introduced and remaining, then which of the prompt's hints an LLM
//! correction took), each at a column width. The diff is computed
//! once per proposal ([`ReviewDiff`], kept in the app's state); the view draws its rows and the app
//! scrolls by them, so both columns scroll exactly as far as they have rows. No drawing here.

use crate::diagnostic::{Diagnostic, Severity};
use crate::digest::Fingerprint;
use crate::model::diff::{diagnostic_changes, diff_lines, diff_stats, DiffLine};
use crate::pipeline::{Pending, RunState};
use crate::tui::wrap::{wrap, StyledLine};
use ratatui::layout::{Constraint, Direction, Layout, Rect};

/// Unchanged lines kept on each side of a change.
pub const CONTEXT: usize = 3;

/// What a run of text is, for the view to pick its style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Plain,
    Same,
    Added,
    Removed,
    Folded,
    Fixed,
    Severity(Severity),
    Text,
}

pub type Row = StyledLine<Role>;

/// The review's outer rectangle in the main area, and its two columns (diff, diagnostics), each
/// with its border.
pub fn columns(main: Rect) -> (Rect, [Rect; 2]) {
    let w = main.width.saturating_sub(4).min(main.width);
    let h = main.height.saturating_sub(2).min(main.height);
    let outer = Rect::new(
        main.x + (main.width - w) / 2,
        main.y + (main.height - h) / 2,
        w,
        h,
    );
    let inner = Rect::new(
        outer.x.saturating_add(1),
        outer.y.saturating_add(1),
        outer.width.saturating_sub(2),
        outer.height.saturating_sub(2),
    );
    let cols = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(58), Constraint::Percentage(42)])
        .split(inner);
    (outer, [cols[0], cols[1]])
}

/// The inside of a column (its border removed): the width rows wrap at and the rows it shows.
pub fn inner(col: Rect) -> (u16, u16) {
    (
        col.width.saturating_sub(2).max(1),
        col.height.saturating_sub(2),
    )
}

fn line(text: String, role: Role) -> Row {
    StyledLine::styled(text, role, Role::Plain)
}

/// The diff as lines: every change, `CONTEXT` unchanged lines around each, and one folded line
/// for each longer unchanged run. A diff without changes shows every line.
pub fn diff_lines_shown(old: &str, new: &str) -> Vec<Row> {
    shown(&diff_lines(old, new))
}

/// The lines of a diff as shown (see [`diff_lines_shown`]).
fn shown(d: &[DiffLine]) -> Vec<Row> {
    let changed: Vec<usize> = d
        .iter()
        .enumerate()
        .filter(|(_, l)| !matches!(l, DiffLine::Same(_)))
        .map(|(i, _)| i)
        .collect();
    let near = |i: usize| {
        changed.is_empty()
            || changed
                .iter()
                .any(|&c| i + CONTEXT >= c && i <= c + CONTEXT)
    };
    let mut out = Vec::new();
    let mut folded = 0;
    for (i, l) in d.iter().enumerate() {
        if !near(i) {
            folded += 1;
            continue;
        }
        if folded > 0 {
            out.push(line(
                format!("  ⋯ {folded} unchanged line(s)"),
                Role::Folded,
            ));
            folded = 0;
        }
        out.push(match l {
            DiffLine::Same(s) => line(format!("  {s}"), Role::Same),
            DiffLine::Added(s) => line(format!("+ {s}"), Role::Added),
            DiffLine::Removed(s) => line(format!("- {s}"), Role::Removed),
        });
    }
    if folded > 0 {
        out.push(line(
            format!("  ⋯ {folded} unchanged line(s)"),
            Role::Folded,
        ));
    }
    out
}

fn diag(sign: &str, d: &Diagnostic) -> Row {
    StyledLine {
        style: Role::Plain,
        spans: vec![
            (Role::Severity(d.severity), sign.to_string()),
            (Role::Text, format!("[{}] {}", d.code, d.message)),
        ],
    }
}

/// How many errors and warnings (infos count with warnings) a group holds, in words.
fn tally(ds: &[&Diagnostic]) -> String {
    let errors = ds.iter().filter(|d| d.severity == Severity::Error).count();
    let others = ds.len() - errors;
    let plural = |n: usize, one: &str| format!("{n} {one}{}", if n == 1 { "" } else { "s" });
    match (errors, others) {
        (0, 0) => "none".to_string(),
        (e, 0) => plural(e, "error"),
        (0, w) => plural(w, "warning"),
        (e, w) => format!("{}, {}", plural(e, "error"), plural(w, "warning")),
    }
}

/// The diagnostics column as lines: those the proposal fixed, those it introduced, then those that
/// remain (in the model before and after it), each group counted by severity.
pub fn diag_lines(old: &[Diagnostic], new: &[Diagnostic]) -> Vec<Row> {
    let (fixed, introduced) = diagnostic_changes(old, new);
    let remaining: Vec<&Diagnostic> = new
        .iter()
        .filter(|d| !introduced.iter().any(|i| std::ptr::eq(*i, *d)))
        .collect();
    let mut out = vec![line(format!("fixed: {}", tally(&fixed)), Role::Fixed)];
    out.extend(fixed.iter().map(|d| diag("✓ ", d)));
    out.push(line(
        format!("introduced: {}", tally(&introduced)),
        Role::Severity(Severity::Error),
    ));
    out.extend(introduced.iter().map(|d| diag("✗ ", d)));
    out.push(line(
        format!("remaining: {}", tally(&remaining)),
        Role::Text,
    ));
    out.extend(remaining.iter().map(|d| diag("· ", d)));
    out
}

/// How far a proposal took one hint: at how many of the pointers its patch touches the proposal
/// holds the patched value, of how many (`None`: the patch does not apply to the previous model).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Hint {
    pub title: String,
    pub agreement: Option<(usize, usize)>,
}

impl Hint {
    /// Taken: applying its patch to the previous model gives, at each pointer it touches, the value
    /// the proposal has ([`crate::patch::reaches`]).
    pub fn taken(&self) -> bool {
        self.agreement.is_some_and(|(a, n)| a == n)
    }
}

/// The hints an LLM correction's prompt listed (its "Possible fix" lines; one listed for several
/// findings counts once), each with how far the proposal took it. Empty for a proposal not from
/// the LLM.
pub fn hints_taken(run: &RunState) -> Vec<Hint> {
    let Some(Pending::Model {
        origin: crate::pipeline::Origin::Llm,
        current,
        ..
    }) = &run.pending
    else {
        return Vec::new();
    };
    let Some(step) = run.calls.last().and_then(|c| c.step) else {
        return Vec::new();
    };
    let mut hints = crate::pipeline::prompts::hinted_fixes(step, run);
    if hints.is_empty() {
        return Vec::new();
    }
    let mut seen = Vec::new();
    hints.retain(|f| {
        let new = !seen.contains(f);
        seen.push(*f);
        new
    });
    let value = |json: &str| serde_json::from_str::<serde_json::Value>(json).ok();
    let (Some(before), Some(after)) = (
        run.current.as_ref().and_then(|c| value(&c.json)),
        value(&current.json),
    ) else {
        return Vec::new();
    };
    hints
        .into_iter()
        .map(|f| Hint {
            title: f.title.clone(),
            agreement: crate::patch::agreement(&before, &after, &f.patch),
        })
        .collect()
}

/// The hints' lines: how many the proposal took, then each: `✓` taken, `◐` partly (at some of
/// the entries it changes), `·` not.
fn hint_lines(hints: &[Hint]) -> Vec<Row> {
    if hints.is_empty() {
        return Vec::new();
    }
    let taken = hints.iter().filter(|h| h.taken()).count();
    let mut out = vec![line(
        format!("hints taken: {taken} of {}", hints.len()),
        Role::Text,
    )];
    out.extend(hints.iter().map(|h| match h.agreement {
        _ if h.taken() => line(format!("✓ {}", h.title), Role::Fixed),
        Some((a, n)) if a > 0 => line(
            format!("◐ {} (partly: {a} of {n} entries)", h.title),
            Role::Text,
        ),
        _ => line(format!("· {}", h.title), Role::Same),
    }));
    out
}

/// Which proposal a [`ReviewDiff`] is of: the proposal's place and fingerprint, and the
/// fingerprint of the current model it is compared with.
type ReviewKey = (usize, Fingerprint, Option<Fingerprint>);

/// The review of a pending model proposal against the current model, computed once when the
/// proposal arrives (a diff is quadratic in the worst case; a frame only wraps its lines).
#[derive(Clone, Debug, PartialEq)]
pub struct ReviewDiff {
    key: ReviewKey,
    /// The diff's lines, unwrapped.
    diff: Vec<Row>,
    /// The diagnostics column's lines, unwrapped.
    diags: Vec<Row>,
    /// Lines the proposal adds and removes.
    pub added: usize,
    pub removed: usize,
    /// The review is of an LLM reply that could not be read: the first column is the reply, the
    /// second why it could not be read.
    pub unreadable: bool,
}

fn key(run: &RunState) -> Option<ReviewKey> {
    let old = run.current.as_ref().map(|c| c.fingerprint.clone());
    match &run.pending {
        Some(Pending::Model { current, .. }) => {
            Some((current.at, current.fingerprint.clone(), old))
        }
        Some(Pending::PlanText(_)) => None,
        None => {
            let at = run.unreadable_review?;
            let it = run.timeline.get(at)?;
            let raw = it.raw.as_deref().unwrap_or_default();
            Some((at, Fingerprint::of(raw), old))
        }
    }
}

/// The most bytes of an unreadable reply its review shows.
pub const MAX_RAW_SHOWN: usize = 16 * 1024;

/// An unreadable reply as its review shows it: at most [`MAX_RAW_SHOWN`] bytes, control characters
/// removed (a tab becomes two spaces), and a last line saying what was left out.
fn raw_lines(raw: &str) -> Vec<Row> {
    let mut end = raw.len().min(MAX_RAW_SHOWN);
    while !raw.is_char_boundary(end) {
        end -= 1;
    }
    let mut removed = 0;
    let mut out: Vec<Row> = raw[..end]
        .split('\n')
        .map(|l| {
            let kept: String = l
                .replace('\t', "  ")
                .chars()
                .filter(|c| {
                    let control = crate::text::is_control(*c);
                    removed += usize::from(control && *c != '\r');
                    !control
                })
                .collect();
            line(kept, Role::Text)
        })
        .collect();
    let mut notes = Vec::new();
    if end < raw.len() {
        notes.push(format!("{} more bytes not shown", raw.len() - end));
    }
    if removed > 0 {
        notes.push(format!("{removed} control character(s) removed"));
    }
    if !notes.is_empty() {
        out.push(line(format!("  ⋯ {}", notes.join("; ")), Role::Folded));
    }
    out
}

impl ReviewDiff {
    /// The review of `run`'s pending model proposal (`None` when none is pending), reusing `kept`
    /// when it is of the same proposal and current model.
    pub fn of(run: &RunState, kept: Option<ReviewDiff>) -> Option<ReviewDiff> {
        let key = key(run)?;
        if let Some(k) = kept.filter(|k| k.key == key) {
            return Some(k);
        }
        let Some(Pending::Model { current, .. }) = &run.pending else {
            let it = run.unreadable_waiting()?;
            let mut why = vec![line(
                "could not be read:".to_string(),
                Role::Severity(Severity::Error),
            )];
            why.extend(it.diagnostics.iter().map(|d| diag("✗ ", d)));
            why.push(line(
                "n rejects it and asks again (why goes with it, and your note); r rejects it and stops"
                    .to_string(),
                Role::Text,
            ));
            return Some(ReviewDiff {
                key,
                diff: raw_lines(it.raw.as_deref().unwrap_or_default()),
                diags: why,
                added: 0,
                removed: 0,
                unreadable: true,
            });
        };
        let (old_json, old_diags): (&str, &[Diagnostic]) = match &run.current {
            Some(c) => (&c.json, &c.diagnostics),
            None => ("", &[]),
        };
        let d = diff_lines(old_json, &current.json);
        let (added, removed) = diff_stats(&d);
        let mut diags = diag_lines(old_diags, &current.diagnostics);
        diags.extend(hint_lines(&hints_taken(run)));
        Some(ReviewDiff {
            key,
            diff: shown(&d),
            diags,
            added,
            removed,
            unreadable: false,
        })
    }

    /// The rows of both columns at these column widths. Long diff lines wrap onto rows marked `↪`,
    /// as in the model pane.
    pub fn rows(&self, widths: [u16; 2]) -> [Vec<Row>; 2] {
        let diff = self
            .diff
            .iter()
            .cloned()
            .flat_map(|l| crate::tui::wrap::continued(l, widths[0], Role::Folded))
            .collect();
        let diags = wrap(self.diags.clone(), widths[1]).0;
        [diff, diags]
    }
}

/// The furthest each column scrolls in a terminal of `size`: its rows minus the rows it shows. A
/// model proposal scrolls by its review's rows, the textual plan by its wrapped lines.
pub fn max_scroll(
    review: Option<&ReviewDiff>,
    pending: Option<&Pending>,
    size: (u16, u16),
) -> [u16; 2] {
    let (outer, cols) = columns(crate::tui::geometry::main_area(size));
    let (a, b) = (inner(cols[0]), inner(cols[1]));
    let fit =
        |rows: usize, shown: u16| rows.saturating_sub(shown as usize).min(u16::MAX as usize) as u16;
    match (review, pending) {
        (Some(r), Some(Pending::Model { .. }))
        | (
            Some(
                r @ ReviewDiff {
                    unreadable: true, ..
                },
            ),
            None,
        ) => {
            let [d, g] = r.rows([a.0, b.0]);
            [fit(d.len(), a.1), fit(g.len(), b.1)]
        }
        (_, Some(Pending::PlanText(text))) => {
            let (w, h) = inner(outer);
            let lines = text
                .lines()
                .map(|l| line(l.to_string(), Role::Text))
                .collect();
            [fit(wrap(lines, w).0.len(), h), 0]
        }
        _ => [0, 0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_unchanged_lines_fold_and_context_stays() {
        let old: String = (0..20).map(|i| format!("l{i}\n")).collect();
        let new = old.replace("l10\n", "L10\n");
        let rows = diff_lines_shown(&old, &new);
        let text: Vec<String> = rows.iter().map(|r| r.text()).collect();
        assert_eq!(text[0], "  ⋯ 7 unchanged line(s)");
        assert_eq!(text[1], "  l7");
        assert!(text.contains(&"- l10".to_string()) && text.contains(&"+ L10".to_string()));
        assert_eq!(
            text.last().map(String::as_str),
            Some("  ⋯ 6 unchanged line(s)")
        );
        assert_eq!(rows.len(), 1 + 3 + 2 + 3 + 1);
    }

    #[test]
    fn a_review_is_computed_once_per_proposal_and_current_model() {
        use crate::pipeline::state::Current;
        use crate::pipeline::Origin;
        let json = include_str!("../../tests/fixtures/models/gripper.json");
        let edited = json.replacen("gripper", "gripper-two", 1);
        let mut run = RunState {
            current: Current::from_json(json, &[], 0),
            ..RunState::default()
        };
        run.pending = Some(Pending::Model {
            iteration: 1,
            origin: Origin::Llm,
            current: Box::new(Current::from_json(&edited, &[], 1).unwrap()),
        });
        let r = ReviewDiff::of(&run, None).unwrap();
        assert_eq!((r.added, r.removed), (1, 1));
        let mut kept = r.clone();
        kept.added = 99;
        assert_eq!(ReviewDiff::of(&run, Some(kept.clone())).unwrap().added, 99);
        // Another current model (a roll back, an edit): computed again.
        run.current = None;
        let again = ReviewDiff::of(&run, Some(kept)).unwrap();
        assert_eq!(again.removed, 0);
        assert!(again.added > 1);
        run.pending = None;
        assert_eq!(ReviewDiff::of(&run, Some(again)), None);
    }

    #[test]
    fn a_diff_without_changes_shows_every_line() {
        assert_eq!(diff_lines_shown("a\nb\n", "a\nb\n").len(), 2);
    }

    #[test]
    fn a_review_counts_errors_and_warnings_apart_and_lists_what_remains() {
        use crate::diagnostic::Code;
        let d = |code, path: &str| Diagnostic::new(code, path, format!("at {path}"), "fix it");
        let old = [
            d(Code::DuplicatedPredicate, "/predicates/1"),
            d(Code::UnusedPredicate, "/predicates/2"),
        ];
        let new = [
            d(Code::UnusedPredicate, "/predicates/2"),
            d(Code::DuplicatedPredicate, "/predicates/3"),
            d(Code::UnusedPredicate, "/predicates/4"),
        ];
        let text: Vec<String> = diag_lines(&old, &new).iter().map(|r| r.text()).collect();
        assert_eq!(
            text,
            [
                "fixed: 1 error",
                "✓ [duplicated-predicate] at /predicates/1",
                "introduced: 1 error, 1 warning",
                "✗ [duplicated-predicate] at /predicates/3",
                "✗ [unused-predicate] at /predicates/4",
                "remaining: 1 warning",
                "· [unused-predicate] at /predicates/2",
            ]
        );
    }
}
