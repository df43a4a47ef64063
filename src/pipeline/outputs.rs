//! The one writer of a run's files, shared by `run` (into the session directory) and the TUI's export:
//! `model.json`, `domain.pddl` and `problem.pddl` (a model without errors), `plan.txt` (only a plan
//! computed for exactly this model), `report.json` (Table II) and `report.md` (the final check).
//! Everything is derived from the run state, so nothing written pairs a verdict with another model.

use super::metrics::RunReport;
use super::state::RunState;
use super::step4_findings::{Step4Findings, SCOPE};
use crate::diagnostic::Severity;
use crate::plan::PlanCost;

/// Why the current model has no plan to write, in words for `report.md` and the final check
/// (`None`: step 4 solved exactly this model).
pub fn plan_missing(state: &RunState) -> Option<String> {
    let cur = state.current.as_ref()?;
    if cur.errors() > 0 {
        return Some(format!(
            "the model has {} error(s); step 4 needs a consistent model",
            cur.errors()
        ));
    }
    if let Some(why) = state.step4_staleness() {
        return Some(format!("{why} — run step 4 again (p) on this model"));
    }
    match state.plan_for_current() {
        None => Some("step 4 has not run on this model (press p)".into()),
        Some(p) if p.status != crate::plan::Status::Solved => {
            Some(format!("step 4 found no plan: {}", p.message))
        }
        Some(_) => None,
    }
}

/// Items a human should look at before the domain is deployed: remaining errors, warnings, and the
/// step-4 findings of the current model (or why there are none).
pub fn findings(state: &RunState) -> Vec<String> {
    let mut out = Vec::new();
    let Some(cur) = &state.current else {
        return out;
    };
    let errors = cur.errors();
    if errors > 0 {
        out.push(format!(
            "{errors} error(s) remain: the PDDL is not exported until they are fixed"
        ));
    }
    for d in cur
        .diagnostics
        .iter()
        .filter(|d| d.severity != Severity::Error)
    {
        out.push(format!(
            "{} [{}] {}: {}",
            d.severity, d.code, d.path, d.message
        ));
    }
    match state.plan_for_current() {
        None if errors == 0 => out.push(plan_missing(state).unwrap_or_default()),
        None => {}
        Some(s) => {
            let before = out.len();
            match s.goal_reachable {
                Some(true) => {}
                Some(false) => out.push(format!("the goal is unreachable: {}", s.message)),
                None => out.push(format!(
                    "no verdict on the goal ({}: {}): neither a plan nor a proof that none exists",
                    s.status, s.message
                )),
            }
            for g in &s.unreachable_goals {
                out.push(format!("unreachable goal: {g}"));
            }
            out.extend(Step4Findings::of(s).lines());
            if out.len() > before {
                out.push(SCOPE.to_string());
            }
            behaviour_findings(s, &mut out);
        }
    }
    out
}

/// What the behaviour suite and the reference comparison leave for a human: each case that failed
/// or is unknown, a suite that could not be run, a reference verdict other than no difference.
fn behaviour_findings(s: &super::event::PlanSummary, out: &mut Vec<String>) {
    use crate::behaviour::CaseStatus;
    if let Some(b) = &s.behaviour {
        if let Some(e) = &b.error {
            out.push(format!("behaviour: the suite could not be run: {e}"));
        }
        for c in b.cases.iter().filter(|c| c.status != CaseStatus::Pass) {
            let what = match c.status {
                CaseStatus::Unknown => "is unknown (a limit stopped it)",
                _ => "fails",
            };
            out.push(format!(
                "behaviour: case '{}' {what} (expects {}): {}",
                c.label, c.expect, c.evidence.summary
            ));
        }
    }
    if let Some(r) = s.reference.as_ref().filter(|r| !r.agrees()) {
        out.push(format!(
            "{} against {}: {}",
            r.verdict_line(),
            r.domain,
            r.message
        ));
        for w in &r.witnesses {
            out.push(format!(
                "  witness ({}, accepted by {}, parts at step {}): {}",
                w.kind, w.accepted_by, w.diverges_at, w.detail
            ));
        }
    }
}

/// The plan file Fast Downward writes (`sas_plan` format): the steps, then `; cost = N (general
/// cost)` for a model with action costs, `; cost = N (unit cost)` otherwise (no cost line when the
/// cost cannot be computed: a step's cost without a value, which step 4's validation refuses).
pub fn plan_file(steps: &[String], cost: Option<PlanCost>) -> String {
    match cost {
        Some(c) => crate::plan::plan_text(steps, c),
        None => steps.iter().map(|s| format!("{s}\n")).collect(),
    }
}

/// The goal's verdict in a phrase: what proved it, or why nothing did.
pub fn goal_phrase(s: &super::event::PlanSummary) -> String {
    match s.goal_reachable {
        Some(true) => "reachable (a plan that validates on the model)".into(),
        Some(false) if s.status == crate::plan::Status::Unsolvable => {
            "unreachable (proved: the planner showed that no plan exists)".into()
        }
        Some(false) => "unreachable (proved: unreachable even with delete effects ignored)".into(),
        None => format!(
            "unknown ({}: neither a plan nor a proof that none exists)",
            s.status
        ),
    }
}

/// `report.md`, with every control character in it (from the goal, the model's names, LLM text in
/// the findings) written as `\u{XXXX}` ([`crate::text::escape_in_file`]).
fn report_md(state: &RunState) -> String {
    crate::text::escape_in_file(&report_md_text(state)).into_owned()
}

