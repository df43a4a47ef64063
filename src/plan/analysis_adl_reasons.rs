//! The findings of the analysis beyond STRIPS in the model's own terms: why an action schema has no
//! reachable variant (which precondition entry can never hold, naming the literals inside it that
//! block it), which goal entries cannot be reached, and which conditional effects (`when`) can never
//! fire although their action can be applied. Each finding points at the model entry that holds
//! the formula; the literals are shown as the model writes them, with one instance in objects.

use super::analysis_report::{Analysis, DeadEffect, GoalFinding, Reason, ReasonKind};
use super::findings::{no_objects_reason, suggestion};
use super::guard::Guard;
use super::outcome::StopReason;
use super::relaxed::{Blocker, Eval, Scope};
use crate::diagnostic::{Code, Diagnostic};
use crate::model::formula::{Effect, Formula};
use crate::model::{Model, Param, EQUALITY};
use std::collections::HashMap;

/// Evaluation steps one question (a precondition entry, a goal entry, a `when`) may take; past it
/// the question stays undecided and gives no finding.
const BUDGET: usize = 400_000;
/// The most bindings of an entry's parameters tried when explaining it.
const MAX_ENTRY_BINDINGS: usize = 50_000;

/// Something that makes a predicate true.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Producer {
    /// An effect of action `index` (inside a `when` or not).
    Action { index: usize, conditional: bool },
    /// Derived rule `k`.
    Rule(usize),
}

pub(crate) struct Explain<'x, 'r, 'a, 'g> {
    pub model: &'x Model,
    pub ev: Eval<'r, 'a>,
    pub producers: HashMap<String, Vec<Producer>>,
    /// Per model action: some variant is reachable.
    pub action_on: Vec<bool>,
    /// Per model action: the grounding dropped a binding of it whose cost term has no value.
    pub cost_undefined: Vec<bool>,
    /// Per derived rule: its body is reachable.
    pub rule_on: Vec<bool>,
    pub guard: &'x mut Guard<'g>,
}

/// One `when` effect: the variables of the `forall`s around it, its condition and those of the
/// `when`s around it, the effect itself and the `when`s around it.
struct When<'e> {
    params: Vec<Param>,
    conds: Vec<Formula>,
    node: &'e Effect,
    outer: Vec<*const Effect>,
}

fn collect_whens<'e>(
    e: &'e Effect,
    params: &mut Vec<Param>,
    conds: &mut Vec<Formula>,
    outer: &mut Vec<*const Effect>,
    out: &mut Vec<When<'e>>,
) {
    match e {
        Effect::Lit(_) => {}
        Effect::And(v) => v
            .iter()
            .for_each(|x| collect_whens(x, params, conds, outer, out)),
        Effect::Forall(ps, x) => {
            let n = params.len();
            params.extend(ps.iter().cloned());
            collect_whens(x, params, conds, outer, out);
            params.truncate(n);
        }
        Effect::When(c, x) => {
            conds.push(c.clone());
            out.push(When {
                params: params.clone(),
                conds: conds.clone(),
                node: e,
                outer: outer.clone(),
            });
            outer.push(e as *const Effect);
            collect_whens(x, params, conds, outer, out);
            outer.pop();
            conds.pop();
        }
    }
}

/// Whether `name` occurs free (not bound by a quantifier) in `f`.
fn mentions(f: &Formula, name: &str) -> bool {
    let mut found = false;
    f.walk(&mut Vec::new(), &mut |l, bound| {
        found |= l.args.iter().any(|a| a == name) && !bound.iter().any(|b| b.name == name);
    });
    found
}

impl Explain<'_, '_, '_, '_> {
    fn check(&mut self) -> Result<(), StopReason> {
        match self.guard.check() {
            Some(stop) => Err(stop),
            None => Ok(()),
        }
    }

