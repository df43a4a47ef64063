//! Writes a `Model` as canonical JSON: fixed key order, canonical signature and literal strings, so
//! the same model always gives the same bytes (diffs between iterations stay readable).

use super::Model;
use serde_json::{json, Map, Value};

/// The model as a JSON value in canonical form.
pub fn to_json_value(m: &Model) -> Value {
    let strings = |it: Vec<String>| Value::Array(it.into_iter().map(Value::String).collect());
    let actions: Vec<Value> = m
        .actions
        .iter()
        .map(|a| {
            let mut o = Map::new();
            o.insert("signature".into(), Value::String(a.signature()));
            if let Some(d) = &a.description {
                o.insert("description".into(), Value::String(d.clone()));
            }
            o.insert(
                "preconditions".into(),
                strings(a.preconditions.iter().map(ToString::to_string).collect()),
            );
            o.insert(
                "effects".into(),
                strings(a.effects.iter().map(ToString::to_string).collect()),
            );
            Value::Object(o)
        })
        .collect();
    json!({
        "domain": m.domain,
        "types": strings(m.types.iter().map(ToString::to_string).collect()),
        "constants": strings(m.constants.iter().map(ToString::to_string).collect()),
        "predicates": strings(m.predicates.iter().map(ToString::to_string).collect()),
        "actions": actions,
        "problem": {
            "name": m.problem.name,
            "objects": strings(m.problem.objects.iter().map(ToString::to_string).collect()),
            "init": strings(m.problem.init.iter().map(ToString::to_string).collect()),
            "goal": strings(m.problem.goal.iter().map(ToString::to_string).collect()),
        }
    })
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
}
