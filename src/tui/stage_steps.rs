//! The rows of a witness (or a case's plan) stepped through in the behaviour stage: the step shown,
//! whether it applies on each side, and the state after it with the model's atoms beside the
//! reference's (in the model's names), those on one side only marked and the literal where the
//! sides part highlighted. Rows only; the states were computed off the UI thread.

use crate::behaviour::stepping::{Column, SideBySide};
use crate::tui::stage_state::{StageTrace, Stepping};
use crate::tui::step4_rows::{line, Role, Row};
use crate::tui::wrap::StyledLine;

const INDENT: &str = "          ";

/// `text` cut to `w` columns (with `…`) and padded to `w`.
fn cell(text: &str, w: usize) -> String {
    let n = text.chars().count();
    if n > w {
        let mut s: String = text.chars().take(w.saturating_sub(1)).collect();
        s.push('…');
        s
    } else {
        format!("{text}{}", " ".repeat(w - n))
    }
}

/// What step `i` did on one side: it applied, it is the one that does not (and why), or the side
/// stopped before it.
fn status(c: &Column, i: usize) -> (String, bool) {
    match &c.failure {
        Some((f, lit)) if *f == i => (
            match lit {
                Some(l) => format!("does not apply: {l} is false"),
                None => "does not apply".to_string(),
            },
            false,
        ),
        Some((f, _)) if *f < i => (format!("stopped at step {f}"), false),
        _ if i == 0 => ("initial state".into(), true),
        _ if i == c.steps.len() && c.goal_holds => ("applies; the goal holds".into(), true),
        _ if i == c.steps.len() => ("applies; the goal does not hold".into(), true),
        _ => ("applies".into(), true),
    }
}

/// The rows of `st` under its entry, `width` columns wide; `parting` is the entry's step and
/// literal where the sides part (a case: its failing step and literal), `other` what the second
/// column is.
pub fn rows(
    st: &Stepping,
    parting: (Option<usize>, Option<String>),
    other: &str,
    width: u16,
    lines: &mut Vec<Row>,
) {
    let s: &SideBySide = match &st.states {
        StageTrace::Asked(_) => {
            lines.push(line(format!("{INDENT}(replaying the steps…)"), Role::Muted));
            return;
        }
        StageTrace::Failed(why) => {
            lines.push(line(
                format!("{INDENT}the states cannot be shown: {why}"),
                Role::Muted,
            ));
            return;
        }
        StageTrace::Ready(s) => s,
    };
    let i = st.step;
    let (at, literal) = parting;
    let step = match i.checked_sub(1).and_then(|k| s.candidate.steps.get(k)) {
        Some(text) => format!("step {i} of {}: {text}", s.len()),
        None => format!("the initial state (step 0 of {})", s.len()),
    };
    let here = at == Some(i);
    lines.push(StyledLine {
        style: Role::Plain,
        spans: vec![
            (Role::Heading, format!("{INDENT}{step}")),
            (
                Role::Muted,
                if here {
                    "  ← the sides part here"
                } else {
                    ""
                }
                .into(),
            ),
        ],
    });
    let (cs, cok) = status(&s.candidate, i);
    let bad = |ok: bool| if ok { Role::Text } else { Role::VerdictBad };
    let said = |who: &str, text: String, ok: bool| StyledLine {
        style: Role::Plain,
        spans: vec![(Role::Muted, format!("{INDENT}{who}: ")), (bad(ok), text)],
    };
    lines.push(said("model", cs, cok));
    if let Some(r) = &s.reference {
        let (rs, rok) = status(r, i);
        lines.push(said(other.split(" (").next().unwrap_or(other), rs, rok));
    }
    let (atoms, fixed) = s.rows(i);
    let w = (width as usize).saturating_sub(INDENT.len());
    match &s.reference {
        Some(_) => {
            let cw = w.saturating_sub(3) / 2;
            lines.push(line(
                format!("{INDENT}{}   {}", cell("model", cw), cell(other, cw)),
                Role::Heading,
            ));
            for a in &atoms {
                let role = |holds: bool, other: bool| match () {
                    _ if literal.as_deref() == Some(a.atom.as_str()) => Role::Selected,
                    _ if holds && !other => Role::Added,
                    _ => Role::Text,
                };
                let text = |holds: bool| cell(if holds { &a.atom } else { "" }, cw);
                lines.push(StyledLine {
                    style: Role::Plain,
                    spans: vec![
                        (Role::Plain, INDENT.into()),
                        (role(a.candidate, a.reference), text(a.candidate)),
                        (Role::Muted, " │ ".into()),
                        (role(a.reference, a.candidate), text(a.reference)),
                    ],
                });
            }
        }
        None => {
            for a in &atoms {
                let role = if literal.as_deref() == Some(a.atom.as_str()) {
                    Role::Selected
                } else {
                    Role::Text
                };
                lines.push(line(format!("{INDENT}{}", cell(&a.atom, w)), role));
            }
        }
    }
    if atoms.is_empty() {
        lines.push(line(format!("{INDENT}(no atom holds)"), Role::Muted));
    }
    if fixed > 0 {
        lines.push(line(
            format!(
                "{INDENT}+ {fixed} atom(s) no action changes{}",
                if s.reference.is_some() {
                    ", on both sides"
                } else {
                    ""
                }
            ),
            Role::Muted,
        ));
    }
    if here {
        if let Some(l) = &literal {
            lines.push(StyledLine {
                style: Role::Plain,
                spans: vec![
                    (Role::Muted, format!("{INDENT}where they part: ")),
                    (Role::Selected, l.clone()),
                ],
            });
        }
    }
    lines.push(line(
        format!("{INDENT}← → step · Esc back to the list"),
        Role::Muted,
    ));
}
