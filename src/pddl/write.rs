//! Writes one model construct as PDDL text, the one writer of each: names (made readable back by
//! PDDL), types and parameter lists, object lists, literals, function terms, formulas, effects and
//! an action's whole effect with its cost, conjunctions, and comments. Inside an action or a
//! quantifier, an argument naming a variable in scope is written `?name`.

use crate::model::formula::{Cost, Effect, Formula};
use crate::model::{Action, Literal, ObjectDecl, Param, OBJECT};
use std::fmt::Write;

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

pub(super) fn name(s: &str) -> String {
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

pub(super) fn type_name(t: &str) -> String {
    let mut out = String::with_capacity(t.len());
    push_type_name(&mut out, t);
    out
}

pub(super) fn or_unnamed(s: &str, fallback: &str) -> String {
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
pub(super) fn object_list(objs: &[ObjectDecl], typing: bool, indent: &str) -> String {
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

/// A description as one safe comment line: whitespace runs become one space, and every other
/// control character (C0, C1, bidirectional and zero-width ones) is written as `\u{XXXX}`, so the
/// comment cannot reorder or hide what a reader of the file sees.
pub(super) fn comment(text: &str) -> String {
    let words: Vec<&str> = text.split_whitespace().collect();
    format!("; {}", crate::text::escape_in_file(&words.join(" ")))
}

/// Appends `(name ?p - t ...)`: the head of a predicate, function or derived rule declaration.
pub(super) fn push_head(out: &mut String, name: &str, params: &[Param], typing: bool) {
    out.push('(');
    push_name(out, name);
    if !params.is_empty() {
        out.push(' ');
        push_params(out, params, typing);
    }
    out.push(')');
}

/// Appends `(f a ?b)`: an atom or a function term; arguments naming a variable in `vars` get `?`.
pub(super) fn push_term(out: &mut String, head: &str, args: &[String], vars: &[Param]) {
    out.push('(');
    push_name(out, head);
    for a in args {
        out.push(' ');
        if vars.iter().any(|p| &p.name == a) {
            out.push('?');
        }
        push_name(out, a);
    }
    out.push(')');
}

/// Appends a literal, `(p a ?b)`, `(not (p a))` or `(= a b)`.
pub(super) fn push_literal(out: &mut String, l: &Literal, vars: &[Param]) {
    if l.negated {
        out.push_str("(not ");
    }
    // The equality predicate `=` is written as it is by `push_name`.
    push_term(out, &l.predicate, &l.args, vars);
    if l.negated {
        out.push(')');
    }
}

fn new_line(out: &mut String, indent: &str) {
    out.push('\n');
    out.push_str(indent);
}

/// `(and lit ... x ...)`: the literals, then what goes beyond them (`push` writes each), then an
/// effect's `cost` increase, one per line at `indent`; `(and)` when all are empty.
pub(super) fn push_and<T>(
    out: &mut String,
    (lits, more, cost): (&[Literal], &[T], Option<&Cost>),
    vars: &[Param],
    indent: &str,
    push: fn(&mut String, &T, &[Param]),
) {
    out.push_str("(and");
    for l in lits {
        new_line(out, indent);
        push_literal(out, l, vars);
    }
    for x in more {
        new_line(out, indent);
        push(out, x, vars);
    }
    if let Some(c) = cost {
        new_line(out, indent);
        out.push_str("(increase (total-cost) ");
        match c {
            Cost::Number(n) => {
                let _ = write!(out, "{n}");
            }
            Cost::Term { function, args } => push_term(out, function, args, vars),
        }
        out.push(')');
    }
    out.push(')');
}

/// An action's whole precondition: its literals, then its formulas.
pub(super) fn push_precondition(out: &mut String, a: &Action, indent: &str) {
    let parts = (&a.preconditions[..], &a.precondition_formulas[..], None);
    push_and(out, parts, &a.params, indent, push_formula);
}

/// An action's whole effect: its literals, its compound effects, then its cost.
pub(super) fn push_effect_of(out: &mut String, a: &Action, indent: &str) {
    let parts = (&a.effects[..], &a.compound_effects[..], a.cost.as_ref());
    push_and(out, parts, &a.params, indent, push_effect);
}

/// `(forall (?x - t ?y) body)` (`head` is `"(forall "` or `"(exists "`): the quantified variables
/// join `vars` inside the body. `typing` is always on there when types are given.
fn push_quantified<T: ?Sized>(
    out: &mut String,
    head: &str,
    ps: &[Param],
    vars: &[Param],
    body: &T,
    push: fn(&mut String, &T, &[Param]),
) {
    out.push_str(head);
    out.push('(');
    push_params(out, ps, true);
    out.push_str(") ");
    let bound: Vec<Param> = vars.iter().chain(ps).cloned().collect();
    push(out, body, &bound);
    out.push(')');
}

fn push_all(out: &mut String, head: &str, fs: &[Formula], vars: &[Param]) {
    out.push('(');
    out.push_str(head);
    for f in fs {
        out.push(' ');
        push_formula(out, f, vars);
    }
    out.push(')');
}

/// Appends a formula on one line; `vars` are the names written with `?`.
pub(super) fn push_formula(out: &mut String, f: &Formula, vars: &[Param]) {
    match f {
        Formula::Lit(l) => push_literal(out, l, vars),
        Formula::And(v) => push_all(out, "and", v, vars),
        Formula::Or(v) => push_all(out, "or", v, vars),
        Formula::Not(x) => {
            out.push_str("(not ");
            push_formula(out, x, vars);
            out.push(')');
        }
        Formula::Imply(a, b) => {
            out.push_str("(imply ");
            push_formula(out, a, vars);
            out.push(' ');
            push_formula(out, b, vars);
            out.push(')');
        }
        Formula::Exists(ps, x) | Formula::Forall(ps, x) => {
            let head = if matches!(f, Formula::Exists(..)) {
                "(exists "
            } else {
                "(forall "
            };
            push_quantified(out, head, ps, vars, &**x, push_formula);
        }
    }
}

/// Appends an effect on one line; `vars` are the names written with `?`.
fn push_effect(out: &mut String, e: &Effect, vars: &[Param]) {
    match e {
        Effect::Lit(l) => push_literal(out, l, vars),
        Effect::And(v) => {
            out.push_str("(and");
            for x in v {
                out.push(' ');
                push_effect(out, x, vars);
            }
            out.push(')');
        }
        Effect::Forall(ps, x) => push_quantified(out, "(forall ", ps, vars, &**x, push_effect),
        Effect::When(c, x) => {
            out.push_str("(when ");
            push_formula(out, c, vars);
            out.push(' ');
            push_effect(out, x, vars);
            out.push(')');
        }
    }
}
