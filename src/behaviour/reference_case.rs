//! An `expect: reference` case: the case's model compared with its reference (as `compare`
//! does) within the case's time. No difference found passes; a difference fails with its first
//! witness; names that cannot be aligned fail, naming them (the model's vocabulary is what the
//! case is about); a limit, or a model the comparison cannot take, is unknown.

use super::compare::{compare, Comparison, Options, Verdict};
use super::evidence::{sentence, unknown, CaseStatus, Evidence};
use super::suite::SuiteCase;
use crate::plan::Limits;
use std::time::Duration;

/// The time a comparison gets when the limits set none.
const UNBOUNDED: Duration = Duration::from_secs(30);

/// What was explored, in words: `breadth-first 120 pair(s) of states to depth 8, 200 random
/// walks on each side (agreement 1.00 / 1.00)`.
fn explored(c: &Comparison) -> String {
    let b = &c.explored.breadth_first;
    let walks = c.explored.walks.map_or(0, |w| w.walks);
    let mut s = format!(
        "breadth-first {} pair(s) of states {}, {walks} random walks on each side",
        b.states,
        if b.exhausted {
            format!("(all there are, none deeper than {} step(s))", b.depth)
        } else {
            format!("to depth {}", b.depth)
        }
    );
    if let Some(a) = &c.agreement {
        s.push_str(&format!(
            " (agreement {:.2} / {:.2})",
            a.candidate_in_reference, a.reference_in_candidate
        ));
    }
    s
}

/// Runs an `expect: reference` case under `limits`.
pub(super) fn compared(case: &SuiteCase, limits: &Limits) -> (CaseStatus, Evidence) {
    let r = case
        .reference
        .as_ref()
        .expect("the suite reader requires a reference");
    let timeout = limits.timeout.unwrap_or(UNBOUNDED);
    let c = compare(
        &case.task.model,
        &r.model,
        r.own_problem,
        &r.alignment,
        &Options::standard(timeout),
    );
    match c.verdict {
        Verdict::NoDifferenceFound => (
            CaseStatus::Pass,
            Evidence {
                summary: format!(
                    "No difference from the reference {} found: {}.",
                    r.from,
                    explored(&c)
                ),
                ..Evidence::default()
            },
        ),
        Verdict::Differs => {
            let w = &c.witnesses[0];
            let more = match c.witnesses.len() {
                1 => String::new(),
                n => format!(" ({n} witnesses; the first is given)"),
            };
            (
                CaseStatus::Fail,
                Evidence {
                    summary: format!(
                        "The model differs from the reference {}{more}: {}",
                        r.from,
                        sentence(&w.detail)
                    ),
                    plan: Some(w.candidate_plan.clone()),
                    witness: Some(w.into()),
                    ..Evidence::default()
                },
            )
        }
        Verdict::CannotCompare if !c.unaligned.is_empty() => {
            let names: Vec<String> = c
                .unaligned
                .iter()
                .map(|u| format!("{} {} ({}): {}", u.kind, u.name, u.side.word(), u.why))
                .collect();
            (
                CaseStatus::Fail,
                Evidence {
                    summary: format!(
                        "The model's names cannot be aligned with the reference {}: {}.",
                        r.from,
                        names.join("; ")
                    ),
                    unaligned: names,
                    ..Evidence::default()
                },
            )
        }
        Verdict::CannotCompare => unknown(format!(
            "the comparison with the reference cannot be made: {}",
            c.reason.as_deref().unwrap_or("no reason given")
        )),
        Verdict::Unknown => unknown(
            c.explored
                .stopped
                .clone()
                .unwrap_or_else(|| "a limit cut the comparison short".into()),
        ),
    }
}
