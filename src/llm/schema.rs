//! The JSON Schema of the model format, sent to providers that support schema-constrained output
//! (OpenAI `response_format: json_schema`, llama.cpp `json_schema`, Ollama `format`). Kept in sync with
//! the reader: a test compares its keys with the keys `model::read` accepts.

use serde_json::{json, Value};

/// The schema of the whole model. Strings inside stay free-form (signatures and literals are checked
/// by the reader and the consistency checks, which give far better feedback than a regex could).
pub fn model_schema() -> Value {
    let strings = json!({"type": "array", "items": {"type": "string"}});
    json!({
        "type": "object",
        "additionalProperties": false,
        "required": ["domain", "types", "constants", "predicates", "actions", "problem"],
        "properties": {
            "domain": {"type": "string"},
            "types": strings,
            "constants": strings,
            "predicates": strings,
            "actions": {
                "type": "array",
                "items": {
                    "type": "object",
                    "additionalProperties": false,
                    "required": ["signature", "description", "preconditions", "effects"],
                    "properties": {
                        "signature": {"type": "string"},
                        "description": {"type": "string"},
                        "preconditions": strings,
                        "effects": strings
                    }
                }
            },
            "problem": {
                "type": "object",
                "additionalProperties": false,
                "required": ["name", "objects", "init", "goal"],
                "properties": {
                    "name": {"type": "string"},
                    "objects": strings,
                    "init": strings,
                    "goal": strings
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
    }
}
