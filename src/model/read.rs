//! Reads untrusted JSON text into a `Model`, turning every unreadable part into a diagnostic with its
//! JSON pointer (and column inside the string, or line and column in the text) instead of failing.

use super::extract::extract_json;
use super::read_adl::{effect_entry, function_decl, init_entry, precondition_entry, Entry};
use super::syntax::{self, SyntaxError};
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

pub(super) struct Reader {
    pub(super) diags: Vec<Diagnostic>,
    pub(super) model: Model,
}

pub const TOP_KEYS: &[&str] = &[
    "domain",
    "types",
    "constants",
    "predicates",
    "actions",
    "problem",
    "functions",
    "derived",
];
pub const ACTION_KEYS: &[&str] = &[
    "signature",
    "description",
    "preconditions",
    "effects",
    "cost",
];
pub const PROBLEM_KEYS: &[&str] = &["name", "objects", "init", "goal", "metric"];
pub const DERIVED_KEYS: &[&str] = &["signature", "formula"];
/// `"origin": "pddl"` marks a model imported from PDDL (written by the importer's JSON, not by the
/// LLM: it is not part of the schema).
pub const ORIGIN_KEY: &str = "origin";

/// Reads a model from an already parsed JSON value.
pub fn read_model_value(v: &Value) -> ReadOutcome {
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
    r.model.domain = r.name_field(obj, "", "domain", true);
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
    r.actions(obj);
    r.problem(obj);
    super::resolve::resolve_names(&mut r.model);
    ReadOutcome {
        model: Some(r.model),
        diagnostics: r.diags,
    }
}

pub(super) fn shape(path: &str, what: &str, expected: &str, found: &Value) -> Diagnostic {
    Diagnostic::new(
        Code::WrongShape,
        path,
        format!("{what}, but found {}.", describe(found)),
        format!("Write {expected} at this place, as in the model format."),
    )
}

fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("the boolean {b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {:?}", truncate(s, 40)),
        Value::Array(a) => format!("a list of {} entries", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}...", s.chars().take(n).collect::<String>())
    }
}

pub(super) fn syntax_diag(path: &str, text: &str, what: &str, e: &SyntaxError) -> Diagnostic {
    Diagnostic::new(
        Code::SyntaxError,
        path,
        format!(
            "The entry {:?} cannot be read at column {}: expected {}, found {}.",
            truncate(text, 80),
            e.column,
            e.expected,
            e.found
        ),
        format!("Rewrite it as {what}."),
    )
    .at_column(e.column)
}

impl Reader {
    pub(super) fn unknown_keys(&mut self, obj: &Map<String, Value>, path: &str, known: &[&str]) {
        for k in obj.keys() {
            if !known.contains(&k.as_str()) {
                self.diags.push(Diagnostic::new(
                    Code::UnknownField,
                    format!("{path}/{}", escape(k)),
                    format!("The field '{k}' is not part of the model format and is ignored."),
                    format!("Use only the fields {}.", known.join(", ")),
                ));
            }
        }
    }

    /// A string field that is a name (domain, problem): like `string_field`, and a name with a
    /// control character (which could drive the user's terminal) is a syntax error at its column.
    fn name_field(
        &mut self,
        obj: &Map<String, Value>,
        path: &str,
        key: &str,
        required: bool,
    ) -> String {
        let name = self.string_field(obj, path, key, required);
        if let Some((k, c)) = crate::text::first_control(&name) {
            let e = SyntaxError {
                column: k + 1,
                expected: "a name without control characters".to_string(),
                found: crate::text::describe_control(c),
            };
            let what = format!("a plain name for the field '{key}'");
            self.diags
                .push(syntax_diag(&format!("{path}/{key}"), &name, &what, &e));
        }
        name
    }

    pub(super) fn string_field(
        &mut self,
        obj: &Map<String, Value>,
        path: &str,
        key: &str,
        required: bool,
    ) -> String {
        match obj.get(key) {
            Some(Value::String(s)) => s.trim().to_string(),
            None if !required => String::new(),
            None => {
                self.diags.push(Diagnostic::new(
                    Code::WrongShape,
                    format!("{path}/{key}"),
                    format!("The field '{key}' is missing."),
                    format!("Add the field '{key}' with a string value."),
                ));
                String::new()
            }
            Some(other) => {
                self.diags.push(shape(
                    &format!("{path}/{key}"),
                    &format!("The field '{key}' must be a string"),
                    "a string",
                    other,
                ));
                String::new()
            }
        }
    }