    fn live(&self, p: &Producer) -> bool {
        match *p {
            Producer::Action { index, .. } => self.action_on[index],
            Producer::Rule(k) => self.rule_on[k],
        }
    }

    /// `the unreachable action 'a' produces`, `the unreachable actions 'a', 'b' produce`, ...
    fn producers_produce(&self, ps: &[Producer]) -> String {
        let mut names: Vec<String> = Vec::new();
        let mut rules: Vec<String> = Vec::new();
        for p in ps {
            let (list, n) = match *p {
                Producer::Action { index, .. } => {
                    (&mut names, format!("'{}'", self.model.actions[index].name))
                }
                Producer::Rule(k) => (&mut rules, format!("'{}'", self.model.derived[k].name)),
            };
            if !list.contains(&n) {
                list.push(n);
            }
        }
        let mut parts = Vec::new();
        match names.len() {
            0 => {}
            1 => parts.push(format!("the unreachable action {}", names[0])),
            _ => parts.push(format!("the unreachable actions {}", names.join(", "))),
        }
        match rules.len() {
            0 => {}
            1 => parts.push(format!(
                "the rule of derived predicate {}, whose body never holds,",
                rules[0]
            )),
            _ => parts.push(format!(
                "the rules of derived predicate {}, whose bodies never hold,",
                rules[0]
            )),
        }
        let plural = names.len() + rules.len() > 1;
        format!(
            "{} {}",
            parts.join(" and "),
            if plural { "produce" } else { "produces" }
        )
    }

    /// What kind of blocker `b` is, and why it cannot hold, as a phrase that starts with it.
    fn explain(&self, b: &Blocker) -> (ReasonKind, String) {
        let (lit, pred) = (&b.literal, &b.pred);
        // `at(b, r)`, e.g. at(b2, rooma); a ground literal is its own instance.
        let such = if b.ground == *lit {
            String::new()
        } else {
            format!(" (e.g. {})", b.ground)
        };
        if pred == EQUALITY {
            return (
                ReasonKind::Contradiction,
                format!("'{lit}'{such} is an equality that can never be true here"),
            );
        }
        if !b.positive {
            let atom = b.ground.strip_prefix("not ").unwrap_or(&b.ground);
            return (
                ReasonKind::NeverDeleted,
                format!("'{lit}' needs {atom} to be false, but it is in the initial state and no action deletes '{pred}'"),
            );
        }
        let none = Vec::new();
        let prods = self.producers.get(pred).unwrap_or(&none);
        let in_init = self
            .model
            .problem
            .init
            .iter()
            .any(|l| !l.negated && &l.predicate == pred);
        if prods.is_empty() && !in_init {
            return (ReasonKind::NeverProduced, format!(
                "'{lit}' needs the predicate '{pred}', which no action produces (it is in no effect) and which is missing from the initial state"
            ));
        }
        if prods.is_empty() {
            return (
                ReasonKind::NotInInit,
                format!(
                    "'{lit}'{such} is not in the initial state, and no action produces '{pred}'"
                ),
            );
        }
        if !prods.iter().any(|p| self.live(p)) {
            return (
                ReasonKind::ProducedOnlyByUnreachable,
                format!(
                    "'{lit}' needs '{pred}', which {}, and only {} it",
                    if in_init {
                        "is in the initial state only with other objects"
                    } else {
                        "is not in the initial state"
                    },
                    self.producers_produce(prods)
                ),
            );
        }
        let conditional = prods.iter().all(|p| match *p {
            Producer::Action { index, conditional } => conditional || !self.action_on[index],
            Producer::Rule(k) => !self.rule_on[k],
        });
        (
            ReasonKind::NoMatchingFact,
            format!(
                "'{lit}'{such} is never reached: no reachable '{pred}' fact fits{}",
                if conditional {
                    " (the conditional effects that produce it never fire for it)"
                } else {
                    ""
                }
            ),
        )
    }

