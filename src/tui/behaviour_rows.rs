//! The behaviour stage's row model: the suite's cases with their verdicts and evidence, and the
//! comparison with the reference (its verdict, agreement both ways, the alignment and each
//! witness), all for the one model their step-4 result was computed for, which the stage names.
//! What rows it has at a width (runs of text with a role, not a colour), which rows are the
//! selected entry, and the first row shown so that it stays in view. No drawing here.

use crate::behaviour::{Alignment, CaseStatus};
use crate::pipeline::behaviour_change::PreviousCheck;
use crate::pipeline::behaviour_check::{BehaviourSummary, CaseLine, ReferenceCheck, WitnessLine};
use crate::pipeline::PlanSummary;
pub use crate::tui::stage_state::Entry;
use crate::tui::stage_state::Stepping;
pub use crate::tui::step4_rows::{Role, Row};
use crate::tui::wrap::wrap;
use std::ops::Range;

/// What the stage's rows are made of: the current model's step-4 result (`None`: none is shown),
/// the selected entry, the stepping through it when one is open, and the entries marked for `f`.
#[derive(Clone, Copy, Debug)]
pub struct Stage<'a> {
    pub summary: Option<&'a PlanSummary>,
    pub sel: usize,
    pub stepping: Option<&'a Stepping>,
    pub marked: &'a [Entry],
}

/// The entries of `s` in the order the stage lists them: the cases, the witnesses of the
/// reference, then those of the change from the previous model.
pub fn entries(s: &PlanSummary) -> Vec<Entry> {
    let cases = s.behaviour.as_ref().map_or(0, |b| b.cases.len());
    let witnesses = s.reference.as_ref().map_or(0, |r| r.witnesses.len());
    let changes = s.previous.as_ref().map_or(0, |p| p.check.witnesses.len());
    (0..cases)
        .map(Entry::Case)
        .chain((0..witnesses).map(Entry::Witness))
        .chain((0..changes).map(Entry::Change))
        .collect()
}

/// The words for the two sides of a comparison: (this model, the other side).
type Names<'a> = (&'a str, &'a str);

/// "iteration 3 · 1a2b3c4d": the model a result was computed for.
pub fn model_tag(s: &PlanSummary) -> String {
    let fp = s
        .fingerprint
        .as_ref()
        .map_or("unknown model", |f| f.short());
    match s.model_at {
        Some(i) => format!("iteration {i} · {fp}"),
        None => format!("model {fp}"),
    }
}

/// "it 3 · 1a2b3c4d": the same, short, for the lines of a result.
fn short_tag(s: &PlanSummary) -> String {
    let fp = s.fingerprint.as_ref().map_or("?", |f| f.short());
    match s.model_at {
        Some(i) => format!("it {i} · {fp}"),
        None => fp.to_string(),
    }
}

/// The rows of the stage and the rows of the selected entry (`None` when nothing is selected).
pub use crate::tui::step4_rows::Rows;
use crate::tui::step4_rows::{line, spans};

fn verdict(ok: bool) -> Role {
    if ok {
        Role::VerdictOk
    } else {
        Role::VerdictBad
    }
}

/// The stage's title: which model its results are for.
pub fn title(s: Option<&PlanSummary>) -> String {
    match s {
        Some(s) => format!(" 5 Behaviour of {} ", model_tag(s)),
        None => " 5 Behaviour: the suite and the reference ".into(),
    }
}

/// What the stage says with no result to show: why (`step4` says it for step 4's pane), or that
/// the run has no suite and no reference.
pub fn placeholder(has_checks: bool, step4: &str) -> String {
    if has_checks {
        format!("{step4} (the suite and the reference run with step 4)")
    } else {
        format!(
            "{step4}. No behaviour checks in this run: t chooses a test suite (SUITE.ptest.json), \
             d a reference domain (DOMAIN.pddl [PROBLEM.pddl]), as --tests and --reference do"
        )
    }
}

/// `▶` on the selected entry, `✓` on a marked one.
fn marker((selected, marked): (bool, bool)) -> String {
    let s = if selected { '▶' } else { ' ' };
    let m = if marked { '✓' } else { ' ' };
    format!("{s}{m}")
}

/// A plan step's row under its entry: `▶` on the step the stepping shows.
fn step_row(k: usize, text: String, at: Option<usize>, role: Role) -> Row {
    if at == Some(k + 1) {
        line(format!("        ▶ {:>3} {text}", k + 1), Role::Selected)
    } else {
        line(format!("          {:>3} {text}", k + 1), role)
    }
}

