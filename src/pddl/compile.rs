//! Compiles a model to PDDL domain and problem text: deterministic, indented, with requirements
//! computed from what the model uses. Never panics; names that are not valid PDDL are sanitized.

use crate::model::{Action, Literal, Model, ObjectDecl, Param, OBJECT};
use std::fmt::Write;

/// The requirements the model uses, in a fixed order: `:strips` always, then `:typing`,
/// `:negative-preconditions`, `:equality` when used, then those of what goes beyond STRIPS
/// ([`Model::features`]).
pub fn requirements(m: &Model) -> Vec<&'static str> {
    let mut r = vec![":strips"];
    if uses_typing(m) {
        r.push(":typing");
    }
    let conditions = || {
        m.actions
            .iter()
            .flat_map(|a| &a.preconditions)
            .chain(&m.problem.goal)
    };
    let adl = super::compile_formula::literals(m);
    if conditions()
        .chain(adl.conditions.iter().copied())
        .any(|l| l.negated && !l.is_equality())
    {
        r.push(":negative-preconditions");
    }
    let all = conditions().chain(m.actions.iter().flat_map(|a| &a.effects));
    if all.chain(&m.problem.init).any(Literal::is_equality) || adl.equality {
        r.push(":equality");
    }
    r.extend(crate::model::Features::of(m).requirements());
    r
}

fn uses_typing(m: &Model) -> bool {
    let real = |t: &str| t != OBJECT;
    let params = m
        .predicates
        .iter()
        .flat_map(|p| &p.params)
        .chain(m.actions.iter().flat_map(|a| &a.params));
    !m.types.is_empty()
        || params.flat_map(|p| &p.types).any(|t| real(t))
        || m.constants
            .iter()
            .chain(&m.problem.objects)
            .any(|o| o.ty.as_deref().is_some_and(real))
}

fn bad_char(c: char) -> bool {
    c.is_whitespace()
        || c.is_control()
        || crate::text::is_control(c)
        || matches!(c, '(' | ')' | ';' | '?' | '"')
}

/// Appends a name as PDDL can read it back: characters PDDL gives meaning to become `_`, and a name
/// that is empty or starts with `:` or `-` gets a leading `_`. No allocation on the common path.
pub(super) fn push_name(out: &mut String, s: &str) {
    match s.chars().next() {
        None => {
            out.push('_');
            return;
        }
        Some(':' | '-') => out.push('_'),
        Some(_) => {}
    }
    if s.chars().any(bad_char) {
        out.extend(s.chars().map(|c| if bad_char(c) { '_' } else { c }));
    } else {
        out.push_str(s);
    }
}

fn name(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    push_name(&mut out, s);
    out
}

fn push_type_name(out: &mut String, t: &str) {
    if t.chars().any(|c| c.is_uppercase()) {
        push_name(out, &t.to_lowercase());
    } else {
        push_name(out, t);
    }
}

fn type_name(t: &str) -> String {
    let mut out = String::with_capacity(t.len());
    push_type_name(&mut out, t);
    out
}

fn or_unnamed(s: &str, fallback: &str) -> String {
    if s.trim().is_empty() {
        fallback.to_string()
    } else {
        name(s)
    }
}

/// Appends ` - t`, ` - (either a b)`, or nothing (untyped, or `object` when the domain is untyped).
fn push_type_suffix(out: &mut String, types: &[String], typing: bool) {
    match types {
        [] => {}
        [t] if !typing && t == OBJECT => {}
        [t] => {
            out.push_str(" - ");
            push_type_name(out, t);
        }
        many => {
            out.push_str(" - (either");
            for t in many {
                out.push(' ');
                push_type_name(out, t);
            }
            out.push(')');
        }
    }
}

fn type_suffix(types: &[String], typing: bool) -> String {
    let mut out = String::new();
    push_type_suffix(&mut out, types, typing);
    out
}

pub(super) fn push_params(out: &mut String, ps: &[Param], typing: bool) {
    for (i, p) in ps.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push('?');
        push_name(out, &p.name);
        push_type_suffix(out, &p.types, typing);
    }
}