    /// The blockers of an entry that no binding of the action's parameters makes true; `None` when
    /// some binding does, or when that cannot be decided within the budget.
    fn entry_blockers(
        &mut self,
        f: &Formula,
        params: &[Param],
    ) -> Result<Option<Vec<Blocker>>, StopReason> {
        let used: Vec<&Param> = params.iter().filter(|p| mentions(f, &p.name)).collect();
        let doms: Vec<std::rc::Rc<[u32]>> = used.iter().map(|p| self.ev.objects(p)).collect();
        if doms.iter().any(|d| d.is_empty()) {
            return Ok(None);
        }
        let total = doms
            .iter()
            .try_fold(1usize, |n, d| n.checked_mul(d.len()))
            .filter(|&n| n <= MAX_ENTRY_BINDINGS);
        let Some(total) = total else {
            return Ok(None);
        };
        self.ev.start(BUDGET);
        let mut out = Vec::new();
        let mut idx = vec![0usize; used.len()];
        for _ in 0..total {
            self.check()?;
            let mut scope: Scope = used
                .iter()
                .zip(&idx)
                .zip(&doms)
                .map(|((p, &i), d)| (p.name.as_str(), d[i]))
                .collect();
            if self.ev.holds(f, true, &mut scope) || self.ev.exhausted {
                return Ok(None);
            }
            self.ev.why(f, true, &mut scope, &mut out);
            for (i, d) in idx.iter_mut().zip(&doms) {
                *i += 1;
                if *i < d.len() {
                    break;
                }
                *i = 0;
            }
        }
        Ok((!self.ev.exhausted).then_some(out))
    }

    /// The reason of one precondition entry (`what`: "the precondition ") or goal entry (`None`)
    /// from its blockers.
    fn reason(
        &self,
        what: Option<&str>,
        entry: &Formula,
        blockers: &[Blocker],
    ) -> (ReasonKind, String) {
        let parts: Vec<(ReasonKind, String)> = blockers.iter().map(|b| self.explain(b)).collect();
        let head = match what {
            Some(w) if !matches!(entry, Formula::Lit(_)) => {
                format!("{w}'{entry}' can never hold: ")
            }
            Some(w) => w.to_string(),
            None => String::new(),
        };
        let Some((kind, _)) = parts.first() else {
            return (
                ReasonKind::Contradiction,
                format!("{head}its parts contradict each other"),
            );
        };
        let text: Vec<&str> = parts.iter().map(|(_, t)| t.as_str()).collect();
        let message = if matches!(entry, Formula::Lit(_)) {
            format!("{head}{}", text.join("; "))
        } else {
            format!("{head}its part {}", text.join("; its part "))
        };
        (*kind, message)
    }

    /// The action schemas with no reachable variant, with their reasons.
    pub fn unreachable_actions(&mut self, out: &mut Analysis) -> Result<(), StopReason> {
        let model = self.model;
        for (ai, action) in model.actions.iter().enumerate() {
            if self.action_on[ai] {
                continue;
            }
            let mut reasons = Vec::new();
            for p in &action.params {
                if self.ev.objects(p).is_empty() {
                    reasons.push(no_objects_reason(model, ai, p));
                }
            }
            let list = model.action_pointer(ai, "preconditions");
            let mut entries: Vec<(String, Formula)> = action
                .preconditions
                .iter()
                .enumerate()
                .map(|(j, l)| (model.pointer(&list, j), Formula::Lit(l.clone())))
                .collect();
            let literals = action.preconditions.len();
            for (j, f) in model.actions[ai].precondition_formulas.iter().enumerate() {
                entries.push((model.adl_pointer(&list, literals, j), f.clone()));
            }
            if reasons.is_empty() {
                for (path, f) in &entries {
                    let Some(bs) = self.entry_blockers(f, &action.params)? else {
                        continue;
                    };
                    let (kind, message) = self.reason(Some("the precondition "), f, &bs);
                    reasons.push(Reason {
                        kind,
                        path: path.clone(),
                        precondition: Some(f.to_string()),
                        predicate: bs.first().map(|b| b.pred.clone()),
                        message,
                    });
                }
            }
            if reasons.is_empty() && self.cost_undefined[ai] {
                reasons.push(super::findings::undefined_cost_reason(model, ai));
            }
            if reasons.is_empty() {
                reasons.push(Reason {
                    kind: ReasonKind::NoJointBinding,
                    path: list.clone(),
                    precondition: None,
                    predicate: None,
                    message: "each precondition can hold on its own, but no reachable facts satisfy all of them together for the same arguments (check that the parameters are shared correctly, that the parts of a formula do not contradict each other, and that negative or equality preconditions do not exclude every combination)".into(),
                });
            }
            let path = model.pointer("/actions", ai);
            let suggestion = suggestion(&reasons[0], &action.name, true);
            let (d, u) =
                super::findings::unreachable_action(&action.name, ai, path, reasons, suggestion);
            out.diagnostics.push(d);
            out.unreachable_actions.push(u);
        }
        Ok(())
    }

