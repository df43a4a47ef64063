//! What step 4 found on the final model, grouped for the final check (`report.md`, `report.json`
//! and the TUI's export dialog): the actions this plan leaves unused though they are reachable, the
//! actions that can never be applied (with why and what to do), and the conditional effects that
//! never fire; all derived from the step-4 summary, so a resumed journal gives the same groups.

use super::event::PlanSummary;
use crate::diagnostic::Code;
use serde::Serialize;

/// The one sentence that scopes every step-4 finding to the problem it was computed on.
pub const SCOPE: &str = "These step-4 findings hold for this problem file only: reachability and \
the plan were computed on its objects, initial state and goal; another problem for the same \
domain may reach or need other actions.";

/// The most characters of one part (a reason, a suggestion, a list of names) of a finding's line in
/// `report.md` and the export dialog.
const PART_MAX: usize = 160;

/// An action that can never be applied in this problem.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnreachableFinding {
    pub action: String,
    /// Why (the analysis's reasons); `""` when the summary holds none.
    pub reason: String,
    /// What to do, as the analysis suggests it; `""` when it holds none.
    pub suggestion: String,
}

/// A conditional effect that never fires.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeadEffectFinding {
    /// JSON pointer of the effect entry in the model.
    pub path: String,
    pub finding: String,
    pub suggestion: String,
}

/// Step 4's findings on one model, grouped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Step4Findings {
    /// Not used by this plan, though applicable.
    pub reachable_unused: Vec<String>,
    pub unreachable: Vec<UnreachableFinding>,
    pub dead_effects: Vec<DeadEffectFinding>,
}

impl Step4Findings {
    pub fn of(s: &PlanSummary) -> Step4Findings {
        let is_unreachable = |a: &String| {
            s.unreachable_actions
                .iter()
                .any(|u| u.eq_ignore_ascii_case(a))
        };
        let reachable_unused = s
            .unused_actions
            .iter()
            .filter(|a| !is_unreachable(a))
            .cloned()
            .collect();
        let unreachable = s
            .unreachable_actions
            .iter()
            .map(|a| {
                let quoted = format!("'{a}'");
                let d = s
                    .findings
                    .iter()
                    .find(|d| d.code == Code::UnreachableAction && d.message.contains(&quoted));
                UnreachableFinding {
                    action: a.clone(),
                    reason: d.map_or(String::new(), |d| {
                        let m = d
                            .message
                            .split_once(" in this problem: ")
                            .map_or(d.message.as_str(), |(_, r)| r);
                        m.trim_end_matches('.').to_string()
                    }),
                    suggestion: d.map_or(String::new(), |d| d.suggestion.clone()),
                }
            })
            .collect();
        let dead_effects = s
            .findings
            .iter()
            .filter(|d| d.code == Code::DeadConditionalEffect)
            .map(|d| DeadEffectFinding {
                path: d.path.clone(),
                finding: d.message.clone(),
                suggestion: d.suggestion.clone(),
            })
            .collect();
        Step4Findings {
            reachable_unused,
            unreachable,
            dead_effects,
        }
    }

    /// The final check's lines: one per group or finding, each on one line (control characters
    /// made visible), each part at most [`PART_MAX`] characters.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        if !self.reachable_unused.is_empty() {
            out.push(format!(
                "reachable but not needed by this plan: {}",
                bounded(&self.reachable_unused.join(", "))
            ));
        }
        for u in &self.unreachable {
            let mut l = format!(
                "unreachable (never applicable) action: {}",
                bounded(&u.action)
            );
            if !u.reason.is_empty() {
                l.push_str(&format!(" — why: {}", bounded(&u.reason)));
            }
            if !u.suggestion.is_empty() {
                l.push_str(&format!(" — to do: {}", bounded(&u.suggestion)));
            }
            out.push(l);
        }
        for d in &self.dead_effects {
            out.push(format!(
                "dead conditional effect: {} — to do: {}",
                bounded(&d.finding),
                bounded(&d.suggestion)
            ));
        }
        out
    }
}

