//! The reader's tools for the JSON fields: the `Reader` that collects the model and its
//! diagnostics, the field and list readers every part of the model is read with, and the
//! diagnostics for a wrong shape or an unreadable string. The model's keys are listed here.

use super::syntax::SyntaxError;
use super::Model;
use crate::diagnostic::{Code, Diagnostic};
use serde_json::{Map, Value};

/// A list entry: a plain literal, or something beyond STRIPS.
pub(super) enum Entry<A, B> {
    Plain(A),
    Beyond(B),
}

/// Reads a model part by part, collecting a diagnostic for every part it cannot read.
pub(super) struct Reader {
    pub(super) diags: Vec<Diagnostic>,
    pub(super) model: Model,
}

/// The keys of the model object.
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
/// The keys of an action object.
pub const ACTION_KEYS: &[&str] = &[
    "signature",
    "description",
    "preconditions",
    "effects",
    "cost",
];
/// The keys of the problem object.
pub const PROBLEM_KEYS: &[&str] = &["name", "objects", "init", "goal", "metric"];
/// The keys of a derived rule's object.
pub const DERIVED_KEYS: &[&str] = &["signature", "formula"];
/// `"origin": "pddl"` marks a model imported from PDDL (written by the importer's JSON, not by the
/// LLM: it is not part of the schema).
pub const ORIGIN_KEY: &str = "origin";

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
    /// A field the model must have is absent: wrong-shape at its place, saying what to add.
    pub(super) fn missing(&mut self, path: String, key: &str, add: impl Into<String>) {
        self.diags.push(Diagnostic::new(
            Code::WrongShape,
            path,
            format!("The field '{key}' is missing."),
            add,
        ));
    }

    /// An entry of a list of objects (actions, derived rules) at `path`; any other value is
    /// reported as not being `each` (`expected`: what to write there).
    pub(super) fn object<'v>(
        &mut self,
        path: &str,
        item: &'v Value,
        each: &str,
        expected: &str,
    ) -> Option<&'v Map<String, Value>> {
        let o = item.as_object();
        if o.is_none() {
            self.diags.push(shape(path, each, expected, item));
        }
        o
    }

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

    /// The value of a string field that is a name (domain, problem), as read by `string_field`: a
    /// name with a control character (which could drive the user's terminal) is a syntax error at
    /// its column.
    pub(super) fn plain_name(&mut self, name: String, path: &str, key: &str) -> String {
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
                let add = format!("Add the field '{key}' with a string value.");
                self.missing(format!("{path}/{key}"), key, add);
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
    pub(super) fn list<T>(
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
    /// in their own list, their source indices recorded with `SourceMap::record_formulas`).
    pub(super) fn split_list<T, U>(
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
                let add = format!("Add the field '{key}' as a list of strings, each {what}.");
                self.missing(list_path, key, add);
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
        let mut beyond = Vec::new();
        let mut beyond_kept = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let item_path = format!("{list_path}/{i}");
            match item {
                Value::String(s) => match parse(s) {
                    Ok(Entry::Plain(t)) => {
                        out.push(t);
                        kept.push(i);
                    }
                    Ok(Entry::Beyond(u)) => {
                        beyond.push(u);
                        beyond_kept.push(i);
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
        self.model
            .source_map
            .record_formulas(&list_path, beyond_kept);
        (out, beyond)
    }
}

/// Escapes a key for a JSON pointer (RFC 6901).
fn escape(k: &str) -> String {
    k.replace('~', "~0").replace('/', "~1")
}