    /// Reads a list of strings with `parse`, recording a diagnostic for each unreadable entry.
    fn list<T>(
        &mut self,
        obj: &Map<String, Value>,
        path: &str,
        key: &str,
        required: bool,
        parse: fn(&str) -> Result<T, SyntaxError>,
        what: &str,
    ) -> Vec<T> {
        self.split_list(
            obj,
            path,
            key,
            required,
            |s| parse(s).map(Entry::<T, ()>::Plain),
            what,
        )
        .0
    }

    /// Reads a list whose entries are plain (kept in order, as `list` does) or beyond STRIPS (kept
    /// in their own list, their source indices recorded with `SourceMap::record_adl`).
    fn split_list<T, U>(
        &mut self,
        obj: &Map<String, Value>,
        path: &str,
        key: &str,
        required: bool,
        parse: impl Fn(&str) -> Result<Entry<T, U>, SyntaxError>,
        what: &str,
    ) -> (Vec<T>, Vec<U>) {
        let list_path = format!("{path}/{key}");
        let items = match obj.get(key) {
            Some(Value::Array(a)) => a,
            None | Some(Value::Null) if !required => return (Vec::new(), Vec::new()),
            None => {
                self.diags.push(Diagnostic::new(
                    Code::WrongShape,
                    list_path,
                    format!("The field '{key}' is missing."),
                    format!("Add the field '{key}' as a list of strings, each {what}."),
                ));
                return (Vec::new(), Vec::new());
            }
            Some(other) => {
                self.diags.push(shape(
                    &list_path,
                    &format!("The field '{key}' must be a list of strings"),
                    &format!("a list of strings, each {what}"),
                    other,
                ));
                return (Vec::new(), Vec::new());
            }
        };
        let mut out = Vec::with_capacity(items.len());
        let mut kept = Vec::with_capacity(items.len());
        let mut adl = Vec::new();
        let mut adl_kept = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let item_path = format!("{list_path}/{i}");
            match item {
                Value::String(s) => match parse(s) {
                    Ok(Entry::Plain(t)) => {
                        out.push(t);
                        kept.push(i);
                    }
                    Ok(Entry::Adl(u)) => {
                        adl.push(u);
                        adl_kept.push(i);
                    }
                    Err(e) => self.diags.push(syntax_diag(&item_path, s, what, &e)),
                },
                other => self.diags.push(shape(
                    &item_path,
                    "Each entry must be a string",
                    what,
                    other,
                )),
            }
        }
        self.model.source_map.record(&list_path, kept);
        self.model.source_map.record_adl(&list_path, adl_kept);
        (out, adl)
    }

    fn actions(&mut self, obj: &Map<String, Value>) {
        let items = match obj.get("actions") {
            Some(Value::Array(a)) => a,
            None => {
                self.diags.push(Diagnostic::new(
                    Code::WrongShape,
                    "/actions",
                    "The field 'actions' is missing.",
                    "Add the field 'actions' as a list of objects with signature, preconditions and effects.",
                ));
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
        for (i, item) in items.iter().enumerate() {
            let path = format!("/actions/{i}");
            let Some(a) = item.as_object() else {
                self.diags.push(shape(
                    &path,
                    "Each action must be an object",
                    "an object with signature, description, preconditions and effects",
                    item,
                ));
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
            let (preconditions, adl_preconditions) = self.split_list(
                a,
                &path,
                "preconditions",
                false,
                precondition_entry,
                "a literal such as \"at(ball, room)\" or a formula such as \"forall(b: BALL): not at(b, room)\"",
            );
            let (effects, adl_effects) = self.split_list(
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
                precondition_formulas: adl_preconditions,
                compound_effects: adl_effects,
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
                self.diags.push(Diagnostic::new(
                    Code::WrongShape,
                    "/problem",
                    "The field 'problem' is missing.",
                    "Add the field 'problem' with name, objects, init and goal.",
                ));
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
        let name = self.name_field(p, "/problem", "name", false);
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
        let (goal, adl_goal) = self.split_list(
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
            goal_formulas: adl_goal,
            numeric_init,
            minimize_total_cost,
        };
    }
}

/// Escapes a key for a JSON pointer (RFC 6901).
fn escape(k: &str) -> String {
    k.replace('~', "~0").replace('/', "~1")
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
