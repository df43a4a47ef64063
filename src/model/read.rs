//! Reads untrusted JSON text into a `Model`, turning every unreadable part into a diagnostic with its
//! JSON pointer (and column inside the string, or line and column in the text) instead of failing.

use super::extract::extract_json;
use super::read_adl::{effect_entry, function_decl, init_entry, precondition_entry};
use super::read_fields::{shape, syntax_diag, Reader, ORIGIN_KEY};
pub use super::read_fields::{ACTION_KEYS, DERIVED_KEYS, PROBLEM_KEYS, TOP_KEYS};
use super::syntax;
use super::{Action, Model, ObjectDecl, Problem};
use crate::diagnostic::{Code, Diagnostic};
use serde_json::{Map, Value};

/// Texts longer than this are refused (an LLM stuck in a loop can produce gigabytes).
pub const MAX_MODEL_BYTES: usize = 8 * 1024 * 1024;

/// What reading produced: a model when the text held a JSON object (possibly with unreadable entries
/// skipped), and the diagnostics for everything that could not be read.
#[derive(Clone, Debug, Default)]
pub struct ReadOutcome {
    pub model: Option<Model>,
    pub diagnostics: Vec<Diagnostic>,
}

impl ReadOutcome {
    /// True when the text was read completely, without any error.
    pub fn is_clean(&self) -> bool {
        self.model.is_some() && !crate::diagnostic::has_errors(&self.diagnostics)
    }
}

/// Reads a model from text that may wrap the JSON in a Markdown fence or prose.
pub fn read_model(text: &str) -> ReadOutcome {
    if text.len() > MAX_MODEL_BYTES {
        return failed(Diagnostic::new(
            Code::InvalidJson,
            "",
            format!(
                "The model text is {} bytes long, more than the limit of {MAX_MODEL_BYTES} bytes.",
                text.len()
            ),
            "Write only the JSON model, without repeating it or adding long explanations.",
        ));
    }
    let (offset, json) = extract_json(text);
    if json.trim().is_empty() {
        return failed(Diagnostic::new(
            Code::InvalidJson,
            "",
            "The reply is empty: no JSON model was found.",
            "Answer with the complete JSON model as one JSON object.",
        ));
    }
    match serde_json::from_str::<Value>(json) {
        Ok(v) => read_model_value(&v),
        Err(e) => {
            let (line, col) = shift(text, offset, e.line(), e.column());
            let what = match e.classify() {
                serde_json::error::Category::Eof => {
                    "The JSON model ends before it is complete (it was probably cut off)"
                }
                _ => "The JSON model is not valid JSON",
            };
            failed(
                Diagnostic::new(
                    Code::InvalidJson,
                    "",
                    // serde's own position is inside the extracted JSON; the diagnostic's line and
                    // column are in the reply as written, so only those are given.
                    format!("{what}: {}.", without_position(&e)),
                    "Answer with one complete JSON object: double-quoted keys and strings, commas between entries, no comments, every bracket closed.",
                )
                .at_line_column(line, col),
            )
        }
    }
}

/// serde's message without its " at line L column C" (which counts from the extracted JSON).
fn without_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// Maps a line/column inside the extracted JSON back to the original text.
fn shift(text: &str, offset: usize, line: usize, col: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let base_line = before.matches('\n').count();
    let base_col = before
        .rfind('\n')
        .map(|i| before[i + 1..].chars().count())
        .unwrap_or(before.chars().count());
    if line <= 1 {
        (base_line + 1, base_col + col)
    } else {
        (base_line + line, col)
    }
}

fn failed(d: Diagnostic) -> ReadOutcome {
    ReadOutcome {
        model: None,
        diagnostics: vec![d],
    }
}

/// Reads a model from an already parsed JSON value.
pub fn read_model_value(v: &Value) -> ReadOutcome {
    read_value(v, None)
}

/// [`read_model_value`] of an edit of a model's canonical JSON (what trying a fix reads), where
/// `known(i, item)` gives the action that reading item `i` gives when it is already at hand (the
/// edit left it alone), so that only the items the edit touched are parsed again.
pub fn read_model_value_reusing<'a>(
    v: &Value,
    known: &dyn Fn(usize, &Value) -> Option<&'a Action>,
) -> ReadOutcome {
    read_value(v, Some(known))
}

/// The actions already read, by index and item.
type Reuse<'r, 'a> = Option<&'r dyn Fn(usize, &Value) -> Option<&'a Action>>;