fn report_md_text(state: &RunState) -> String {
    let Some(cur) = &state.current else {
        return String::new();
    };
    let mut md = format!("# pddl-forge report: {}\n\n", cur.model.domain);
    if !state.goal.is_empty() {
        md.push_str(&format!("Goal: {}\n\n", state.goal));
    }
    let llm = if state.calls.is_empty() {
        // An opened model, or a run stopped before its first call: no LLM wrote anything here.
        "LLM: none was called (the model was not written by an LLM in this session)".to_string()
    } else {
        format!("provider: {} ({})", state.provider_name(), state.model_name)
    };
    md.push_str(&format!(
        "- {llm}\n- model: iteration {} (fingerprint {})\n- actions: {}\n- errors: {}, warnings: {}\n- correction iterations: {}\n",
        cur.at,
        cur.fingerprint.short(),
        cur.model.actions.len(),
        cur.errors(),
        cur.diagnostics.len() - cur.errors(),
        state.iterations
    ));
    match state.plan_for_current() {
        Some(s) => {
            md.push_str(&format!(
                "- step 4 ({}, on this model): {} — {}\n- goal: {}\n",
                s.planner,
                s.status,
                s.verdict_text,
                goal_phrase(s)
            ));
            if let Some(c) = state.plan_cost() {
                md.push_str(&format!("- plan: {} steps, cost {c}\n", s.plan.len()));
                if let Some(i) = &s.improvement {
                    md.push_str(&format!("- improvement: {}\n", improvement_line(i)));
                }
            }
            if let Some(r) = s.involved_actions_rate {
                md.push_str(&format!(
                    "- actions involved in the plan: {:.0}%\n",
                    r * 100.0
                ));
            }
            if let Some(b) = &s.behaviour {
                md.push_str(&format!("- {} ({})\n", b.verdict_line(), b.suite));
                for c in &b.cases {
                    md.push_str(&format!(
                        "  - {} {} (expect {}): {}\n",
                        c.status.word(),
                        c.label,
                        c.expect,
                        c.evidence.summary
                    ));
                }
            }
            if let Some(r) = &s.reference {
                md.push_str(&format!(
                    "- {} ({}): {}\n",
                    r.verdict_line(),
                    r.domain,
                    r.message
                ));
                for w in &r.witnesses {
                    md.push_str(&format!(
                        "  - {} witness, accepted by {}, parts at step {}: {}\n",
                        w.kind, w.accepted_by, w.diverges_at, w.detail
                    ));
                }
            }
        }
        None => md.push_str(&format!(
            "- step 4: not run on this model ({})\n",
            state
                .step4_staleness()
                .unwrap_or_else(|| "it has not run".into())
        )),
    }
    if let Some(why) = plan_missing(state) {
        md.push_str(&format!("- plan.txt: not written: {why}\n"));
    }
    let todo = findings(state);
    md.push_str("\n## Needs a human look\n\n");
    if todo.is_empty() {
        md.push_str("Nothing: no warnings, the plan uses every action.\n");
    }
    for f in todo {
        md.push_str(&format!("- {f}\n"));
    }
    if state.is_demo() && !state.calls.is_empty() {
        md.push_str("\n_Made with the demo provider: a scripted replay, not a live model._\n");
    }
    md
}

/// Which plan of the improvement step 4 kept, against the first, and how the improvement ended.
fn improvement_line(i: &crate::plan::Improvement) -> String {
    let (Some(first), Some(kept)) = (i.plans.first(), i.plans.get(i.chosen)) else {
        return i.ended_message.clone();
    };
    let from = match kept.weight {
        _ if i.chosen == 0 => "the first plan (no cheaper one was found)".to_string(),
        Some(w) => format!(
            "plan {} of {}, from iteration {} (weighted A*, weight {w}) at {:.2} s; the first plan had {} steps, cost {}",
            i.chosen + 1,
            i.plans.len(),
            kept.iteration,
            kept.seconds,
            first.length,
            first.cost.value
        ),
        None => format!("plan {} of {}", i.chosen + 1, i.plans.len()),
    };
    format!("{from}; {}", i.ended_message)
}

/// The files of the run as (name, contents), in the order they are written.
pub fn files(state: &RunState) -> Vec<(String, String)> {
    let mut files = Vec::new();
    if let Some(cur) = &state.current {
        files.push(("model.json".to_string(), cur.json.clone()));
        if cur.errors() == 0 {
            files.push((
                "domain.pddl".into(),
                crate::pddl::compile_domain(&cur.model),
            ));
            files.push((
                "problem.pddl".into(),
                crate::pddl::compile_problem(&cur.model),
            ));
        }
        if let Some(p) = state
            .plan_for_current()
            .filter(|p| p.status == crate::plan::Status::Solved && cur.errors() == 0)
        {
            files.push(("plan.txt".into(), plan_file(&p.plan, state.plan_cost())));
        }
    }
    let report = RunReport::of(state);
    let json = serde_json::to_string_pretty(&report).unwrap_or_default();
    files.push(("report.json".into(), format!("{json}\n")));
    if state.current.is_some() {
        files.push(("report.md".into(), report_md(state)));
    }
    files
}

pub use super::export_set::{existing, fingerprints, torn, write, ExportError, Torn, MANIFEST};