    /// Whether every goal literal holds in the relaxation (a model without goal formulas).
    pub fn literal_goals_hold(&mut self) -> Result<bool, StopReason> {
        for l in &self.model.problem.goal {
            self.check()?;
            self.ev.start(BUDGET);
            if !self
                .ev
                .holds(&Formula::Lit(l.clone()), true, &mut Vec::new())
            {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The goal entries that cannot be reached (the goal as a whole is not), each with the parts
    /// that block it; when each can on its own, one finding for the goal as a whole.
    pub fn goal_findings(&mut self, out: &mut Analysis) -> Result<(), StopReason> {
        let model = self.model;
        let literals = model.problem.goal.len();
        let mut entries: Vec<(usize, String, Formula)> = model
            .problem
            .goal
            .iter()
            .enumerate()
            .map(|(i, l)| {
                (
                    i,
                    model.pointer("/problem/goal", i),
                    Formula::Lit(l.clone()),
                )
            })
            .collect();
        for (j, f) in model.problem.goal_formulas.iter().enumerate() {
            entries.push((
                literals + j,
                model.adl_pointer("/problem/goal", literals, j),
                f.clone(),
            ));
        }
        let before = out.unreachable_goals.len();
        for (index, path, f) in &entries {
            self.check()?;
            let Some(bs) = self.entry_blockers(f, &[])? else {
                continue;
            };
            let (_, reason) = self.reason(None, f, &bs);
            let predicate = bs.first().map(|b| b.pred.clone()).unwrap_or_default();
            let goal = f.to_string();
            out.diagnostics.push(Diagnostic::new(
                Code::UnreachableGoal,
                path.clone(),
                format!("The goal '{goal}' is unreachable: {reason}."),
                format!(
                    "Either remove '{goal}' from the goal if it is not necessary, or add '{predicate}' to the effect of an action that can be applied, or create a new action that has '{predicate}' as an effect; check the initial state provides what that action needs."
                ),
            ));
            out.unreachable_goals.push(GoalFinding {
                goal,
                index: *index,
                path: path.clone(),
                predicate,
                reason,
            });
        }
        if out.unreachable_goals.len() == before {
            let reason = "each part of the goal can be reached on its own, but not all of them together even when delete effects are ignored (check that its parts do not contradict each other)".to_string();
            out.diagnostics.push(Diagnostic::new(
                Code::UnreachableGoal,
                "/problem/goal",
                format!("The goal is unreachable: {reason}."),
                "Check that the goal's parts can hold at the same time, and remove or change the one that cannot.",
            ));
            out.unreachable_goals.push(GoalFinding {
                goal: "the goal".into(),
                index: 0,
                path: "/problem/goal".into(),
                predicate: String::new(),
                reason,
            });
        }
        out.unreachable_goals.sort_by_key(|g| g.index);
        Ok(())
    }

    /// The `when` effects of reachable actions whose condition holds for no reachable instance of
    /// the action (nor binding of the `forall`s around it); one inside a dead one is not repeated.
    pub fn dead_effects(
        &mut self,
        bindings: &[Vec<&[u32]>],
        out: &mut Analysis,
    ) -> Result<(), StopReason> {
        let model = self.model;
        for (ai, action) in model.actions.iter().enumerate() {
            if !self.action_on[ai] {
                continue;
            }
            let list = model.action_pointer(ai, "effects");
            for (j, e) in model.actions[ai].compound_effects.iter().enumerate() {
                let mut whens = Vec::new();
                collect_whens(
                    e,
                    &mut Vec::new(),
                    &mut Vec::new(),
                    &mut Vec::new(),
                    &mut whens,
                );
                let mut dead: Vec<*const Effect> = Vec::new();
                for w in &whens {
                    if w.outer.iter().any(|o| dead.contains(o)) {
                        continue;
                    }
                    let cond = match w.conds.as_slice() {
                        [one] => one.clone(),
                        all => Formula::And(all.to_vec()),
                    };
                    let Some(bs) =
                        self.never_fires(&cond, &w.params, &action.params, &bindings[ai])?
                    else {
                        continue;
                    };
                    dead.push(w.node as *const Effect);
                    let parts: Vec<String> = bs.iter().map(|b| self.explain(b).1).collect();
                    let reason = if parts.is_empty() {
                        "its parts contradict each other".to_string()
                    } else {
                        format!("its part {}", parts.join("; its part "))
                    };
                    let path = model.adl_pointer(&list, action.effects.len(), j);
                    let effect = w.node.to_string();
                    let condition = cond.to_string();
                    out.diagnostics.push(Diagnostic::new(
                        Code::DeadConditionalEffect,
                        path.clone(),
                        format!(
                            "The conditional effect '{effect}' of the action '{}' never takes effect in this problem: whenever '{}' can be applied, its condition '{condition}' is false even when delete effects are ignored ({reason}).",
                            action.name, action.name
                        ),
                        format!(
                            "Make the condition '{condition}' reachable (add what it needs to an action's effects or to the initial state), or remove this conditional effect from '{}' if it is not needed.",
                            action.name
                        ),
                    ));
                    out.dead_conditional_effects.push(DeadEffect {
                        action: action.name.clone(),
                        index: ai,
                        path,
                        effect,
                        condition,
                        reason,
                    });
                }
            }
        }
        Ok(())
    }

    /// The blockers of a `when` condition that holds for no reachable instance of the action;
    /// `None` when it holds for one, or when that cannot be decided within the budget.
    fn never_fires(
        &mut self,
        cond: &Formula,
        foralls: &[Param],
        params: &[Param],
        bindings: &[&[u32]],
    ) -> Result<Option<Vec<Blocker>>, StopReason> {
        self.ev.start(BUDGET);
        for b in bindings {
            self.check()?;
            let mut scope: Scope = params
                .iter()
                .zip(b.iter())
                .map(|(p, &o)| (p.name.as_str(), o))
                .collect();
            let mut hit = false;
            self.ev.each_binding(foralls, &mut scope, &mut |e, s| {
                hit = e.holds(cond, true, s);
                !hit && !e.exhausted
            });
            if hit || self.ev.exhausted {
                return Ok(None);
            }
        }
        self.ev.start(BUDGET);
        let mut out = Vec::new();
        for b in bindings.iter().take(64) {
            let mut scope: Scope = params
                .iter()
                .zip(b.iter())
                .map(|(p, &o)| (p.name.as_str(), o))
                .collect();
            self.ev.each_binding(foralls, &mut scope, &mut |e, s| {
                e.why(cond, true, s, &mut out);
                !e.exhausted
            });
        }
        Ok(Some(out))
    }
}
