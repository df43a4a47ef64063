//! The step-4 pane's row model: what rows it has at a width (each run of text with a role, not a
//! colour), which rows are the selected plan step with the state after it, and the first row shown
//! so that step stays in view. The view draws these rows; the app scrolls by them. No drawing here.

use crate::tui::app::{App, Pane, PlanTrace};
use crate::tui::wrap::{wrap, StyledLine};
use std::ops::Range;

/// What a run of text is, for the view to pick its style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// No style of its own (the line's style applies).
    Plain,
    Muted,
    VerdictOk,
    VerdictBad,
    Unreachable,
    Unused,
    Heading,
    Step,
    Selected,
    Text,
    /// An atom a step made true.
    Added,
    /// An atom a step made false.
    Removed,
}

pub type Row = StyledLine<Role>;

/// The rows of the pane and the rows of the selected step with its state (`None` when no step is
/// selected).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Rows {
    pub rows: Vec<Row>,
    pub selected: Option<Range<usize>>,
}

fn line(text: String, role: Role) -> Row {
    StyledLine::styled(text, role, Role::Plain)
}

fn spans(spans: Vec<(Role, String)>) -> Row {
    StyledLine {
        style: Role::Plain,
        spans,
    }
}

/// The pane's text, one entry per logical line, and which lines are the selected plan step with the
/// state after it. `None` as a whole before step 4 ran.
fn content(app: &App) -> Option<(Vec<Row>, Option<Range<usize>>)> {
    let s = app.step4_summary()?;
    let mut lines: Vec<Row> = Vec::new();
    let mut selected = None;
    let ok = s.status == crate::plan::Status::Solved
        && s.unused_actions.is_empty()
        && s.unreachable_actions.is_empty();
    lines.push(spans(vec![
        (Role::Muted, "verdict: ".into()),
        (
            if ok {
                Role::VerdictOk
            } else {
                Role::VerdictBad
            },
            s.verdict_text.clone(),
        ),
    ]));
    let rate = s
        .involved_actions_rate
        .map(|r| format!(", {:.0}% of the actions involved", r * 100.0))
        .unwrap_or_default();
    // A step 4 that did not finish says why in its verdict already: here only how long it ran
    // (unknown for one the stopped process left running).
    lines.push(line(
        if s.interrupted {
            format!("{}: how long it ran is not known", s.planner)
        } else if s.verdict_text.ends_with(s.message.as_str()) {
            format!("{} ran {:.3} s", s.planner, s.seconds)
        } else {
            format!("{}: {} in {:.3} s{rate}", s.planner, s.message, s.seconds)
        },
        Role::Muted,
    ));
    // A plan proves the goal reachable and says so above; anything else says what is proved.
    if s.goal_reachable != Some(true) {
        lines.push(line(
            format!("goal: {}", crate::pipeline::outputs::goal_phrase(s)),
            if s.goal_reachable == Some(false) {
                Role::Unreachable
            } else {
                Role::Muted
            },
        ));
    }
    for a in &s.unreachable_actions {
        lines.push(line(format!("unreachable action: {a}"), Role::Unreachable));
    }
    for g in &s.unreachable_goals {
        lines.push(line(format!("unreachable goal: {g}"), Role::Unreachable));
    }
    if !s.unused_actions.is_empty() {
        lines.push(line(
            format!("unused actions: {}", s.unused_actions.join(", ")),
            Role::Unused,
        ));
    }
    let dead = s
        .findings
        .iter()
        .filter(|d| d.code.as_str() == "dead-conditional-effect")
        .count();
    if dead > 0 {
        lines.push(line(
            format!("conditional effects that never fire: {dead}"),
            Role::Unused,
        ));
    }
    for d in s.findings.iter().filter(|d| {
        matches!(
            d.code.as_str(),
            "unreachable-action" | "unreachable-goal" | "dead-conditional-effect"
        )
    }) {
        lines.push(line(format!("  → {}", d.message), Role::Muted));
    }
    if !s.plan.is_empty() {
        lines.push(line(
            match &s.cost {
                Some(c) => format!(
                    "plan ({}, cost {c}; ← → step through):",
                    crate::plan::steps(s.plan.len())
                ),
                None => format!(
                    "plan ({}; ← → step through):",
                    crate::plan::steps(s.plan.len())
                ),
            },
            Role::Heading,
        ));
        // The initial state, before step 1: selected by stepping back from step 1.
        let sel = app.trace().is_some() && app.plan_step == 0;
        let first = lines.len();
        lines.push(line(
            format!("{}  0 (initial state)", if sel { "▶" } else { " " }),
            if sel { Role::Selected } else { Role::Muted },
        ));
        if sel {
            state_rows(app, 0, &mut lines);
            selected = Some(first..lines.len());
        }
        for (i, step) in s.plan.iter().enumerate() {
            let sel = app.plan_step == i + 1;
            let role = if sel { Role::Selected } else { Role::Step };
            let first = lines.len();
            lines.push(line(
                format!("{}{:>3} {step}", if sel { "▶" } else { " " }, i + 1),
                role,
            ));
            if !sel {
                continue;
            }
            // What it changed and the state right under its step, so stepping shows them together.
            state_rows(app, i + 1, &mut lines);
            selected = Some(first..lines.len());
        }
    }
    Some((lines, selected))
}

