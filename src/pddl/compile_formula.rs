//! Compiles what a model holds beyond STRIPS to PDDL: formulas, `forall`/`when`
//! effects, action costs, `:functions`, `:derived` rules and numeric initial values. A variable
//! bound by a quantifier is written `?name` inside its scope, as action parameters are.

use super::compile::{push_literal, push_name, push_params};
use crate::model::formula::{Cost, Effect, Formula};
use crate::model::{Action, Literal, Model, Param};
use std::fmt::Write;

/// The literals inside the model's formulas that matter for `:requirements`.
pub(super) struct AdlLiterals<'m> {
    /// Literals in conditions (preconditions, goals, `when` conditions, derived bodies).
    pub conditions: Vec<&'m Literal>,
    /// Whether any formula or effect uses equality.
    pub equality: bool,
}

pub(super) fn literals(m: &Model) -> AdlLiterals<'_> {
    let mut conditions = Vec::new();
    let mut equality = false;
    let mut bound = Vec::new();
    let forms = m
        .actions
        .iter()
        .flat_map(|a| &a.precondition_formulas)
        .chain(&m.problem.goal_formulas)
        .chain(m.derived.iter().map(|d| &d.formula));
    for f in forms {
        f.walk(&mut bound, &mut |l, _| conditions.push(l));
    }
    for e in m.actions.iter().flat_map(|a| &a.compound_effects) {
        e.walk(&mut bound, &mut |l, effect, _| {
            if effect {
                equality |= l.is_equality();
            } else {
                conditions.push(l);
            }
        });
    }
    equality |= conditions.iter().any(|l| l.is_equality());
    AdlLiterals {
        conditions,
        equality,
    }
}

fn with_bound(vars: &[Param], ps: &[Param]) -> Vec<Param> {
    vars.iter().chain(ps).cloned().collect()
}

/// `(?x - t ?y)` after a quantifier; `typing` is always on inside formulas when types are given.
fn push_vars(out: &mut String, ps: &[Param]) {
    out.push('(');
    push_params(out, ps, true);
    out.push(')');
}

fn push_all(out: &mut String, head: &str, fs: &[Formula], vars: &[Param]) {
    out.push('(');
    out.push_str(head);
    for f in fs {
        out.push(' ');
        push_formula(out, f, vars, true);
    }
    out.push(')');
}

/// Appends a formula on one line; `vars` are the names written with `?`.
pub(super) fn push_formula(out: &mut String, f: &Formula, vars: &[Param], _top: bool) {
    match f {
        Formula::Lit(l) => push_literal(out, l, vars),
        Formula::And(v) => push_all(out, "and", v, vars),
        Formula::Or(v) => push_all(out, "or", v, vars),
        Formula::Not(x) => {
            out.push_str("(not ");
            push_formula(out, x, vars, false);
            out.push(')');
        }
        Formula::Imply(a, b) => {
            out.push_str("(imply ");
            push_formula(out, a, vars, false);
            out.push(' ');
            push_formula(out, b, vars, false);
            out.push(')');
        }
        Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
            let head = if matches!(f, Formula::Exists(..)) {
                "(exists "
            } else {
                "(forall "
            };
            out.push_str(head);
            push_vars(out, ps);
            out.push(' ');
            push_formula(out, x, &with_bound(vars, ps), false);
            out.push(')');
        }
    }
}

fn push_effect(out: &mut String, e: &Effect, vars: &[Param], _top: bool) {
    match e {
        Effect::Lit(l) => push_literal(out, l, vars),
        Effect::And(v) => {
            out.push_str("(and");
            for x in v {
                out.push(' ');
                push_effect(out, x, vars, false);
            }
            out.push(')');
        }
        Effect::Forall(ps, x) => {
            out.push_str("(forall ");
            push_vars(out, ps);
            out.push(' ');
            push_effect(out, x, &with_bound(vars, ps), false);
            out.push(')');
        }
        Effect::When(c, x) => {
            out.push_str("(when ");
            push_formula(out, c, vars, false);
            out.push(' ');
            push_effect(out, x, vars, false);
            out.push(')');
        }
    }
}

fn push_term(out: &mut String, function: &str, args: &[String], vars: &[Param]) {
    out.push('(');
    push_name(out, function);
    for a in args {
        out.push(' ');
        if vars.iter().any(|p| &p.name == a) {
            out.push('?');
        }
        push_name(out, a);
    }
    out.push(')');
}

/// An action's whole effect: its literals, its other effects, then its cost.
pub(super) fn push_effects(out: &mut String, a: &Action, _typing: bool, indent: &str) {
    out.push_str("(and");
    for l in &a.effects {
        out.push('\n');
        out.push_str(indent);
        push_literal(out, l, &a.params);
    }
    for e in &a.compound_effects {
        out.push('\n');
        out.push_str(indent);
        push_effect(out, e, &a.params, true);
    }
    if let Some(c) = &a.cost {
        out.push('\n');
        out.push_str(indent);
        out.push_str("(increase (total-cost) ");
        match c {
            Cost::Number(n) => {
                let _ = write!(out, "{n}");
            }
            Cost::Term { function, args } => push_term(out, function, args, &a.params),
        }
        out.push(')');
    }
    out.push(')');
}

/// `:functions` (with `total-cost` when costs are used) and the `:derived` rules.
pub(super) fn push_domain_extras(out: &mut String, m: &Model, typing: bool) {
    let costs = crate::model::Features::of(m).costs;
    if costs || !m.functions.is_empty() {
        out.push_str("  (:functions\n    (total-cost) - number");
        for f in &m.functions {
            out.push_str("\n    (");
            push_name(out, &f.name);
            if !f.params.is_empty() {
                out.push(' ');
                push_params(out, &f.params, typing);
            }
            out.push_str(") - number");
        }
        out.push_str(")\n");
    }
    for d in &m.derived {
        out.push_str("\n  (:derived (");
        push_name(out, &d.name);
        if !d.params.is_empty() {
            out.push(' ');
            push_params(out, &d.params, typing);
        }
        out.push_str(")\n    ");
        push_formula(out, &d.formula, &d.params, true);
        out.push_str(")\n");
    }
}

/// The numeric initial values, `(= (f a b) 7)`.
pub(super) fn push_numeric_init(out: &mut String, m: &Model) {
    for f in &m.problem.numeric_init {
        out.push_str("\n    (= ");
        push_term(out, &f.function, &f.args, &[]);
        let _ = write!(out, " {})", f.value);
    }
}