/// `s` on one line, at most [`PART_MAX`] characters (cut with `…`).
fn bounded(s: &str) -> String {
    let s = crate::text::sanitize_line(s);
    if s.chars().count() <= PART_MAX {
        return s.into_owned();
    }
    let mut cut: String = s.chars().take(PART_MAX - 1).collect();
    cut.push('…');
    cut
}

/// Why a step-4 finding holds, traced to its root through the model: the actions and predicates it
/// waits on (`drop ← at_robby ← move ← unlocked ← unlock ← shiny`), where the root is in the
/// model, why it blocks and what to do there (the analysis's suggestion for the root action).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Chain {
    /// Alternately an action and the predicate it waits for, from the finding to the root.
    pub links: Vec<String>,
    /// JSON pointer of the root's entry: the last action's precondition on the last predicate, the
    /// last action, or (nothing on the way) the goal.
    pub path: String,
    /// Why the root blocks.
    pub why: String,
    /// What to do at the root.
    pub suggestion: String,
    /// The concrete edits of the finding the suggestion comes from (best first).
    pub fixes: Vec<crate::diagnostic::Fix>,
}

impl Chain {
    /// `drop ← at_robby ← move ← unlocked ← unlock ← shiny`.
    pub fn text(&self) -> String {
        self.links.join(" ← ")
    }
}

/// The actions (indices) whose effects make `pred` true, conditional and quantified effects
/// included.
fn producers(model: &crate::model::Model, pred: &str) -> Vec<usize> {
    let adds = |a: &crate::model::Action| {
        if a.effects.iter().any(|l| !l.negated && l.predicate == pred) {
            return true;
        }
        let mut found = false;
        for e in &a.compound_effects {
            e.walk(&mut Vec::new(), &mut |l, is_effect, _| {
                found |= is_effect && !l.negated && l.predicate == pred;
            });
        }
        found
    };
    (0..model.actions.len())
        .filter(|&i| adds(&model.actions[i]))
        .collect()
}

/// The analysis's finding for an unreachable action, if it holds one.
fn action_finding<'a>(
    s: &'a PlanSummary,
    action: &str,
) -> Option<&'a crate::diagnostic::Diagnostic> {
    let quoted = format!("'{action}'");
    s.findings
        .iter()
        .find(|d| d.code == Code::UnreachableAction && d.message.contains(&quoted))
}

/// The reason part of a finding's message (after "in this problem: " or "is unreachable: ").
fn reason_of(message: &str) -> String {
    let m = message
        .split_once(" in this problem: ")
        .or_else(|| message.split_once(" is unreachable: "))
        .map_or(message, |(_, r)| r);
    m.trim_end_matches('.').to_string()
}

/// The chain from the unreachable action `action` to its root ([`Chain`]); `None` when the model
/// has no such action or the summary does not hold it unreachable.
pub fn action_chain(model: &crate::model::Model, s: &PlanSummary, action: &str) -> Option<Chain> {
    let ai = model.actions.iter().position(|a| a.name == action)?;
    let unreachable = |i: usize| {
        s.unreachable_actions
            .iter()
            .any(|u| u.eq_ignore_ascii_case(&model.actions[i].name))
    };
    if !unreachable(ai) {
        return None;
    }
    let mut chain = Chain::default();
    walk_from(model, s, ai, &unreachable, &mut chain, &mut Vec::new());
    Some(chain)
}

