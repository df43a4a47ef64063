//! Builds each step's prompt from the run state: the goal, the plan text, the current model, and every
//! diagnostic with its location, message and suggestion (what the paper sends back in step 3.2).

use super::event::{PlanSummary, Step};
use super::state::RunState;
use crate::diagnostic::Diagnostic;
use crate::llm::prompt::{PromptError, Template};
use std::collections::BTreeMap;
use std::path::Path;

/// The model format as the LLM is told about it (step 2's `{{format}}`).
pub const MODEL_FORMAT: &str = r#"{
  "domain": "gripper",
  "types": ["ROOM", "BALL", "GRIPPER", "SMALL_BALL: BALL"],
  "constants": [],
  "predicates": ["at_robby(room: ROOM)", "at(ball: BALL, room: ROOM)", "free(gripper: GRIPPER)",
                 "carry(ball: BALL, gripper: GRIPPER)"],
  "actions": [
    {"signature": "pick(ball: BALL, room: ROOM, gripper: GRIPPER)",
     "description": "the robot picks up a ball in its room with a free gripper",
     "preconditions": ["at(ball, room)", "at_robby(room)", "free(gripper)"],
     "effects": ["carry(ball, gripper)", "not at(ball, room)", "not free(gripper)"]}
  ],
  "problem": {
    "name": "gripper-1",
    "objects": ["rooma: ROOM", "roomb: ROOM", "ball1: BALL", "left: GRIPPER"],
    "init": ["at_robby(rooma)", "at(ball1, rooma)", "free(left)"],
    "goal": ["at(ball1, roomb)"]
  }
}
- "types": upper-case names; "CHILD: PARENT" declares a subtype.
- "constants": objects usable inside actions, as "name: TYPE".
- "predicates": "name(param: TYPE, ...)".
- "actions": "signature" is "name(param: TYPE, ...)"; "preconditions" and "effects" are literals
  "name(arg, ...)" over the action's parameters, negated as "not name(arg, ...)"; equality as "a == b" or "a != b".
- "problem": "objects" as "name: TYPE"; "init" and "goal" are literals over the objects.
Only when the task needs more than literals (most tasks do not):
- "preconditions" and "goal" entries may be formulas: "and(f, g)", "or(f, g)", "not f", "imply(f, g)",
  "exists(x: TYPE): f", "forall(x: TYPE): f", e.g. "forall(b: BALL): not at(b, room)".
- "effects" entries may be "forall(x: TYPE): effect" and "when(condition): effect", several effects as
  "and(e1, e2)", e.g. "forall(b: BALL): when(in(b, box)): and(not at(b, from), at(b, to))".
- "derived": [{"signature": "above(x: BLOCK, y: BLOCK)", "formula": "or(on(x, y), exists(z: BLOCK): and(on(x, z), above(z, y)))"}]
  defines a predicate (listed in "predicates" too) that holds exactly when its formula does; no action changes it.
- Action costs: an action's "cost" is a whole number or a term "road_length(from, to)" of a function declared in
  "functions" as "road_length(from: CITY, to: CITY)"; its values go into "init" as "road_length(a, b) = 7";
  the problem then has "metric": "minimize(total-cost())". Otherwise "functions" and "derived" are [] and
  "cost" and "metric" are null."#;

/// Longest reply text quoted back to the LLM when it could not be read.
const MAX_QUOTED: usize = 20_000;

/// The most fixes listed as hints under one finding.
const MAX_FIX_HINTS: usize = 3;

/// Renders diagnostics as a numbered list: code, location, message, suggestion, and the concrete
/// edits the checks propose for it (best first, with how sure each is) as hints.
pub fn render_diagnostics(diags: &[Diagnostic]) -> String {
    let mut out = String::new();
    for (i, d) in diags.iter().enumerate() {
        out.push_str(&format!(
            "{}. {} [{}] at {}: {}\n   Suggestion: {}\n",
            i + 1,
            d.severity,
            d.code,
            d.location(),
            d.message,
            d.suggestion
        ));
        for f in hints(d) {
            out.push_str(&format!(
                "   Possible fix ({}): {}\n",
                f.applicability, f.title
            ));
        }
    }
    out
}

/// The fixes of `d` listed as hints ("Possible fix") in a prompt.
pub fn hints(d: &Diagnostic) -> impl Iterator<Item = &crate::diagnostic::Fix> {
    d.fixes.iter().take(MAX_FIX_HINTS)
}

/// The fixes the prompt of `step` lists as hints in `state` (what [`build`] renders), in order:
/// the current model's findings for a correction, step 4's for a feedback round, the unreadable
/// reply's for a new step 2 (the other steps list none).
pub fn hinted_fixes(step: Step, state: &RunState) -> Vec<&crate::diagnostic::Fix> {
    let unreadable = state.unreadable.iter().flat_map(|(_, d)| d);
    let listed: Vec<&Diagnostic> = match step {
        Step::Plan | Step::Behaviour => Vec::new(),
        Step::Model => unreadable.collect(),
        Step::Correct => unreadable
            .chain(state.current.iter().flat_map(|c| &c.diagnostics))
            .collect(),
        Step::Feedback => state
            .plan_for_current()
            .map(|p| p.findings.iter().collect())
            .unwrap_or_default(),
    };
    listed.into_iter().flat_map(hints).collect()
}

