//! Writes a `Model` as canonical JSON: fixed key order, canonical signature and literal strings, so
//! the same model always gives the same bytes (diffs between iterations stay readable).
//! What goes beyond STRIPS follows the plain literals of each list, and its fields
//! (`functions`, `derived`, `cost`, `metric`) appear only when used: a STRIPS model is written
//! exactly as before they existed.

use super::formula::Cost;
use super::Model;
use serde_json::{json, Map, Value};

/// The model as a JSON value in canonical form.
pub fn to_json_value(m: &Model) -> Value {
    to_json_value_sparse(m, |_| true)
}

/// [`to_json_value`] with `null` in place of each action `keep` refuses (for trying an edit that
/// touches a few actions without writing out the others).
pub fn to_json_value_sparse(m: &Model, keep: impl Fn(usize) -> bool) -> Value {
    let actions: Vec<Value> = m
        .actions
        .iter()
        .enumerate()
        .map(|(i, a)| {
            if keep(i) {
                action_value(a)
            } else {
                Value::Null
            }
        })
        .collect();
    with_actions(m, actions)
}

fn strings(it: Vec<String>) -> Value {
    Value::Array(it.into_iter().map(Value::String).collect())
}

/// One action in canonical form.
pub fn action_value(a: &super::Action) -> Value {
    let mut o = Map::new();
    o.insert("signature".into(), Value::String(a.signature()));
    if let Some(d) = &a.description {
        o.insert("description".into(), Value::String(d.clone()));
    }
    o.insert(
        "preconditions".into(),
        strings(
            a.preconditions
                .iter()
                .map(ToString::to_string)
                .chain(a.precondition_formulas.iter().map(ToString::to_string))
                .collect(),
        ),
    );
    o.insert(
        "effects".into(),
        strings(
            a.effects
                .iter()
                .map(ToString::to_string)
                .chain(a.compound_effects.iter().map(ToString::to_string))
                .collect(),
        ),
    );
    match &a.cost {
        Some(Cost::Number(n)) => {
            o.insert("cost".into(), Value::from(*n));
        }
        Some(c @ Cost::Term { .. }) => {
            o.insert("cost".into(), Value::String(c.to_string()));
        }
        None => {}
    }
    Value::Object(o)
}

fn with_actions(m: &Model, actions: Vec<Value>) -> Value {
    let mut top = Map::new();
    top.insert("domain".into(), json!(m.domain));
    top.insert(
        "types".into(),
        strings(m.types.iter().map(ToString::to_string).collect()),
    );
    top.insert(
        "constants".into(),
        strings(m.constants.iter().map(ToString::to_string).collect()),
    );
    top.insert(
        "predicates".into(),
        strings(m.predicates.iter().map(ToString::to_string).collect()),
    );
    if !m.functions.is_empty() {
        top.insert(
            "functions".into(),
            strings(m.functions.iter().map(ToString::to_string).collect()),
        );
    }
    if !m.derived.is_empty() {
        let rules = m
            .derived
            .iter()
            .map(|d| json!({"signature": d.signature(), "formula": d.formula.to_string()}))
            .collect();
        top.insert("derived".into(), Value::Array(rules));
    }
    top.insert("actions".into(), Value::Array(actions));
    let p = &m.problem;
    let mut problem = Map::new();
    problem.insert("name".into(), json!(p.name));
    problem.insert(
        "objects".into(),
        strings(p.objects.iter().map(ToString::to_string).collect()),
    );
    let init = p.init.iter().map(ToString::to_string);
    let numeric = p.numeric_init.iter().map(ToString::to_string);
    problem.insert("init".into(), strings(init.chain(numeric).collect()));
    let goal = p.goal.iter().map(ToString::to_string);
    let goal_formulas = p.goal_formulas.iter().map(ToString::to_string);
    problem.insert("goal".into(), strings(goal.chain(goal_formulas).collect()));
    if p.minimize_total_cost {
        problem.insert("metric".into(), json!("minimize(total-cost())"));
    }
    top.insert("problem".into(), Value::Object(problem));
    if !m.origin.findings.is_empty() {
        let findings = serde_json::to_value(&m.origin.findings).unwrap_or_default();
        top.insert(
            "origin".into(),
            json!({"from": "pddl", "findings": findings}),
        );
    } else if m.origin.imported {
        top.insert("origin".into(), json!("pddl"));
    }
    Value::Object(top)
}