/// Follows the unreachable action `ai` to its root: the precondition it waits for that only
/// unreachable actions (or none) make true, named by the analysis's finding when it names one, then
/// the first of those producers, and so on; each predicate at most once, so a circle ends.
fn walk_from(
    model: &crate::model::Model,
    s: &PlanSummary,
    mut ai: usize,
    unreachable: &dyn Fn(usize) -> bool,
    chain: &mut Chain,
    seen: &mut Vec<String>,
) {
    loop {
        let a = &model.actions[ai];
        chain.links.push(a.name.clone());
        let finding = action_finding(s, &a.name);
        chain.path = model.pointer("/actions", ai);
        chain.why = finding.map_or(String::new(), |d| reason_of(&d.message));
        chain.suggestion = finding.map_or(String::new(), |d| d.suggestion.clone());
        chain.fixes = finding.map_or(Vec::new(), |d| d.fixes.clone());
        let blocks = |l: &crate::model::Literal| {
            !l.negated
                && !l.is_equality()
                && !seen.contains(&l.predicate)
                && producers(model, &l.predicate).into_iter().all(unreachable)
        };
        let named = |l: &crate::model::Literal| {
            finding.is_some_and(|d| d.message.contains(&format!("'{}'", l.predicate)))
        };
        let pick = a
            .preconditions
            .iter()
            .position(|l| blocks(l) && named(l))
            .or_else(|| {
                a.preconditions.iter().position(|l| {
                    blocks(l)
                        && !model
                            .problem
                            .init
                            .iter()
                            .any(|f| f.predicate == l.predicate)
                })
            });
        let Some(j) = pick else { return };
        let pred = a.preconditions[j].predicate.clone();
        chain.links.push(pred.clone());
        seen.push(pred.clone());
        chain.path = model.literal_pointer(ai, "preconditions", j);
        let next = producers(model, &pred)
            .into_iter()
            .find(|&p| unreachable(p));
        match next {
            Some(p) if !chain.links.contains(&model.actions[p].name) => ai = p,
            _ => {
                // Nothing makes it true (or only actions already on the chain): the root. What to
                // do is the last action's suggestion, which names this precondition.
                let in_init = model.problem.init.iter().any(|f| f.predicate == pred);
                chain.why = if next.is_some() {
                    format!("only actions on this chain make '{pred}' true")
                } else if in_init {
                    format!(
                        "no action makes '{pred}' true and the initial state has it only for other objects"
                    )
                } else {
                    format!(
                        "nothing makes '{pred}' true: no action's effect, not the initial state"
                    )
                };
                return;
            }
        }
    }
}

/// The chain from the unreachable goal literal `goal` (as the summary names it) to its root; `None`
/// when it is not a plain literal of the model's goal.
pub fn goal_chain(model: &crate::model::Model, s: &PlanSummary, goal: &str) -> Option<Chain> {
    let gi = model
        .problem
        .goal
        .iter()
        .position(|l| l.to_string() == goal)?;
    let g = &model.problem.goal[gi];
    let quoted = format!("'{goal}'");
    let finding = s
        .findings
        .iter()
        .find(|d| d.code == Code::UnreachableGoal && d.message.contains(&quoted));
    let mut chain = Chain {
        links: Vec::new(),
        path: model.pointer("/problem/goal", gi),
        why: finding.map_or(String::new(), |d| reason_of(&d.message)),
        suggestion: finding.map_or(String::new(), |d| d.suggestion.clone()),
        fixes: finding.map_or(Vec::new(), |d| d.fixes.clone()),
    };
    if g.negated {
        return Some(chain);
    }
    let unreachable = |i: usize| {
        s.unreachable_actions
            .iter()
            .any(|u| u.eq_ignore_ascii_case(&model.actions[i].name))
    };
    let prods = producers(model, &g.predicate);
    if prods.is_empty() {
        chain.why = format!(
            "no action's effect makes '{}' true, and the initial state does not hold '{goal}'",
            g.predicate
        );
        return Some(chain);
    }
    // Some action that makes it true can be applied: the goal's finding says why that is not enough
    // (objects or types).
    let Some(first) = prods.iter().copied().find(|&p| unreachable(p)) else {
        return Some(chain);
    };
    if prods.iter().any(|&p| !unreachable(p)) {
        return Some(chain);
    }
    walk_from(
        model,
        s,
        first,
        &unreachable,
        &mut chain,
        &mut vec![g.predicate.clone()],
    );
    Some(chain)
}