/// `a b - t c - u`, grouping neighbours of the same type; with no typing just the names.
fn object_list(objs: &[ObjectDecl], typing: bool, indent: &str) -> String {
    let mut lines = Vec::new();
    let mut i = 0;
    while i < objs.len() {
        let ty = &objs[i].ty;
        let mut j = i;
        while j < objs.len() && &objs[j].ty == ty {
            j += 1;
        }
        let names: Vec<String> = objs[i..j].iter().map(|o| name(&o.name)).collect();
        let types: Vec<String> = ty.iter().cloned().collect();
        lines.push(format!(
            "{indent}{}{}",
            names.join(" "),
            type_suffix(&types, typing)
        ));
        i = j;
    }
    lines.join("\n")
}

/// Appends a literal; inside an action, arguments naming a parameter become `?name`.
pub(super) fn push_literal(out: &mut String, l: &Literal, vars: &[Param]) {
    if l.negated {
        out.push_str("(not ");
    }
    out.push('(');
    if l.is_equality() {
        out.push('=');
    } else {
        push_name(out, &l.predicate);
    }
    for a in &l.args {
        out.push(' ');
        if vars.iter().any(|p| &p.name == a) {
            out.push('?');
        }
        push_name(out, a);
    }
    out.push(')');
    if l.negated {
        out.push(')');
    }
}

/// Appends `(and\n  lit\n  lit)` at the given indentation, `(and)` when empty.
fn push_conjunction(out: &mut String, lits: &[Literal], vars: &[Param], indent: &str) {
    out.push_str("(and");
    for l in lits {
        out.push('\n');
        out.push_str(indent);
        push_literal(out, l, vars);
    }
    out.push(')');
}

/// A description as one safe comment line: whitespace runs become one space, and every other
/// control character (C0, C1, bidirectional and zero-width ones) is written as `\u{XXXX}`, so the
/// comment cannot reorder or hide what a reader of the file sees.
fn comment(text: &str) -> String {
    let words: Vec<&str> = text.split_whitespace().collect();
    format!("; {}", crate::text::escape_in_file(&words.join(" ")))
}

fn action(out: &mut String, a: &Action, typing: bool) {
    if let Some(d) = a.description.as_deref().filter(|d| !d.trim().is_empty()) {
        let _ = writeln!(out, "  {}", comment(d));
    }
    out.push_str("  (:action ");
    push_name(out, &a.name);
    out.push_str("\n    :parameters (");
    push_params(out, &a.params, typing);
    out.push_str(")\n    :precondition ");
    if a.is_strips() {
        push_conjunction(out, &a.preconditions, &a.params, "      ");
        out.push_str("\n    :effect ");
        push_conjunction(out, &a.effects, &a.params, "      ");
    } else {
        let pre = &a.precondition_formulas;
        let f = super::compile_formula::push_formula;
        push_mixed(out, &a.preconditions, pre, &a.params, "      ", f);
        out.push_str("\n    :effect ");
        super::compile_formula::push_effects(out, a, typing, "      ");
    }
    out.push_str(")\n");
}

/// `(and lit ... formula ...)`: the literals, then what goes beyond them, one per line.
pub(super) fn push_mixed<T>(
    out: &mut String,
    lits: &[Literal],
    more: &[T],
    vars: &[Param],
    indent: &str,
    push: fn(&mut String, &T, &[Param], bool),
) {
    out.push_str("(and");
    for l in lits {
        out.push('\n');
        out.push_str(indent);
        push_literal(out, l, vars);
    }
    for x in more {
        out.push('\n');
        out.push_str(indent);
        push(out, x, vars, true);
    }
    out.push(')');
}

/// The PDDL domain file for the model.
pub fn compile_domain(m: &Model) -> String {
    let typing = uses_typing(m);
    let mut out = String::with_capacity(64 * (m.actions.len() * 4 + m.predicates.len() + 16));
    let _ = writeln!(
        out,
        "(define (domain {})",
        or_unnamed(&m.domain, "unnamed-domain")
    );
    let _ = writeln!(out, "  (:requirements {})", requirements(m).join(" "));
    if typing && !m.types.is_empty() {
        out.push_str("  (:types");
        let mut i = 0;
        while i < m.types.len() {
            let parent = &m.types[i].parent;
            let mut j = i;
            while j < m.types.len() && &m.types[j].parent == parent {
                j += 1;
            }
            let names: Vec<String> = m.types[i..j].iter().map(|t| type_name(&t.name)).collect();
            let p = parent.as_deref().unwrap_or(OBJECT);
            let _ = write!(out, "\n    {} - {}", names.join(" "), type_name(p));
            i = j;
        }
        out.push_str(")\n");
    }
    if !m.constants.is_empty() {
        let _ = writeln!(
            out,
            "  (:constants\n{})",
            object_list(&m.constants, typing, "    ")
        );
    }
    out.push_str("  (:predicates");
    for p in &m.predicates {
        out.push_str("\n    (");
        push_name(&mut out, &p.name);
        if !p.params.is_empty() {
            out.push(' ');
            push_params(&mut out, &p.params, typing);
        }
        out.push(')');
    }
    out.push_str(")\n");
    super::compile_formula::push_domain_extras(&mut out, m, typing);
    for a in &m.actions {
        out.push('\n');
        action(&mut out, a, typing);
    }
    out.push_str(")\n");
    out
}