fn case_rows(
    c: &CaseLine,
    (selected, marked): (bool, bool),
    at: Option<usize>,
    lines: &mut Vec<Row>,
) {
    let status = match c.status {
        CaseStatus::Pass => Role::VerdictOk,
        CaseStatus::Fail => Role::VerdictBad,
        CaseStatus::Unknown => Role::Unused,
    };
    let head = if selected { Role::Selected } else { Role::Text };
    lines.push(spans(vec![
        (Role::Plain, marker((selected, marked))),
        (status, format!("{:<8}", c.status.word())),
        (head, format!("{} (expects {})", c.label, c.expect)),
    ]));
    let e = &c.evidence;
    lines.push(line(format!("          {}", e.summary), Role::Muted));
    if !selected {
        return;
    }
    if let (Some(step), Some(action)) = (e.failing_step, &e.failing_action) {
        let mut row = vec![(Role::Muted, format!("          step {step} {action} fails"))];
        if let Some(l) = &e.failing_literal {
            row.push((Role::Muted, ": ".into()));
            row.push((Role::Selected, l.clone()));
            row.push((Role::Muted, " is false there".into()));
        }
        lines.push(spans(row));
    }
    // (The summary names the goals left false when there are a few.)
    if !e
        .goals_left_false
        .iter()
        .all(|g| e.summary.contains(g.as_str()))
    {
        lines.push(line(
            format!(
                "          goals left false: {}",
                e.goals_left_false.join(", ")
            ),
            Role::Muted,
        ));
    }
    if let Some(f) = &e.plan_file {
        lines.push(line(format!("          plan file: {f}"), Role::Muted));
    }
    if let Some(plan) = &e.plan {
        lines.push(line(
            format!("          plan found ({} steps):", plan.len()),
            Role::Muted,
        ));
        for (k, step) in plan.iter().enumerate() {
            lines.push(step_row(k, step.clone(), at, Role::Step));
        }
    }
    if let Some(why) = &e.stopped {
        lines.push(line(format!("          stopped: {why}"), Role::Muted));
    }
}

fn suite_rows(tag: &str, b: &BehaviourSummary, lines: &mut Vec<Row>) {
    lines.push(line(format!("suite {}", b.suite), Role::Heading));
    lines.push(spans(vec![
        (Role::Muted, format!("{tag}: ")),
        (verdict(b.all_pass()), b.verdict_line()),
    ]));
}

/// The alignment's names that differ between the sides, per kind, and the argument orders that
/// differ (`every name is the same` when nothing does).
fn alignment_text(a: &Alignment) -> String {
    let kinds = [
        ("types", &a.types),
        ("predicates", &a.predicates),
        ("actions", &a.actions),
        ("objects", &a.objects),
    ];
    let mut parts = Vec::new();
    for (kind, map) in kinds {
        let renamed: Vec<String> = map
            .iter()
            .filter(|(c, r)| r.as_deref() != Some(c.as_str()))
            .map(|(c, r)| format!("{c}→{}", r.as_deref().unwrap_or("(none)")))
            .collect();
        if !renamed.is_empty() {
            parts.push(format!("{kind} {}", renamed.join(" ")));
        }
    }
    let orders: Vec<String> = a
        .parameters
        .predicates
        .iter()
        .chain(&a.parameters.actions)
        .map(|(n, p)| {
            let p: Vec<String> = p.iter().map(ToString::to_string).collect();
            format!("{n}[{}]", p.join(" "))
        })
        .collect();
    if !orders.is_empty() {
        parts.push(format!("argument order {}", orders.join(" ")));
    }
    if parts.is_empty() {
        "every name is the same on both sides".into()
    } else {
        parts.join(" · ")
    }
}

fn witness_rows(
    k: usize,
    w: &WitnessLine,
    (selected, marked, at): (bool, bool, Option<usize>),
    names: Names,
    lines: &mut Vec<Row>,
) {
    let accepted_by = match w.accepted_by.as_str() {
        "candidate" => names.0,
        "reference" => names.1,
        other => other,
    };
    let head = if selected { Role::Selected } else { Role::Text };
    lines.push(spans(vec![
        (Role::Plain, marker((selected, marked))),
        (Role::VerdictBad, format!("witness {:<2} ", k + 1)),
        (
            head,
            format!(
                "{}, accepted by {accepted_by}, parts at step {}",
                w.kind, w.diverges_at
            ),
        ),
    ]));
    lines.push(line(format!("          {}", w.detail), Role::Muted));
    if !selected {
        return;
    }
    if let Some(l) = &w.literal {
        lines.push(spans(vec![
            (Role::Muted, "          literal: ".into()),
            (Role::Selected, l.clone()),
        ]));
    }
    for (i, step) in w.candidate_plan.iter().enumerate() {
        let theirs = w
            .reference_plan
            .get(i)
            .filter(|r| *r != step)
            .map(|r| format!("  ({}: {r})", names.1))
            .unwrap_or_default();
        let role = if i + 1 == w.diverges_at {
            Role::Unreachable
        } else {
            Role::Step
        };
        lines.push(step_row(i, format!("{step}{theirs}"), at, role));
    }
}