fn quoted(raw: &str) -> String {
    if raw.len() <= MAX_QUOTED {
        return raw.to_string();
    }
    let mut end = MAX_QUOTED;
    while !raw.is_char_boundary(end) {
        end -= 1;
    }
    format!(
        "{}\n[... {} more bytes cut ...]",
        &raw[..end],
        raw.len() - end
    )
}

fn plan_result(p: &PlanSummary) -> String {
    let mut s = format!(
        "{} planner: {} — {}\nVerdict: {}\nGoal: {}\n",
        p.planner,
        p.status,
        p.message,
        p.verdict_text,
        super::outputs::goal_phrase(p)
    );
    if !p.plan.is_empty() {
        s.push_str("Plan:\n");
        for step in &p.plan {
            s.push_str(&format!("  {step}\n"));
        }
    }
    if let Some(r) = p.involved_actions_rate {
        s.push_str(&format!(
            "Actions involved in the plan: {:.0}%\n",
            r * 100.0
        ));
    }
    s
}

/// The full prompt text for `step` in the current state.
pub fn build(
    step: Step,
    state: &RunState,
    prompts_dir: Option<&Path>,
) -> Result<String, PromptError> {
    let t = Template::load(step, prompts_dir)?;
    let mut v: BTreeMap<&str, String> = BTreeMap::new();
    match step {
        Step::Plan => {
            let mut goal = state.goal.clone();
            if let Some(why) = &state.plan_unusable {
                goal.push_str(&format!(
                    "\n\nYour previous answer could not be used: {why}. Write the textual plan again.\n"
                ));
            }
            if let Some(note) = &state.note {
                goal.push_str(&format!(
                    "\n\nA human reviewer rejected your previous answer and adds: {note}\n"
                ));
            }
            v.insert("goal", goal);
        }
        Step::Model => {
            v.insert("format", MODEL_FORMAT.to_string());
            let mut plan = state.plan_text.clone().unwrap_or_default();
            if let Some((raw, diags)) = &state.unreadable {
                plan.push_str(&format!(
                    "\n\nYour previous answer could not be used:\n{}\nPrevious answer:\n{}\n",
                    render_diagnostics(diags),
                    quoted(raw)
                ));
            }
            if let Some(note) = &state.note {
                plan.push_str(&format!(
                    "\n\nA human reviewer rejected your previous model and adds: {note}\n"
                ));
            }
            v.insert("plan", plan);
        }
        Step::Correct => {
            let (model, mut diags) = match &state.current {
                Some(c) => (c.json.clone(), c.diagnostics.clone()),
                None => (String::new(), Vec::new()),
            };
            let mut model = model;
            if let Some((raw, read_diags)) = &state.unreadable {
                model.push_str(&format!(
                    "\n(Your last answer could not be read, so the model above is the last one that could. \
                     Your last answer was:)\n{}\n",
                    quoted(raw)
                ));
                diags.splice(0..0, read_diags.iter().cloned());
            }
            let mut list = render_diagnostics(&diags);
            if let Some(note) = &state.note {
                list.push_str(&format!("\nA human reviewer adds: {note}\n"));
            }
            v.insert("model", model);
            v.insert("count", diags.len().to_string());
            v.insert("diagnostics", list);
        }
        Step::Feedback => {
            let model = state
                .current
                .as_ref()
                .map(|c| c.json.clone())
                .unwrap_or_default();
            let (result, findings) = match state.plan_for_current() {
                Some(p) => (plan_result(p), p.findings.clone()),
                None => ("not run".to_string(), Vec::new()),
            };
            let mut list = render_diagnostics(&findings);
            if let Some(note) = &state.note {
                list.push_str(&format!("\nA human reviewer adds: {note}\n"));
            }
            v.insert("model", model);
            v.insert("plan_result", result);
            v.insert("count", findings.len().to_string());
            v.insert("findings", list);
        }
        Step::Behaviour => {
            let model = state
                .current
                .as_ref()
                .map(|c| c.json.clone())
                .unwrap_or_default();
            let plan = state.plan_for_current();
            let mut against = Vec::new();
            let mut count = 0;
            let mut list = String::new();
            // What a human chose (the TUI's `f`), and only that; else every failure.
            let chosen = state
                .chosen
                .as_ref()
                .zip(plan)
                .filter(|(c, p)| p.fingerprint.as_ref() == Some(&c.fingerprint));
            if let Some((c, p)) = chosen {
                let (what, n, text) = super::behaviour_feedback::render(p, &c.items);
                against.push(what);
                count = n;
                list = text;
            } else if let Some(b) = plan.and_then(|p| p.behaviour.as_ref()) {
                against.push(format!("the test suite {}", b.suite));
                count += b.failing().count();
                list.push_str(&super::behaviour_check::render_failing(b));
            }
            if let Some(r) = plan
                .and_then(|p| p.reference.as_ref())
                .filter(|r| r.differs() && chosen.is_none())
            {
                against.push(format!("the reference domain {}", r.domain));
                count += r.witnesses.len();
                list.push_str(&super::behaviour_check::render_witnesses(r));
            }
            let suite = against.join("; ");
            if let Some(note) = &state.note {
                list.push_str(&format!("\nA human reviewer adds: {note}\n"));
            }
            v.insert("model", model);
            v.insert("suite", suite);
            v.insert("count", count.to_string());
            v.insert("cases", list);
        }
    }
    t.render(&v)
}
