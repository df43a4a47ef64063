//! Fixes for the findings of step 4 (the reachability analysis): an unreachable goal gets the
//! predicate meant, the initial fact a static goal needs, or the effect an action would need; an
//! unreachable action the effect its never-produced precondition needs; an unused action its
//! removal. None is `machine`: only the planner can tell that a goal became reachable. A finding
//! with no fix says why in its suggestion.

use super::entries::Place;
use super::problem::unreachable_goal;
use super::Ctx;
use crate::check::index::Index;
use crate::diagnostic::{Applicability, Code, Diagnostic, Fix};
use crate::model::{Literal, Model};
use crate::patch::Op;

/// Fills in the fixes of step 4's findings on `model` (whose pointers they use).
pub fn propose_for_step4(model: &Model, diags: &mut [Diagnostic]) {
    if diags.is_empty() {
        return;
    }
    let ix = Index::new(model);
    let ctx = Ctx::new(model, &ix, diags.iter().map(|d| d.path.as_str()));
    for d in diags.iter_mut() {
        let (fixes, why) = match d.code {
            Code::UnreachableGoal => (goal(&ctx, &d.path), "the goal is not a plain literal"),
            Code::UnreachableAction => (
                action(&ctx, &d.path),
                "every precondition is produced by some effect or the initial state; what blocks the action is a combination the analysis names, not one missing edit",
            ),
            Code::UnusedAction => (
                model
                    .actions
                    .iter()
                    .enumerate()
                    .find(|(i, _)| model.pointer("/actions", *i) == d.path)
                    .map(|(_, a)| {
                        vec![Fix::new(
                            format!("Remove the action '{}'", a.name),
                            Applicability::Maybe,
                            vec![Op::remove(d.path.clone())],
                        )]
                    })
                    .unwrap_or_default(),
                "the action is not in the model",
            ),
            Code::DeadConditionalEffect => (
                Vec::new(),
                "the condition that never holds is inside a formula; whether to drop the effect or make its condition reachable is the author's choice",
            ),
            Code::NeverProducedPredicate | Code::NeverRequiredPredicate | Code::InvalidPlan => {
                continue
            }
            _ => continue,
        };
        d.fixes = fixes.into_iter().take(super::MAX_FIXES).collect();
        match d.fixes.first() {
            Some(f) => {
                d.suggestion = format!(
                    "{} First fix ({}): {}.",
                    d.suggestion, f.applicability, f.title
                )
            }
            None => d.suggestion = format!("{} No fix is proposed: {why}.", d.suggestion),
        }
    }
}

fn demote(mut fixes: Vec<Fix>) -> Vec<Fix> {
    for f in &mut fixes {
        f.applicability = f.applicability.max(Applicability::Maybe);
    }
    fixes
}

/// An unreachable goal: the predicate meant or an effect (as for unreachable-goal-predicate), and
/// for a predicate no action changes, the fact in the initial state.
fn goal(ctx: &Ctx, path: &str) -> Vec<Fix> {
    let Some(e) = ctx.at(path) else {
        return Vec::new();
    };
    let Place::Goal(i) = e.place else {
        return Vec::new();
    };
    let g = &ctx.m.problem.goal[i];
    let mut out = Vec::new();
    let changed = ctx.m.changed_predicates();
    if !g.negated && !changed.contains(g.predicate.as_str()) {
        out.push(Fix::new(
            format!(
                "Add '{g}' to the initial state (no action changes '{}')",
                g.predicate
            ),
            Applicability::Maybe,
            vec![Op::add("/problem/init/-", g.to_string())],
        ));
    }
    out.extend(demote(unreachable_goal(ctx, e)));
    out
}

/// An unreachable action: for each precondition whose predicate no effect produces with that
/// polarity and the initial state does not hold, the effect another action would need.
fn action(ctx: &Ctx, path: &str) -> Vec<Fix> {
    let m = ctx.m;
    let Some(ai) = (0..m.actions.len()).find(|&i| m.pointer("/actions", i) == path) else {
        return Vec::new();
    };
    let produced = |l: &Literal| {
        m.actions.iter().any(|a| {
            a.effects
                .iter()
                .any(|e| e.predicate == l.predicate && e.negated == l.negated)
        }) || (!l.negated && m.problem.init.iter().any(|f| f.predicate == l.predicate))
            || (l.negated && !m.problem.init.iter().any(|f| f.predicate == l.predicate))
    };
    let mut out = Vec::new();
    for l in m.actions[ai]
        .preconditions
        .iter()
        .filter(|l| !l.is_equality() && !produced(l))
    {
        let Some(decl) = m.predicate(&l.predicate) else {
            continue;
        };
        for (bi, b) in m.actions.iter().enumerate().filter(|(bi, _)| *bi != ai) {
            let mut used: Vec<String> = Vec::new();
            for s in &decl.params {
                if let Some(p) = b.params.iter().find(|p| {
                    !used.contains(&p.name)
                        && (s.types.is_empty() || ctx.ix.types.fits(&p.types, &s.types))
                }) {
                    used.push(p.name.clone());
                }
            }
            if used.len() == decl.params.len() {
                let eff = Literal {
                    negated: l.negated,
                    predicate: l.predicate.clone(),
                    args: used,
                };
                out.push(Fix::new(
                    format!("Add the effect '{eff}' to action '{}'", b.name),
                    Applicability::Maybe,
                    vec![Op::add(
                        format!("{}/-", m.action_pointer(bi, "effects")),
                        eff.to_string(),
                    )],
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::read_model;

    fn model() -> Model {
        read_model(
            r#"{"domain": "d", "types": ["A"], "predicates": ["p(x: A)", "q(x: A)", "r(x: A)"],
            "actions": [{"signature": "go(x: A)", "preconditions": ["r(x)"], "effects": ["q(x)"]},
                        {"signature": "idle(x: A)", "preconditions": ["q(x)"], "effects": ["not q(x)"]}],
            "problem": {"name": "p", "objects": ["a: A"], "init": [], "goal": ["p(a)"]}}"#,
        )
        .model
        .unwrap()
    }

    #[test]
    fn a_static_unreachable_goal_gets_its_initial_fact_and_an_unreachable_action_an_effect() {
        let m = model();
        let mut d = vec![
            Diagnostic::new(Code::UnreachableGoal, "/problem/goal/0", "m", "s."),
            Diagnostic::new(Code::UnreachableAction, "/actions/0", "m", "s."),
            Diagnostic::new(
                Code::DeadConditionalEffect,
                "/actions/1/effects/0",
                "m",
                "s.",
            ),
        ];
        propose_for_step4(&m, &mut d);
        assert_eq!(
            d[0].fixes[0].patch,
            vec![Op::add("/problem/init/-", "p(a)")],
            "{:?}",
            d[0].fixes
        );
        assert!(d[0].suggestion.contains("First fix (maybe)"));
        assert_eq!(
            d[1].fixes[0].patch,
            vec![Op::add("/actions/1/effects/-", "r(x)")]
        );
        assert!(d[2].fixes.is_empty());
        assert!(d[2].suggestion.contains("No fix is proposed"));
    }
}