/// Step 4's findings as diagnostics that say what to do, for a list of findings beside the
/// checker's (the TUI's diagnostics pane): an unreachable goal or action with its chain to the root,
/// placed at the root's entry (where to change the model) with the root action's suggestion and
/// fixes; each root once — an unreachable action whose chain ends at the root of a finding listed
/// before it (the goal's chain passes through it) is named under that finding, not listed again; an
/// action the plan leaves unused only when it is reachable (an unreachable one is said as such);
/// the rest as the analysis wrote them.
pub fn explained(
    model: &crate::model::Model,
    s: &PlanSummary,
) -> Vec<crate::diagnostic::Diagnostic> {
    let unreachable = |a: &str| {
        s.unreachable_actions
            .iter()
            .any(|u| u.eq_ignore_ascii_case(a))
    };
    let named = |d: &crate::diagnostic::Diagnostic, list: &[String]| {
        list.iter()
            .find(|n| d.message.contains(&format!("'{n}'")))
            .cloned()
    };
    // Each finding, with the root it was placed at (when chained) and the action it is about.
    type Placed = (
        crate::diagnostic::Diagnostic,
        Option<String>,
        Option<String>,
    );
    let mut out: Vec<Placed> = Vec::new();
    for d in &s.findings {
        let mut d = d.clone();
        let mut action = None;
        let chain = match d.code {
            Code::UnreachableGoal => {
                named(&d, &s.unreachable_goals).and_then(|g| goal_chain(model, s, &g))
            }
            Code::UnreachableAction => {
                action = named(&d, &s.unreachable_actions);
                action.as_ref().and_then(|a| action_chain(model, s, a))
            }
            Code::UnusedAction => {
                if named(&d, &s.unused_actions).is_some_and(|a| unreachable(&a)) {
                    continue;
                }
                None
            }
            _ => None,
        };
        let mut root = None;
        if let Some(c) = chain.filter(|c| c.links.len() > 1 || d.code == Code::UnreachableGoal) {
            let head = d
                .message
                .split_once(": ")
                .map_or(d.message.as_str(), |(h, _)| h);
            let via = if c.links.is_empty() {
                String::new()
            } else {
                format!("{} — ", c.text())
            };
            d.message = format!("{head}: {via}{}.", c.why);
            d.path = c.path;
            if !c.suggestion.is_empty() {
                d.suggestion = c.suggestion;
                d.fixes = c.fixes;
            }
            root = Some(d.path.clone());
        }
        out.push((d, root, action));
    }
    // The goal first, then what can never be applied, then the rest (each in the analysis's order).
    out.sort_by_key(|(d, ..)| match d.code {
        Code::UnreachableGoal => 0,
        Code::UnreachableAction => 1,
        _ => 2,
    });
    // Each root once: an action placed at a root already listed is named under that finding.
    let mut kept: Vec<(crate::diagnostic::Diagnostic, Option<String>, Vec<String>)> = Vec::new();
    for (d, root, action) in out {
        let earlier = match (&root, &action) {
            (Some(r), Some(_)) if d.code == Code::UnreachableAction => {
                kept.iter_mut().find(|k| k.1.as_ref() == Some(r))
            }
            _ => None,
        };
        match (earlier, action) {
            (Some(k), Some(a)) => k.2.push(a),
            _ => kept.push((d, root, Vec::new())),
        }
    }
    kept.into_iter()
        .map(|(mut d, _, also)| {
            if !also.is_empty() {
                d.message.push_str(&format!(
                    " Because of this root these actions can never be applied either: {}.",
                    also.join(", ")
                ));
            }
            d
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Diagnostic;

    /// The robot reaches a room only through a door that needs a shiny key nothing makes: the goal
    /// waits on drop, drop on at_robby, at_robby on move, move on unlocked, unlocked on unlock,
    /// unlock on shiny.
    const LOCKED: &str = r#"{"domain": "locked", "types": ["ROOM", "BALL", "GRIPPER"], "constants": [],
     "predicates": ["at_robby(room: ROOM)", "at(ball: BALL, room: ROOM)",
                    "carry(ball: BALL, gripper: GRIPPER)", "unlocked(room: ROOM)", "shiny(room: ROOM)"],
     "actions": [
      {"signature": "move(to: ROOM)", "preconditions": ["unlocked(to)"], "effects": ["at_robby(to)"]},
      {"signature": "unlock(room: ROOM)", "preconditions": ["shiny(room)"], "effects": ["unlocked(room)"]},
      {"signature": "drop(ball: BALL, room: ROOM, gripper: GRIPPER)",
       "preconditions": ["carry(ball, gripper)", "at_robby(room)"],
       "effects": ["at(ball, room)", "not carry(ball, gripper)"]}],
     "problem": {"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "ball1: BALL", "left: GRIPPER"],
       "init": ["carry(ball1, left)"], "goal": ["at(ball1, roomb)"]}}"#;

    fn summary(model: &crate::model::Model) -> PlanSummary {
        let a = crate::plan::analyze(model, None);
        PlanSummary {
            unreachable_actions: a
                .unreachable_actions
                .iter()
                .map(|u| u.action.clone())
                .collect(),
            unreachable_goals: a.unreachable_goals.iter().map(|g| g.goal.clone()).collect(),
            findings: a.diagnostics.clone(),
            ..PlanSummary::default()
        }
    }

    #[test]
    fn an_unreachable_goal_is_traced_to_the_predicate_nothing_makes_true() {
        let model = crate::model::read_model(LOCKED).model.unwrap();
        let s = summary(&model);
        let c = goal_chain(&model, &s, "at(ball1, roomb)").unwrap();
        assert_eq!(
            c.text(),
            "drop ← at_robby ← move ← unlocked ← unlock ← shiny"
        );
        assert_eq!(
            c.path, "/actions/1/preconditions/0",
            "unlock's precondition shiny(room)"
        );
        assert!(c.why.contains("nothing makes 'shiny' true"), "{}", c.why);
        assert!(
            c.suggestion
                .contains("remove this precondition from 'unlock'"),
            "{}",
            c.suggestion
        );
        let e = explained(&model, &s);
        let goal = e.iter().find(|d| d.code == Code::UnreachableGoal).unwrap();
        assert_eq!(
            goal.message,
            "The goal 'at(ball1, roomb)' is unreachable: drop ← at_robby ← move ← unlocked ← unlock \
             ← shiny — nothing makes 'shiny' true: no action's effect, not the initial state. \
             Because of this root these actions can never be applied either: move, unlock, drop."
        );
        assert_eq!(goal.path, "/actions/1/preconditions/0");
        // Each root once: the actions on the goal's chain end at the same root and are not listed
        // again; the goal's finding carries the root's suggestion and its fixes.
        let at_root = e
            .iter()
            .filter(|d| d.path == "/actions/1/preconditions/0")
            .count();
        assert_eq!(at_root, 1, "{e:#?}");
        assert!(
            !e.iter().any(|d| d.code == Code::UnreachableAction),
            "{e:#?}"
        );
        let unlock = action_finding(&s, "unlock").unwrap();
        assert_eq!(goal.suggestion, unlock.suggestion);
        assert_eq!(goal.fixes, unlock.fixes);
        let m = action_chain(&model, &s, "move").unwrap();
        assert_eq!(m.text(), "move ← unlocked ← unlock ← shiny");
        assert_eq!(action_chain(&model, &s, "nope"), None);
    }

    #[test]
    fn a_circle_of_actions_ends_and_a_goal_nothing_produces_says_so() {
        let mut model = crate::model::read_model(LOCKED).model.unwrap();
        // unlock now needs the robot in the room: at_robby ← move ← unlocked ← unlock ← at_robby.
        model.actions[1].preconditions[0] = crate::model::Literal::pos("at_robby", &["room"]);
        let s = summary(&model);
        let c = goal_chain(&model, &s, "at(ball1, roomb)").unwrap();
        assert_eq!(c.text(), "drop ← at_robby ← move ← unlocked ← unlock");
        model.actions.remove(2);
        let s = PlanSummary {
            unreachable_goals: vec!["at(ball1, roomb)".into()],
            findings: vec![Diagnostic::new(
                Code::UnreachableGoal,
                "/problem/goal/0",
                "x",
                "y",
            )],
            ..summary(&model)
        };
        let c = goal_chain(&model, &s, "at(ball1, roomb)").unwrap();
        assert!(c.links.is_empty());
        assert_eq!(c.path, "/problem/goal/0");
        assert!(
            c.why.contains("no action's effect makes 'at' true"),
            "{}",
            c.why
        );
    }
}
