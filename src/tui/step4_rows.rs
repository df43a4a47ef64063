//! The step-4 pane's row model: what rows it has at a width (each run of text with a role, not a
//! colour), which rows are the selected plan step with the state after it, and the first row shown
//! so that step stays in view. It reads the data it is given ([`Step4`], the run state), not the
//! app. The view draws these rows; the app scrolls by them. No drawing here.

use crate::model::Model;
use crate::pipeline::{PlanSummary, RunState};
use crate::tui::app::PlanTrace;
use crate::tui::wrap::{wrap, StyledLine};
use std::ops::Range;
use std::time::Duration;

/// What the pane's rows are made of: the current model's step-4 result (`None`: none is shown), the
/// model it is for, the plan's states and the selected step (0: the initial state).
#[derive(Clone, Copy, Debug)]
pub struct Step4<'a> {
    pub summary: Option<&'a PlanSummary>,
    pub model: Option<&'a Model>,
    pub trace: &'a PlanTrace,
    pub plan_step: usize,
}

impl Step4<'_> {
    fn trace(&self) -> Option<&crate::plan::Trace> {
        match self.trace {
            PlanTrace::Ready(t) => Some(t),
            _ => None,
        }
    }
}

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

/// A row of one run of `text` in `role`.
pub(crate) fn line(text: String, role: Role) -> Row {
    StyledLine::styled(text, role, Role::Plain)
}

/// A row of these runs.
pub(crate) fn spans(spans: Vec<(Role, String)>) -> Row {
    StyledLine {
        style: Role::Plain,
        spans,
    }
}

/// The pane's text, one entry per logical line, and which lines are the selected plan step with the
/// state after it. `None` as a whole before step 4 ran.
fn content(pane: &Step4) -> Option<(Vec<Row>, Option<Range<usize>>)> {
    let s = pane.summary?;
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
        } else if !s.unreachable_goals.is_empty() {
            // Its message names the goal, which is said once below with why.
            format!("{}: no plan, in {:.3} s", s.planner, s.seconds)
        } else if s.verdict_text.ends_with(s.message.as_str()) {
            format!("{} ran {:.3} s", s.planner, s.seconds)
        } else {
            format!("{}: {} in {:.3} s{rate}", s.planner, s.message, s.seconds)
        },
        Role::Muted,
    ));
    findings(pane, s, &mut lines);
    behaviour(s, &mut lines);
    if let Some(i) = s.improvement.as_ref().filter(|_| !s.plan.is_empty()) {
        lines.push(line(improvement_text(i), Role::Muted));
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
        let sel = pane.trace().is_some() && pane.plan_step == 0;
        let first = lines.len();
        lines.push(line(
            format!("{}  0 (initial state)", if sel { "▶" } else { " " }),
            if sel { Role::Selected } else { Role::Muted },
        ));
        if sel {
            state_rows(pane, 0, &mut lines);
            selected = Some(first..lines.len());
        }
        for (i, step) in s.plan.iter().enumerate() {
            let sel = pane.plan_step == i + 1;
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
            state_rows(pane, i + 1, &mut lines);
            selected = Some(first..lines.len());
        }
    }
    Some((lines, selected))
}

/// Which iteration of the improvement gave the plan kept, against the first plan, and how the
/// improvement ended.
fn improvement_text(i: &crate::plan::Improvement) -> String {
    let kept = i.plans.get(i.chosen);
    let first = i.plans.first();
    let which = match kept.and_then(|p| p.weight) {
        Some(w) => format!("plan {} of {} (weight {w})", i.chosen, i.plans.len()),
        None => "the first plan".to_string(),
    };
    let from = match (first, kept) {
        (Some(f), Some(k)) if i.chosen > 0 => format!(
            ", from {} and cost {} at first to cost {} at {:.2} s",
            crate::plan::steps(f.length),
            f.cost.value,
            k.cost.value,
            k.seconds
        ),
        _ => String::new(),
    };
    format!("improved: {which} is kept{from}; {}", i.ended_message)
}

