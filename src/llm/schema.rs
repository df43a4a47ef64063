//! The JSON Schema of the model format, sent to providers that support schema-constrained output
//! (OpenAI `response_format: json_schema`, llama.cpp `json_schema`, Ollama `format`). Kept in sync with
//! the reader: a test compares its keys with the keys `model::read` accepts.

use serde_json::{json, Value};

/// The schema of the whole model. Strings inside stay free-form (signatures, literals and formulas
/// are checked by the reader and the consistency checks, which give far better feedback than a regex
/// could). Strict structured output needs every property required, so the fields beyond STRIPS are
/// required too and may be empty (`functions`, `derived`) or null (`cost`, `metric`).
pub fn model_schema() -> Value {
    let strings = json!({"type": "array", "items": {"type": "string"}});
    json!({
        "type": "object",
        "additionalProperties": false,
        "required": ["domain", "types", "constants", "predicates", "functions", "derived", "actions", "problem"],
        "properties": {
            "domain": {"type": "string"},
            "types": strings,
            "constants": strings,
            "predicates": strings,
            "functions": strings,
            "derived": {
                "type": "array",
                "items": {
                    "type": "object",
                    "additionalProperties": false,
                    "required": ["signature", "formula"],
                    "properties": {
                        "signature": {"type": "string"},
                        "formula": {"type": "string"}
                    }
                }
            },
            "actions": {
                "type": "array",
                "items": {
                    "type": "object",
                    "additionalProperties": false,
                    "required": ["signature", "description", "preconditions", "effects", "cost"],
                    "properties": {
                        "signature": {"type": "string"},
                        "description": {"type": "string"},
                        "preconditions": strings,
                        "effects": strings,
                        "cost": {"type": ["integer", "string", "null"]}
                    }
                }
            },
            "problem": {
                "type": "object",
                "additionalProperties": false,
                "required": ["name", "objects", "init", "goal", "metric"],
                "properties": {
                    "name": {"type": "string"},
                    "objects": strings,
                    "init": strings,
                    "goal": strings,
                    "metric": {"type": ["string", "null"]}
                }
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::read::{ACTION_KEYS, PROBLEM_KEYS, TOP_KEYS};

    fn keys(v: &Value) -> Vec<String> {
        let mut k: Vec<String> = v["properties"]
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        k.sort();
        k
    }
    fn sorted(k: &[&str]) -> Vec<String> {
        let mut v: Vec<String> = k.iter().map(|s| s.to_string()).collect();
        v.sort();
        v
    }

    #[test]
    fn schema_matches_the_reader() {
        let s = model_schema();
        assert_eq!(keys(&s), sorted(TOP_KEYS));
        assert_eq!(
            keys(&s["properties"]["actions"]["items"]),
            sorted(ACTION_KEYS)
        );
        assert_eq!(keys(&s["properties"]["problem"]), sorted(PROBLEM_KEYS));
        assert_eq!(
            keys(&s["properties"]["derived"]["items"]),
            sorted(crate::model::read::DERIVED_KEYS)
        );
        // Strict structured output: every property is required.
        for obj in [
            &s,
            &s["properties"]["actions"]["items"],
            &s["properties"]["problem"],
            &s["properties"]["derived"]["items"],
        ] {
            let mut req: Vec<String> = obj["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_string())
                .collect();
            req.sort();
            assert_eq!(req, keys(obj));
        }
    }

    #[test]
    fn what_the_schema_allows_reads_cleanly() {
        let text = r#"{"domain": "d", "types": [], "constants": [], "predicates": ["p()"],
          "functions": [], "derived": [],
          "actions": [{"signature": "a", "description": "", "preconditions": [], "effects": ["p"], "cost": null}],
          "problem": {"name": "q", "objects": [], "init": [], "goal": ["p"], "metric": null}}"#;
        let out = crate::model::read_model(text);
        assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
        assert!(out.model.unwrap().is_strips());
    }
}