fn reference_rows(tag: &str, r: &ReferenceCheck, lines: &mut Vec<Row>) {
    let files = match &r.problem {
        Some(p) => format!("{} {p}", r.domain),
        None => r.domain.clone(),
    };
    lines.push(line(format!("reference {files}"), Role::Heading));
    lines.push(spans(vec![
        (Role::Muted, format!("{tag}: ")),
        (verdict(r.agrees()), r.verdict_line()),
    ]));
    if let Some((a, b)) = r.agreement {
        lines.push(line(
            format!(
                "  agreement: {a:.2} of the model's random walks run on the reference, \
                 {b:.2} of the reference's on the model"
            ),
            Role::Text,
        ));
    }
    if let Some(a) = &r.alignment {
        let mut text = alignment_text(a);
        if r.verdict == crate::behaviour::Verdict::CannotCompare && !text.contains('→') {
            text = "the names aligned so far are the same on both sides".into();
        }
        lines.push(line(
            format!("  alignment (model→reference): {text}"),
            Role::Muted,
        ));
    }
    if !r.message.is_empty() {
        let said = r.message.replace("with --align", "with g (or --align)");
        lines.push(line(format!("  {said}"), Role::Muted));
    }
    if r.verdict == crate::behaviour::Verdict::CannotCompare && r.alignment.is_some() {
        lines.push(line(
            "  g opens the alignment editor: give the names left unaligned their counterparts"
                .into(),
            Role::Text,
        ));
    }
}

/// What this model changes in behaviour from the previous accepted one: the comparison's verdict
/// and agreement, the earlier model named by its iteration and fingerprint.
fn change_rows(tag: &str, p: &PreviousCheck, lines: &mut Vec<Row>) {
    let r = &p.check;
    let then = format!("iteration {} · {}", p.at, p.fingerprint.short());
    lines.push(line(
        format!("what this correction changes: against {then}, the previous accepted model"),
        Role::Heading,
    ));
    let words = r.verdict_line();
    let words = words.strip_prefix("reference: ").unwrap_or(&words);
    lines.push(spans(vec![
        (Role::Muted, format!("{tag} against it {}: ", p.at)),
        (verdict(r.agrees()), words.to_string()),
    ]));
    if let Some((a, b)) = r.agreement {
        lines.push(line(
            format!(
                "  agreement: {a:.2} of this model's random walks run on iteration {at}, \
                 {b:.2} of iteration {at}'s on this model",
                at = p.at
            ),
            Role::Text,
        ));
    }
    if r.witnesses.is_empty() && !r.message.is_empty() {
        lines.push(line(format!("  {}", r.message), Role::Muted));
    }
}

/// Where entry `e` of `s` parts: the 1-based step and the literal (a case: its failing step).
fn parting(s: &PlanSummary, e: Entry) -> (Option<usize>, Option<String>) {
    match e {
        Entry::Case(i) => s
            .behaviour
            .as_ref()
            .and_then(|b| b.cases.get(i))
            .map_or((None, None), |c| {
                (c.evidence.failing_step, c.evidence.failing_literal.clone())
            }),
        Entry::Witness(i) => s
            .reference
            .as_ref()
            .and_then(|r| r.witnesses.get(i))
            .map_or((None, None), |w| (Some(w.diverges_at), w.literal.clone())),
        Entry::Change(i) => s
            .previous
            .as_ref()
            .and_then(|p| p.check.witnesses.get(i))
            .map_or((None, None), |w| (Some(w.diverges_at), w.literal.clone())),
    }
}

/// What the other column of entry `e`'s stepping is.
fn other_side(s: &PlanSummary, e: Entry) -> String {
    match (e, &s.previous) {
        (Entry::Change(_), Some(p)) => format!("iteration {}", p.at),
        _ => "reference (in the model's names)".into(),
    }
}

/// What writes an entry's rows, told whether it is (selected, marked).
type EntryRows<'a> = dyn Fn((bool, bool), &mut Vec<Row>) + 'a;