/// The PDDL problem file for the model's problem.
pub fn compile_problem(m: &Model) -> String {
    let typing = uses_typing(m);
    let p = &m.problem;
    let mut out = String::with_capacity(48 * (p.init.len() + p.goal.len() + p.objects.len() + 8));
    let _ = writeln!(
        out,
        "(define (problem {})",
        or_unnamed(&p.name, "unnamed-problem")
    );
    let _ = writeln!(
        out,
        "  (:domain {})",
        or_unnamed(&m.domain, "unnamed-domain")
    );
    if !p.objects.is_empty() {
        let _ = writeln!(
            out,
            "  (:objects\n{})",
            object_list(&p.objects, typing, "    ")
        );
    }
    out.push_str("  (:init");
    for l in &p.init {
        // Closed world: a negative initial fact only restates that the atom is absent.
        out.push_str(if l.negated { "\n    ; " } else { "\n    " });
        push_literal(&mut out, l, &[]);
    }
    super::compile_formula::push_numeric_init(&mut out, m);
    out.push_str(")\n  (:goal ");
    if m.problem.goal_formulas.is_empty() {
        push_conjunction(&mut out, &p.goal, &[], "    ");
    } else {
        let f = super::compile_formula::push_formula;
        push_mixed(&mut out, &p.goal, &m.problem.goal_formulas, &[], "    ", f);
    }
    out.push_str(")\n");
    if m.problem.minimize_total_cost {
        out.push_str("  (:metric minimize (total-cost))\n");
    }
    out.push_str(")\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::read_model;

    #[test]
    fn compiles_either_equality_constants_and_comments() {
        let m = read_model(
            r#"{"domain": "d", "types": ["A", "B: A"], "constants": ["c: A"],
              "predicates": ["p(x: A | B)", "q()"],
              "actions": [{"signature": "act(x: A, y: B)", "description": "does\nit; (twice)",
                           "preconditions": ["p(x)", "x != y", "not q", "x == c"], "effects": ["q()"]}],
              "problem": {"name": "pr", "objects": ["o: B"], "init": ["p(o)"], "goal": ["q"]}}"#,
        )
        .model
        .unwrap();
        let d = compile_domain(&m);
        assert!(
            d.contains("(:requirements :strips :typing :negative-preconditions :equality)"),
            "{d}"
        );
        assert!(d.contains("(p ?x - (either a b))"), "{d}");
        assert!(d.contains("  ; does it; (twice)\n  (:action act"), "{d}");
        assert!(d.contains("(not (= ?x ?y))"), "{d}");
        assert!(d.contains("(= ?x c)"), "{d}");
        assert!(d.contains("(:constants\n    c - a)"), "{d}");
        assert!(d.contains("a - object\n    b - a"), "{d}");
        let p = compile_problem(&m);
        assert!(p.contains("(:objects\n    o - b)"), "{p}");
        assert!(p.contains("(:goal (and\n    (q)))"), "{p}");
        assert_eq!(compile_domain(&m), d);
    }

    #[test]
    fn never_panics_on_odd_names() {
        let mut m = Model::default();
        m.actions.push(Action {
            name: String::new(),
            params: vec![Param::untyped("a b")],
            description: Some("\u{0}\r\n".into()),
            preconditions: vec![Literal::pos("(", &[")"])],
            ..Action::default()
        });
        let d = compile_domain(&m);
        assert!(d.contains("(:action _"), "{d}");
        assert!(d.contains("(_ _)"), "{d}");
        assert!(compile_problem(&m).contains("(define (problem unnamed-problem)"));
    }
}