/// The rows under the selected state `i` (0: the initial state): what step `i` changed, the
/// state's atoms that actions change, the derived atoms holding (for a model with derived
/// predicates), and last the atoms of predicates no action changes.
fn state_rows(app: &App, i: usize, lines: &mut Vec<Row>) {
    let trace = app.trace().filter(|tr| i < tr.len());
    let Some(tr) = trace else {
        let asked = matches!(app.trace, PlanTrace::Asked(_));
        let (heading, why) = if i == 0 {
            ("  initial state: ".to_string(), "(unknown)")
        } else if asked {
            (format!("  state after step {i}: "), "(replaying the plan…)")
        } else {
            (
                format!("  state after step {i}: "),
                "(the plan does not replay on this model)",
            )
        };
        lines.push(spans(vec![
            (Role::Heading, heading),
            (Role::Muted, why.into()),
        ]));
        return;
    };
    if let Some(c) = tr.change(i) {
        let mut row = vec![(Role::Heading, "  changes: ".to_string())];
        let atoms = c.added.iter().map(|a| (Role::Added, format!("+{a}")));
        let atoms = atoms.chain(c.removed.iter().map(|a| (Role::Removed, format!("−{a}"))));
        for (k, atom) in atoms.enumerate() {
            if k > 0 {
                row.push((Role::Plain, "  ".into()));
            }
            row.push(atom);
        }
        if row.len() == 1 {
            row.push((Role::Muted, "none".into()));
        }
        lines.push(spans(row));
    }
    let heading = if i == 0 {
        "  initial state: ".to_string()
    } else {
        format!("  state after step {i}: ")
    };
    // The atoms of predicates no action changes go last, apart: they are the same in every state.
    let changed = app
        .current()
        .map(|c| c.model.changed_predicates())
        .unwrap_or_default();
    let (fluent, fixed): (Vec<String>, Vec<String>) =
        tr.state(i).unwrap_or_default().into_iter().partition(|a| {
            let pred = a.split('(').next().unwrap_or(a);
            changed.is_empty() || changed.contains(pred)
        });
    lines.push(spans(vec![
        (Role::Heading, heading),
        (Role::Text, fluent.join("  ")),
    ]));
    if let Some(derived) = tr.derived(i) {
        lines.push(spans(vec![
            (Role::Heading, "  derived: ".to_string()),
            if derived.is_empty() {
                (Role::Muted, "none".into())
            } else {
                (Role::Text, derived.join("  "))
            },
        ]));
    }
    if !fixed.is_empty() {
        lines.push(spans(vec![
            (
                Role::Heading,
                "  static (no action changes them): ".to_string(),
            ),
            (Role::Muted, fixed.join("  ")),
        ]));
    }
}