/// What step 4 found, each said once with what to do: the goal's verdict (a plan proves it reachable
/// and says so above), each unreachable goal with its chain to the root, the root's reason and
/// suggestion; the actions that can never be applied (those on a goal's chain by name, the others
/// with their own chain); the actions this plan leaves unused though they are reachable; the
/// conditional effects that never fire; and where `Enter` goes.
fn findings(pane: &Step4, s: &PlanSummary, lines: &mut Vec<Row>) {
    use crate::pipeline::step4_findings::{action_chain, goal_chain, Chain, Step4Findings};
    if s.goal_reachable != Some(true) && s.unreachable_goals.is_empty() {
        lines.push(line(
            format!("goal: {}", crate::pipeline::outputs::goal_phrase(s)),
            if s.goal_reachable == Some(false) {
                Role::Unreachable
            } else {
                Role::Muted
            },
        ));
    }
    let root = |c: &Chain, lines: &mut Vec<Row>| {
        if c.links.len() > 1 {
            lines.push(line(format!("  ← {}", c.text()), Role::Muted));
        }
        if !c.why.is_empty() {
            let label = if c.links.len() > 1 { "root" } else { "why" };
            lines.push(line(format!("  {label}: {}", c.why), Role::Muted));
        }
        if !c.suggestion.is_empty() {
            lines.push(spans(vec![
                (Role::Heading, "  to do: ".into()),
                (Role::Text, c.suggestion.clone()),
            ]));
        }
    };
    let mut on_chains: Vec<String> = Vec::new();
    for g in &s.unreachable_goals {
        lines.push(line(format!("unreachable goal: {g}"), Role::Unreachable));
        if let Some(c) = pane.model.and_then(|m| goal_chain(m, s, g)) {
            root(&c, lines);
            on_chains.extend(c.links.iter().cloned());
        }
    }
    let f = Step4Findings::of(s);
    let (chained, own): (Vec<_>, Vec<_>) = f
        .unreachable
        .iter()
        .partition(|u| on_chains.contains(&u.action));
    if !chained.is_empty() {
        let names: Vec<&str> = chained.iter().map(|u| u.action.as_str()).collect();
        lines.push(line(
            format!(
                "never applicable (on the chain above): {}",
                names.join(", ")
            ),
            Role::Unreachable,
        ));
    }
    for u in own {
        lines.push(line(
            format!("never applicable: {}", u.action),
            Role::Unreachable,
        ));
        match pane.model.and_then(|m| action_chain(m, s, &u.action)) {
            Some(c) => root(&c, lines),
            None => root(
                &Chain {
                    why: u.reason.clone(),
                    suggestion: u.suggestion.clone(),
                    ..Chain::default()
                },
                lines,
            ),
        }
    }
    if !f.reachable_unused.is_empty() {
        lines.push(line(
            format!(
                "reachable, not needed by this plan: {}",
                f.reachable_unused.join(", ")
            ),
            Role::Unused,
        ));
    }
    for d in &f.dead_effects {
        lines.push(line(
            "conditional effect that never fires:".into(),
            Role::Unused,
        ));
        lines.push(line(format!("  {}", d.finding), Role::Muted));
        lines.push(spans(vec![
            (Role::Heading, "  to do: ".into()),
            (Role::Text, d.suggestion.clone()),
        ]));
    }
    let jumps =
        !s.unreachable_goals.is_empty() || !f.unreachable.is_empty() || !f.dead_effects.is_empty();
    if jumps {
        lines.push(line(
            "Enter shows the first root in the model · 3 lists each finding".into(),
            Role::Muted,
        ));
    }
}

/// The behaviour suite's verdicts (`--tests`) and the comparison with the reference
/// (`--reference`) on this model: a line each, then what failed or differs.
fn behaviour(s: &PlanSummary, lines: &mut Vec<Row>) {
    use crate::behaviour::CaseStatus;
    if let Some(b) = &s.behaviour {
        let role = if b.all_pass() {
            Role::VerdictOk
        } else {
            Role::VerdictBad
        };
        lines.push(line(b.verdict_line(), role));
        for c in b.cases.iter().filter(|c| c.status != CaseStatus::Pass) {
            lines.push(line(
                format!("  {} {}: {}", c.status.word(), c.label, c.evidence.summary),
                Role::Muted,
            ));
        }
    }
    if let Some(r) = &s.reference {
        let role = if r.agrees() {
            Role::VerdictOk
        } else {
            Role::VerdictBad
        };
        lines.push(line(r.verdict_line(), role));
        for w in &r.witnesses {
            lines.push(line(
                format!(
                    "  {} (accepted by {}, parts at step {}): {}",
                    w.kind, w.accepted_by, w.diverges_at, w.detail
                ),
                Role::Muted,
            ));
        }
        if r.witnesses.is_empty() && !r.agrees() {
            // In the TUI the alignment is given with `g` in the behaviour stage.
            let said = r
                .message
                .replace("with --align", "with g in 5 (or --align)");
            lines.push(line(format!("  {said}"), Role::Muted));
        }
    }
    if s.behaviour.is_some() || s.reference.is_some() {
        lines.push(line(
            "5 shows the behaviour stage: each case and witness, stepped through".into(),
            Role::Muted,
        ));
    }
}