fn read_value(v: &Value, reuse: Reuse) -> ReadOutcome {
    let Some(obj) = v.as_object() else {
        return failed(shape(
            "",
            "The model must be a JSON object",
            "an object with the keys domain, types, constants, predicates, actions and problem",
            v,
        ));
    };
    let mut r = Reader {
        diags: Vec::new(),
        model: Model::default(),
    };
    r.unknown_keys(obj, "", &[TOP_KEYS, &[ORIGIN_KEY]].concat());
    r.origin(obj);
    let domain = r.string_field(obj, "", "domain", true);
    r.model.domain = r.plain_name(domain, "", "domain");
    r.model.types = r.list(
        obj,
        "",
        "types",
        true,
        syntax::parse_type_decl,
        "a type such as \"BALL\" or \"SMALL_BALL: BALL\"",
    );
    r.model.constants = r.list(
        obj,
        "",
        "constants",
        false,
        syntax::parse_object_decl,
        "a constant such as \"kitchen: ROOM\"",
    );
    r.model.predicates = r.list(
        obj,
        "",
        "predicates",
        true,
        syntax::parse_predicate_decl,
        "a predicate such as \"at(ball: BALL, room: ROOM)\"",
    );
    r.model.functions = r.list(
        obj,
        "",
        "functions",
        false,
        function_decl,
        "a numeric function such as \"road_length(from: LOCATION, to: LOCATION)\"",
    );
    r.derived(obj);
    r.actions(obj, reuse);
    r.problem(obj);
    super::resolve::resolve_names(&mut r.model);
    ReadOutcome {
        model: Some(r.model),
        diagnostics: r.diags,
    }
}

impl Reader {
    fn actions(&mut self, obj: &Map<String, Value>, reuse: Reuse) {
        let items = match obj.get("actions") {
            Some(Value::Array(a)) => a,
            None => {
                let add = "Add the field 'actions' as a list of objects with signature, preconditions and effects.";
                self.missing("/actions".into(), "actions", add);
                return;
            }
            Some(other) => {
                self.diags.push(shape(
                    "/actions",
                    "The field 'actions' must be a list",
                    "a list of action objects",
                    other,
                ));
                return;
            }
        };
        let mut kept = Vec::new();
        let each = "Each action must be an object";
        let expected = "an object with signature, description, preconditions and effects";
        for (i, item) in items.iter().enumerate() {
            if let Some(a) = reuse.and_then(|known| known(i, item)) {
                self.model.actions.push(a.clone());
                kept.push(i);
                continue;
            }
            let path = format!("/actions/{i}");
            let Some(a) = self.object(&path, item, each, expected) else {
                continue;
            };
            self.unknown_keys(a, &path, ACTION_KEYS);
            let sig_path = format!("{path}/signature");
            let sig = match a.get("signature") {
                Some(Value::String(s)) => match syntax::parse_signature(s) {
                    Ok(sig) => sig,
                    Err(e) => {
                        self.diags.push(syntax_diag(
                            &sig_path,
                            s,
                            "a signature such as \"pick(ball: BALL, room: ROOM)\"",
                            &e,
                        ));
                        continue;
                    }
                },
                None => {
                    self.diags.push(Diagnostic::new(
                        Code::WrongShape,
                        sig_path,
                        "The action has no 'signature'.",
                        "Add a signature such as \"pick(ball: BALL, room: ROOM)\".",
                    ));
                    continue;
                }
                Some(other) => {
                    self.diags.push(shape(
                        &sig_path,
                        "The signature must be a string",
                        "a signature string",
                        other,
                    ));
                    continue;
                }
            };
            let description = match a.get("description") {
                Some(Value::String(s)) => Some(s.clone()),
                _ => None,
            };
            let (preconditions, precondition_formulas) = self.split_list(
                a,
                &path,
                "preconditions",
                false,
                precondition_entry,
                "a literal such as \"at(ball, room)\" or a formula such as \"forall(b: BALL): not at(b, room)\"",
            );
            let (effects, compound_effects) = self.split_list(
                a,
                &path,
                "effects",
                true,
                effect_entry,
                "a literal such as \"not free(gripper)\" or an effect such as \"forall(b: BALL): when(at(b, room)): not at(b, room)\"",
            );
            let cost = self.cost(a, &path);
            self.model.actions.push(Action {
                name: sig.name,
                params: sig.params,
                description,
                preconditions,
                effects,
                precondition_formulas,
                compound_effects,
                cost,
            });
            kept.push(i);
        }
        self.model.source_map.record("/actions", kept);
    }