/// The model as pretty-printed canonical JSON text, ending in a newline.
pub fn to_json_string(m: &Model) -> String {
    let mut s =
        serde_json::to_string_pretty(&to_json_value(m)).unwrap_or_else(|_| "{}".to_string());
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::read_model;

    #[test]
    fn write_then_read_is_identity() {
        let text = r#"{"domain": "d", "types": ["A", "B: A"], "constants": ["c: A"],
          "predicates": ["p(x: A | B)", "q()"],
          "actions": [{"signature": "act(x: A, y: B)", "description": "does it",
                       "preconditions": ["p(x)", "x != y", "not q"], "effects": ["q()"]}],
          "problem": {"name": "pr", "objects": ["o: B"], "init": ["p(o)"], "goal": ["q"]}}"#;
        let m = read_model(text).model.unwrap();
        let out = to_json_string(&m);
        let again = read_model(&out);
        assert!(again.diagnostics.is_empty(), "{:?}", again.diagnostics);
        assert_eq!(again.model.unwrap(), m);
        assert_eq!(to_json_string(&m), out);
    }

    #[test]
    fn beyond_strips_round_trips_with_formulas_after_literals() {
        let text = r#"{"domain": "d", "types": ["A", "R"], "constants": [],
          "predicates": ["at(x: A, r: R)", "near(r: R, s: R)", "above(x: A, y: A)"],
          "functions": ["len(r: R, s: R)"],
          "derived": [{"signature": "above(x: A, y: A)", "formula": "exists(z: A): and(at(x, z), above(z, y))"}],
          "actions": [{"signature": "go(r: R, s: R)",
                       "preconditions": ["or(near(r, s), near(s, r))", "r != s"],
                       "effects": ["forall(x: A): when(at(x, r)): and(not at(x, r), at(x, s))", "near(r, s)"],
                       "cost": "len(r, s)"},
                      {"signature": "stay(r: R)", "preconditions": [], "effects": ["near(r, r)"], "cost": 2}],
          "problem": {"name": "p", "objects": ["a: A", "r: R", "s: R"],
                      "init": ["len(r, s) = 4", "at(a, r)", "total-cost() = 0"],
                      "goal": ["forall(x: A): at(x, s)"], "metric": "minimize(total-cost())"}}"#;
        let out = read_model(text);
        assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
        let m = out.model.unwrap();
        assert_eq!(m.actions[0].preconditions.len(), 1);
        assert_eq!(m.actions[0].precondition_formulas.len(), 1);
        assert_eq!(m.actions[1].cost, Some(Cost::Number(2)));
        assert_eq!(m.problem.numeric_init.len(), 2);
        assert!(m.problem.minimize_total_cost);
        // Formula entries keep their source place for diagnostics.
        assert_eq!(
            m.adl_pointer("/actions/0/preconditions", 1, 0),
            "/actions/0/preconditions/0"
        );
        assert_eq!(m.adl_pointer("/problem/init", 1, 1), "/problem/init/2");
        let canonical = to_json_string(&m);
        assert!(
            canonical.contains(
                r#""r != s",
        "or(near(r, s), near(s, r))""#
            ),
            "{canonical}"
        );
        assert!(canonical.contains(r#""cost": 2"#), "{canonical}");
        let again = read_model(&canonical).model.unwrap();
        assert_eq!(again, m);
        assert_eq!(to_json_string(&again), canonical);
        assert_eq!(
            again.adl_pointer("/actions/0/preconditions", 1, 0),
            "/actions/0/preconditions/1"
        );
    }
}