/// The rows under the selected state `i` (0: the initial state): what step `i` changed, the
/// state's atoms that actions change, the derived atoms holding (for a model with derived
/// predicates), and last the atoms of predicates no action changes.
fn state_rows(pane: &Step4, i: usize, lines: &mut Vec<Row>) {
    let trace = pane.trace().filter(|tr| i < tr.len());
    let Some(tr) = trace else {
        let asked = matches!(pane.trace, PlanTrace::Asked(_));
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
    let changed = pane
        .model
        .map(|m| m.changed_predicates())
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

/// What the pane says when the current model has no step-4 result: it runs (for `elapsed`), the
/// last result is for another model (never shown beside this one), the iteration `viewing` is not
/// the current model, or step 4 has not run.
pub fn placeholder(run: &RunState, viewing: Option<usize>, elapsed: Duration) -> (String, Role) {
    if let Some(r) = &run.step4_running {
        let secs = elapsed.as_secs();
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
    if let Some(i) = viewing {
        // After a roll back the current model can be before the viewed iteration: the key that
        // steps toward it depends on the side it is on; `L` goes back from anywhere.
        let (of, toward) = match &run.current {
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
    if let Some(why) = run.step4_staleness() {
        let next = match run.current.as_ref().map(|c| c.errors()) {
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

/// What the pane says while step 4 improves its plan (`None` when it does not run, or has found no
/// plan yet): how long it has run, the best plan so far and which iteration gave it, that the
/// cancel key keeps it, and every plan found, the latest first.
pub fn improving(
    run: &RunState,
    plans: &[crate::plan::ImprovedPlan],
    elapsed: Duration,
) -> Option<Vec<Row>> {
    let r = run.step4_running.as_ref()?;
    let best = plans.last()?;
    let secs = elapsed.as_secs();
    let which = |p: &crate::plan::ImprovedPlan| match p.weight {
        Some(w) => format!("plan {} (weight {w})", p.iteration),
        None => format!("plan {} (first)", p.iteration),
    };
    let mut rows = vec![
        line(
            format!(
                "improving with {} for {:02}:{:02} (limit {:.0} s)",
                r.planner,
                secs / 60,
                secs % 60,
                r.timeout_seconds
            ),
            Role::Text,
        ),
        spans(vec![
            (Role::Muted, "best so far: ".into()),
            (
                Role::VerdictOk,
                format!(
                    "{}, {}, cost {}",
                    which(best),
                    crate::plan::steps(best.length),
                    best.cost
                ),
            ),
        ]),
        line(
            "Esc stops improving and keeps this plan (its analysis follows)".into(),
            Role::Muted,
        ),
    ];
    for p in plans.iter().rev() {
        rows.push(line(
            format!(
                "  {}: {}, cost {} at {:.2} s",
                which(p),
                crate::plan::steps(p.length),
                p.cost.value,
                p.seconds
            ),
            Role::Step,
        ));
    }
    Some(rows)
}

/// The pane's title: which model the result is for, or that a planner runs.
pub fn title(run: &RunState, summary: Option<&PlanSummary>) -> String {
    if run.step4_running.is_some() {
        return " 4 Step 4 — planning… ".into();
    }
    match summary.and_then(|s| s.model_at) {
        Some(i) => format!(" 4 Step 4 on iteration {i} "),
        None => " 4 Step 4: plan and reachability ".into(),
    }
}

/// The pane's rows wrapped to `width` columns, and the rows of the selected step with its state.
pub fn rows(pane: &Step4, width: u16) -> Rows {
    let Some((lines, selected)) = content(pane) else {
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
/// `scroll` of this pane moved as little as needed to keep the selected plan step, and as much of
/// the state after it as fits, on screen; never past the end. The app sets it when the selection or
/// the size changes; ↑ ↓ PgUp PgDn Home End then scroll freely from there.
pub fn offset(pane: &Step4, scroll: u16, width: u16, height: u16) -> u16 {
    follow(&rows(pane, width), scroll, height)
}

/// The scroll from `scroll` that keeps `rows`' selected range (as much of it as fits, its start
/// first) in `height` rows, moved as little as needed; never past the end.
pub(crate) fn follow(rows: &Rows, scroll: u16, height: u16) -> u16 {
    let h = height as usize;
    let mut off = scroll as usize;
    if let Some(sel) = &rows.selected {
        let lo = sel.end.saturating_sub(h).min(sel.start);
        off = off.clamp(lo, sel.start);
    }
    off.min(rows.rows.len().saturating_sub(h)) as u16
}

/// The first row shown: the pane's `scroll`, never past the end.
pub fn first_shown(scroll: u16, rows: &Rows, height: u16) -> u16 {
    first_shown_of(scroll, rows.rows.len(), height)
}

/// The first row shown of `n` rows in `height`: `scroll`, never past the end.
pub fn first_shown_of(scroll: u16, n: usize, height: u16) -> u16 {
    (scroll as usize).min(n.saturating_sub(height as usize)) as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_selected_step_says_while_its_state_is_being_replayed() {
        let summary = PlanSummary {
            plan: vec!["(pick b1 ra g1)".into(), "(move ra rb)".into()],
            verdict_text: "solved".into(),
            ..PlanSummary::default()
        };
        let text = |trace: &PlanTrace| -> Vec<String> {
            let pane = Step4 {
                summary: Some(&summary),
                model: None,
                trace,
                plan_step: 1,
            };
            let r = rows(&pane, 200);
            let sel = r.selected.clone().expect("step 1 is selected");
            r.rows[sel].iter().map(|row| row.text()).collect()
        };
        assert_eq!(
            text(&PlanTrace::Asked(1)),
            [
                "▶  1 (pick b1 ra g1)",
                "  state after step 1: (replaying the plan…)"
            ]
        );
        assert_eq!(
            text(&PlanTrace::NotAsked)[1],
            "  state after step 1: (the plan does not replay on this model)"
        );
    }

    #[test]
    fn behaviour_and_the_reference_are_said_with_what_fails() {
        use crate::pipeline::behaviour_check::{
            BehaviourSummary, CaseLine, ReferenceCheck, WitnessLine,
        };
        let case = |label: &str, status| CaseLine {
            label: label.into(),
            status,
            expect: "invalid".into(),
            evidence: crate::behaviour::Evidence {
                summary: "All 1 step applies.".into(),
                ..Default::default()
            },
        };
        let summary = PlanSummary {
            verdict_text: "solved".into(),
            behaviour: Some(Box::new(BehaviourSummary {
                suite: "/s.ptest.json".into(),
                error: None,
                cases: vec![
                    case("delivered", crate::behaviour::CaseStatus::Pass),
                    case("no drop first", crate::behaviour::CaseStatus::Fail),
                ],
                passed: 1,
                failed: 1,
                unknown: 0,
            })),
            reference: Some(Box::new(ReferenceCheck {
                domain: "/ref.pddl".into(),
                verdict: crate::behaviour::Verdict::Differs,
                agreement: Some((0.5, 1.0)),
                witnesses: vec![WitnessLine {
                    kind: "step".into(),
                    candidate_plan: vec!["(drop b1 ra g1)".into()],
                    reference_plan: vec!["(drop b1 ra g1)".into()],
                    accepted_by: "candidate".into(),
                    diverges_at: 1,
                    literal: None,
                    detail: "the reference refuses step 1".into(),
                }],
                ..ReferenceCheck::default()
            })),
            ..PlanSummary::default()
        };
        let pane = Step4 {
            summary: Some(&summary),
            model: None,
            trace: &PlanTrace::NotAsked,
            plan_step: 0,
        };
        let text: Vec<String> = rows(&pane, 200).rows.iter().map(|r| r.text()).collect();
        let at = |want: &str| {
            text.iter()
                .position(|t| t == want)
                .unwrap_or_else(|| panic!("{want}: {text:?}"))
        };
        let b = at("behaviour: 1 of 2 cases pass, 1 fails");
        assert_eq!(text[b + 1], "  fail no drop first: All 1 step applies.");
        let r = at("reference: differs (1 witness; agreement 0.50 / 1.00)");
        assert_eq!(
            text[r + 1],
            "  step (accepted by candidate, parts at step 1): the reference refuses step 1"
        );
        assert!(
            !text.iter().any(|t| t.contains("delivered")),
            "passing cases are not listed"
        );
    }
}