    fn problem(&mut self, obj: &Map<String, Value>) {
        let p = match obj.get("problem") {
            Some(Value::Object(p)) => p,
            None => {
                let add = "Add the field 'problem' with name, objects, init and goal.";
                self.missing("/problem".into(), "problem", add);
                return;
            }
            Some(other) => {
                self.diags.push(shape(
                    "/problem",
                    "The field 'problem' must be an object",
                    "an object with name, objects, init and goal",
                    other,
                ));
                return;
            }
        };
        self.unknown_keys(p, "/problem", PROBLEM_KEYS);
        let name = self.string_field(p, "/problem", "name", false);
        let name = self.plain_name(name, "/problem", "name");
        let objects: Vec<ObjectDecl> = self.list(
            p,
            "/problem",
            "objects",
            true,
            syntax::parse_object_decl,
            "an object such as \"ball1: BALL\"",
        );
        let (init, numeric_init) = self.split_list(
            p,
            "/problem",
            "init",
            true,
            init_entry,
            "a ground literal such as \"at(ball1, rooma)\" or a value such as \"road_length(a, b) = 7\"",
        );
        let (goal, goal_formulas) = self.split_list(
            p,
            "/problem",
            "goal",
            true,
            precondition_entry,
            "a ground literal such as \"at(ball1, rooma)\" or a formula such as \"forall(b: BALL): at(b, roomb)\"",
        );
        let minimize_total_cost = self.metric(p);
        self.model.problem = Problem {
            name,
            objects,
            init,
            goal,
            goal_formulas,
            numeric_init,
            minimize_total_cost,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Code;

    const GRIPPER: &str = r#"{
      "domain": "gripper",
      "types": ["ROOM", "BALL", "GRIPPER"],
      "constants": [],
      "predicates": ["at_robby(room: ROOM)", "at(ball: BALL, room: ROOM)", "free(gripper: GRIPPER)"],
      "actions": [
        {"signature": "pick(ball: BALL, room: ROOM, gripper: GRIPPER)",
         "preconditions": ["at(ball, room)", "at_robby(room)", "free(gripper)"],
         "effects": ["not at(ball, room)", "not free(gripper)"]}
      ],
      "problem": {"name": "p", "objects": ["rooma: ROOM", "ball1: BALL", "left: GRIPPER"],
                  "init": ["at_robby(rooma)", "at(ball1, rooma)", "free(left)"], "goal": ["not at(ball1, rooma)"]}
    }"#;

    #[test]
    fn reads_a_clean_model() {
        let out = read_model(GRIPPER);
        assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
        let m = out.model.unwrap();
        assert_eq!(m.actions[0].params.len(), 3);
        assert_eq!(m.problem.objects.len(), 3);
    }

    #[test]
    fn reads_inside_a_fence_with_prose() {
        let text = format!("Here is the model:\n```json\n{GRIPPER}\n```\nLet me know.");
        assert!(read_model(&text).is_clean());
    }

    #[test]
    fn invalid_json_has_line_and_column() {
        let text = "Model:\n```json\n{\"domain\": \"x\",\n \"types\": [\"A\" \"B\"]}\n```";
        let out = read_model(text);
        assert!(out.model.is_none());
        let d = &out.diagnostics[0];
        assert_eq!(d.code, Code::InvalidJson);
        assert_eq!(d.line, Some(4));
        assert!(d.column.is_some());
    }

    #[test]
    fn truncated_json_says_so() {
        let out = read_model(&GRIPPER[..200]);
        assert!(
            out.diagnostics[0].message.contains("cut off"),
            "{}",
            out.diagnostics[0].message
        );
    }

    #[test]
    fn names_with_control_characters_are_refused_with_their_place() {
        for seq in [
            "\\u001b",
            "\\u0007",
            "\\u001b]52;c;aGk=\\u0007",
            "\\u001b]0;title\\u0007",
            "\\u001b[2J",
            "\\u009b",
        ] {
            let text = GRIPPER
                .replacen("\"gripper\"", &format!("\"grip{seq}per\""), 1)
                .replacen("\"pick(", &format!("\"pi{seq}ck("), 1);
            let out = read_model(&text);
            let at = |path: &str| {
                out.diagnostics
                    .iter()
                    .find(|d| d.path == path && d.code == Code::SyntaxError)
                    .unwrap_or_else(|| {
                        panic!("{seq}: no syntax error at {path}: {:?}", out.diagnostics)
                    })
            };
            assert_eq!(at("/domain").column, Some(5), "{seq}");
            assert_eq!(at("/actions/0/signature").column, Some(3), "{seq}");
            for d in &out.diagnostics {
                assert!(
                    !d.message.chars().any(crate::text::is_control),
                    "{}",
                    d.message
                );
            }
        }
    }

    #[test]
    fn unreadable_entries_keep_source_paths() {
        let text = GRIPPER.replace(
            "\"at(ball, room)\", \"at_robby(room)\"",
            "\"at(ball room)\", \"at_robby(room)\"",
        );
        let out = read_model(&text);
        let d = &out.diagnostics[0];
        assert_eq!(d.code, Code::SyntaxError);
        assert_eq!(d.path, "/actions/0/preconditions/0");
        assert_eq!(d.column, Some(9));
        let m = out.model.unwrap();
        assert_eq!(m.actions[0].preconditions.len(), 2);
        assert_eq!(
            m.literal_pointer(0, "preconditions", 0),
            "/actions/0/preconditions/1"
        );
    }

    #[test]
    fn wrong_shapes_are_reported_not_fatal() {
        let out = read_model(
            r#"{"domain": 3, "types": "ROOM", "predicates": [], "actions": [1], "problem": []}"#,
        );
        let codes: Vec<_> = out
            .diagnostics
            .iter()
            .map(|d| (d.code, d.path.as_str()))
            .collect();
        assert!(codes.contains(&(Code::WrongShape, "/domain")));
        assert!(codes.contains(&(Code::WrongShape, "/types")));
        assert!(codes.contains(&(Code::WrongShape, "/actions/0")));
        assert!(codes.contains(&(Code::WrongShape, "/problem")));
        assert!(read_model("[1, 2]").model.is_none());
        assert!(read_model("").model.is_none());
        assert!(read_model("null").model.is_none());
    }
}
