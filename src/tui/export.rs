//! The final check before deployment: what still needs a human look, and the files an export writes
//! (`model.json`, `domain.pddl`, `problem.pddl`, `plan.txt`, `report.md`).

use super::app::App;
use crate::diagnostic::Severity;

/// Items a human should look at before the domain is deployed.
pub fn findings(app: &App) -> Vec<String> {
    let mut out = Vec::new();
    let Some(cur) = app.current() else { return out };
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
    match app.step4_summary() {
        None => out.push("step 4 has not run on this model (press p)".into()),
        Some(s) => {
            if !s.goal_reachable {
                out.push(format!("no plan: {}", s.message));
            }
            for g in &s.unreachable_goals {
                out.push(format!("unreachable goal: {g}"));
            }
            for a in &s.unreachable_actions {
                out.push(format!("unreachable action: {a}"));
            }
            if !s.unused_actions.is_empty() {
                out.push(format!(
                    "actions the plan never uses: {}",
                    s.unused_actions.join(", ")
                ));
            }
        }
    }
    out
}

/// The files to write, as (name, contents).
pub fn files(app: &App) -> Vec<(String, String)> {
    let mut files = Vec::new();
    let Some(cur) = app.current() else {
        return files;
    };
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
    let summary = app.step4_summary();
    if let Some(s) = summary.filter(|s| s.status == crate::plan::Status::Solved) {
        files.push((
            "plan.txt".into(),
            format!(
                "{}\n; cost = {} (unit cost)\n",
                s.plan.join("\n"),
                s.plan.len()
            ),
        ));
    }
    let mut md = format!("# pddl-forge report: {}\n\n", cur.model.domain);
    if !app.run.goal.is_empty() {
        md.push_str(&format!("Goal: {}\n\n", app.run.goal));
    }
    md.push_str(&format!(
        "- provider: {} ({})\n- actions: {}\n- errors: {}, warnings: {}\n- correction iterations: {}\n",
        app.opts.provider,
        app.opts.model,
        cur.model.actions.len(),
        cur.errors(),
        cur.diagnostics.len() - cur.errors(),
        app.run.iterations
    ));
    if let Some(s) = summary {
        md.push_str(&format!(
            "- step 4 ({}): {} — {}\n",
            s.planner, s.status, s.verdict_text
        ));
        if let Some(r) = s.involved_actions_rate {
            md.push_str(&format!(
                "- actions involved in the plan: {:.0}%\n",
                r * 100.0
            ));
        }
    }
    let todo = findings(app);
    md.push_str("\n## Needs a human look\n\n");
    if todo.is_empty() {
        md.push_str("Nothing: no warnings, the plan uses every action.\n");
    }
    for f in todo {
        md.push_str(&format!("- {f}\n"));
    }
    if app.opts.demo {
        md.push_str("\n_Made with the demo provider: a scripted replay, not a live model._\n");
    }
    files.push(("report.md".into(), md));
    files
}