/// What the pane says when the current model has no step-4 result: it runs, the last result is for
/// another model (never shown beside this one), or step 4 has not run.
pub fn placeholder(app: &App) -> (String, Role) {
    if let Some(r) = &app.run.step4_running {
        let secs = app.step4_elapsed().as_secs();
        return (
            format!(
                "planning with {} for {:02}:{:02} (limit {:.0} s) — Esc cancels",
                r.planner,
                secs / 60,
                secs % 60,
                r.timeout_seconds
            ),
            Role::Text,
        );
    }
    if let Some(i) = app.viewing_other_iteration() {
        // After a roll back the current model can be before the viewed iteration: the key that
        // steps toward it depends on the side it is on; `L` goes back from anywhere.
        let (of, toward) = match app.current() {
            Some(c) if c.at > i => (format!("the current model (iteration {})", c.at), "]"),
            Some(c) => (format!("the current model (iteration {})", c.at), "["),
            None => ("the current model".into(), "]"),
        };
        return (
            format!(
                "viewing iteration {i}: step 4 is shown only for {of} — L returns to it \
                 ({toward} steps toward it)"
            ),
            Role::Muted,
        );
    }
    if let Some(why) = app.run.step4_staleness() {
        let next = match app.current().map(|c| c.errors()) {
            Some(n) if n > 0 => format!("fix its {n} error(s), then press p"),
            _ => "press p".into(),
        };
        return (format!("{why} — {next}"), Role::VerdictBad);
    }
    (
        "not run yet — p: built-in planner, P: Fast Downward".into(),
        Role::Muted,
    )
}

/// The pane's title: which model the result is for, or that a planner runs.
pub fn title(app: &App) -> String {
    if app.run.step4_running.is_some() {
        return " 4 Step 4 — planning… ".into();
    }
    match app.step4_summary().and_then(|s| s.model_at) {
        Some(i) => format!(" 4 Step 4 on iteration {i} "),
        None => " 4 Step 4: plan and reachability ".into(),
    }
}

/// The pane's rows wrapped to `width` columns, and the rows of the selected step with its state.
pub fn rows(app: &App, width: u16) -> Rows {
    let Some((lines, selected)) = content(app) else {
        return Rows::default();
    };
    let n = lines.len();
    let (rows, first_row) = wrap(lines, width);
    let row_of = |line: usize| first_row.get(line).copied().unwrap_or(rows.len());
    let selected = selected.map(|r| {
        row_of(r.start)..if r.end >= n {
            rows.len()
        } else {
            row_of(r.end)
        }
    });
    Rows { rows, selected }
}

/// The scroll that follows the selection in a pane of `width` x `height` inner cells: the current
/// scroll (`app.scroll` of this pane) moved as little as needed to keep the selected plan step, and
/// as much of the state after it as fits, on screen; never past the end. The app sets it when the
/// selection or the size changes; ↑ ↓ PgUp PgDn Home End then scroll freely from there.
pub fn offset(app: &App, width: u16, height: u16) -> u16 {
    let rows = rows(app, width);
    let h = height as usize;
    let mut off = app.scroll[Pane::Step4.index()] as usize;
    if let Some(sel) = &rows.selected {
        let lo = sel.end.saturating_sub(h).min(sel.start);
        off = off.clamp(lo, sel.start);
    }
    off.min(rows.rows.len().saturating_sub(h)) as u16
}

/// The first row shown: the pane's scroll, never past the end.
pub fn first_shown(app: &App, rows: &Rows, height: u16) -> u16 {
    let off = app.scroll[Pane::Step4.index()] as usize;
    off.min(rows.rows.len().saturating_sub(height as usize)) as u16
}
