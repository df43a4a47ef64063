//! Compiles a model to PDDL domain and problem text: deterministic, indented, with requirements
//! computed from what the model uses. Never panics; names that are not valid PDDL are sanitized
//! (`write` writes each construct).

use super::write::{
    comment, object_list, or_unnamed, push_and, push_effect_of, push_formula, push_head,
    push_literal, push_name, push_params, push_precondition, push_term, type_name,
};
use crate::model::{Action, Literal, Model, ObjectDecl, OBJECT};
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
    let adl = formula_literals(m);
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

/// The literals inside the model's formulas that matter for `:requirements`.
struct FormulaLiterals<'m> {
    /// Literals in conditions (preconditions, goals, `when` conditions, derived bodies).
    conditions: Vec<&'m Literal>,
    /// Whether any formula or effect uses equality.
    equality: bool,
}

fn formula_literals(m: &Model) -> FormulaLiterals<'_> {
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
    FormulaLiterals {
        conditions,
        equality,
    }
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

fn action(out: &mut String, a: &Action, typing: bool) {
    if let Some(d) = a.description.as_deref().filter(|d| !d.trim().is_empty()) {
        let _ = writeln!(out, "  {}", comment(d));
    }
    out.push_str("  (:action ");
    push_name(out, &a.name);
    out.push_str("\n    :parameters (");
    push_params(out, &a.params, typing);
    out.push_str(")\n    :precondition ");
    push_precondition(out, a, "      ");
    out.push_str("\n    :effect ");
    push_effect_of(out, a, "      ");
    out.push_str(")\n");
}

/// `  (:constants\n    a b - t ...)` or `(:objects ...)`; nothing when there are none.
fn push_objects(out: &mut String, section: &str, objs: &[ObjectDecl], typing: bool) {
    if !objs.is_empty() {
        let _ = writeln!(out, "  ({section}\n{})", object_list(objs, typing, "    "));
    }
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
    push_objects(&mut out, ":constants", &m.constants, typing);
    out.push_str("  (:predicates");
    for p in &m.predicates {
        out.push_str("\n    ");
        push_head(&mut out, &p.name, &p.params, typing);
    }
    out.push_str(")\n");
    if crate::model::Features::of(m).costs || !m.functions.is_empty() {
        out.push_str("  (:functions\n    (total-cost) - number");
        for f in &m.functions {
            out.push_str("\n    ");
            push_head(&mut out, &f.name, &f.params, typing);
            out.push_str(" - number");
        }
        out.push_str(")\n");
    }
    for d in &m.derived {
        out.push_str("\n  (:derived ");
        push_head(&mut out, &d.name, &d.params, typing);
        out.push_str("\n    ");
        push_formula(&mut out, &d.formula, &d.params);
        out.push_str(")\n");
    }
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
    push_objects(&mut out, ":objects", &p.objects, typing);
    out.push_str("  (:init");
    for l in &p.init {
        // Closed world: a negative initial fact only restates that the atom is absent.
        out.push_str(if l.negated { "\n    ; " } else { "\n    " });
        push_literal(&mut out, l, &[]);
    }
    for f in &p.numeric_init {
        out.push_str("\n    (= ");
        push_term(&mut out, &f.function, &f.args, &[]);
        let _ = write!(out, " {})", f.value);
    }
    out.push_str(")\n  (:goal ");
    let goal = (&p.goal[..], &p.goal_formulas[..], None);
    push_and(&mut out, goal, &[], "    ", push_formula);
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
    use crate::model::{read_model, Param};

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