/// The stage's text, one entry per logical line, and the lines of the selected entry.
fn content(st: &Stage, width: u16) -> Option<(Vec<Row>, Option<Range<usize>>)> {
    let s = st.summary?;
    let mut lines = vec![line(
        format!(
            "every result here is for {} (the current model)",
            model_tag(s)
        ),
        Role::Muted,
    )];
    let tag = short_tag(s);
    let list = entries(s);
    let sel = list.get(st.sel.min(list.len().saturating_sub(1))).copied();
    let mut selected = None;
    let at = st.stepping.map(|x| x.step);
    let mut entry = |lines: &mut Vec<Row>, e: Entry, f: &EntryRows| {
        let start = lines.len();
        let is = sel == Some(e);
        f((is, st.marked.contains(&e)), lines);
        if is {
            // While stepping, the state is what is kept in view.
            let mut start = start;
            if let Some(x) = st.stepping {
                start = lines.len();
                let other = other_side(s, e);
                crate::tui::stage_steps::rows(x, parting(s, e), &other, width, lines);
            }
            selected = Some(start..lines.len());
        }
    };
    if let Some(b) = &s.behaviour {
        suite_rows(&tag, b, &mut lines);
        if let Some(e) = &b.error {
            lines.push(line(format!("  {e}"), Role::Muted));
        }
        for (i, c) in b.cases.iter().enumerate() {
            entry(&mut lines, Entry::Case(i), &|(is, m), l| {
                case_rows(c, (is, m), at.filter(|_| is), l)
            });
        }
    }
    if let Some(r) = &s.reference {
        reference_rows(&tag, r, &mut lines);
        for (i, w) in r.witnesses.iter().enumerate() {
            entry(&mut lines, Entry::Witness(i), &|(is, m), l| {
                witness_rows(
                    i,
                    w,
                    (is, m, at.filter(|_| is)),
                    ("candidate", "reference"),
                    l,
                )
            });
        }
    }
    if let Some(p) = &s.previous {
        change_rows(&tag, p, &mut lines);
        let then = format!("iteration {}", p.at);
        for (i, w) in p.check.witnesses.iter().enumerate() {
            entry(&mut lines, Entry::Change(i), &|(is, m), l| {
                witness_rows(i, w, (is, m, at.filter(|_| is)), ("this model", &then), l)
            });
        }
    }
    if s.behaviour.is_none() && s.reference.is_none() {
        lines.push(line(
            "no suite or reference ran with this step 4: t chooses a test suite, d a reference \
             domain (docs/tui.md)"
                .into(),
            Role::Muted,
        ));
    } else if !list.is_empty() {
        lines.push(line(
            "↑ ↓ choose · ← → step through its plan, both sides side by side · Space marks a \
             failing one · f sends the marked (or the chosen) to the LLM as feedback · t suite · \
             d reference · g alignment"
                .into(),
            Role::Muted,
        ));
    }
    Some((lines, selected))
}

/// One line as rows of at most `width` columns, its continuation rows indented as the line is
/// (so a case's evidence stays under the case).
fn hang(line: Row, width: u16) -> Vec<Row> {
    let text = line.text();
    let indent = text
        .chars()
        .take_while(|c| *c == ' ')
        .count()
        .min(width as usize / 3);
    let (rows, _) = wrap(vec![line.clone()], width);
    if rows.len() <= 1 || indent == 0 {
        return rows;
    }
    let (mut rows, _) = wrap(vec![line], width - indent as u16);
    for r in rows.iter_mut().skip(1) {
        r.spans.insert(0, (Role::Plain, " ".repeat(indent)));
    }
    rows
}

/// The stage's rows wrapped to `width` columns, and the rows of the selected entry.
pub fn rows(st: &Stage, width: u16) -> Rows {
    let Some((lines, selected)) = content(st, width) else {
        return Rows::default();
    };
    let mut rows = Vec::new();
    let mut first_row = Vec::with_capacity(lines.len());
    for l in lines {
        first_row.push(rows.len());
        rows.extend(hang(l, width.max(1)));
    }
    let row_of = |line: usize| first_row.get(line).copied().unwrap_or(rows.len());
    let selected = selected.map(|r| row_of(r.start)..row_of(r.end));
    Rows { rows, selected }
}

/// The scroll that keeps the selected entry (and as much of its evidence as fits) in a stage of
/// `width` x `height` inner cells, moved as little as needed from `scroll`; never past the end.
pub fn offset(st: &Stage, scroll: u16, width: u16, height: u16) -> u16 {
    crate::tui::step4_rows::follow(&rows(st, width), scroll, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_alignment_line_says_an_argument_order_that_differs() {
        let mut a = Alignment::default();
        a.predicates.insert("carry".into(), Some("carry".into()));
        assert_eq!(alignment_text(&a), "every name is the same on both sides");
        a.parameters.predicates.insert("carry".into(), vec![1, 0]);
        a.parameters.actions.insert("pick".into(), vec![0, 2, 1]);
        assert_eq!(alignment_text(&a), "argument order carry[1 0] pick[0 2 1]");
    }
}
