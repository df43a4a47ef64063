//! Fixes for the fields of the JSON an author misspelled, added or wrote in the wrong shape: the
//! field moved to the known name nearest its own, or removed; one string where a list of strings
//! belongs put in a list, and the reverse; a missing list added empty.

use super::nearest::nearest;
use crate::diagnostic::{Applicability, Code, Diagnostic, Fix};
use crate::model::read::{ACTION_KEYS, DERIVED_KEYS, PROBLEM_KEYS, TOP_KEYS};
use crate::patch::{escape, Op};
use serde_json::Value;

/// Fills in the fixes of the reader's unknown-field findings, on the JSON as written.
pub fn propose_for_reader(source: &Value, diags: &mut [Diagnostic]) {
    for d in diags.iter_mut() {
        match d.code {
            Code::UnknownField => d.fixes = unknown_field(source, &d.path),
            Code::WrongShape => d.fixes = wrong_shape(source, d),
            _ => {}
        }
    }
}

fn wrong_shape(source: &Value, d: &Diagnostic) -> Vec<Fix> {
    let wants_list = d.suggestion.contains("a list of strings");
    let wants_string = d.suggestion.starts_with("Write a string");
    let fix = |title: &str, op: Op| vec![Fix::new(title, Applicability::Machine, vec![op])];
    match source.pointer(&d.path) {
        Some(Value::String(s)) if wants_list => fix(
            "Put the string in a list",
            Op::replace(d.path.clone(), Value::Array(vec![Value::String(s.clone())])),
        ),
        Some(Value::Array(a)) if wants_string && a.len() == 1 && a[0].is_string() => fix(
            "Write the one string without the list",
            Op::replace(d.path.clone(), a[0].clone()),
        ),
        None if wants_list => fix(
            "Add the field as an empty list",
            Op::add(d.path.clone(), Value::Array(Vec::new())),
        ),
        _ => Vec::new(),
    }
}

fn unknown_field(source: &Value, pointer: &str) -> Vec<Fix> {
    let Some((parent, key)) = pointer.rsplit_once('/') else {
        return Vec::new();
    };
    let key = key.replace("~1", "/").replace("~0", "~");
    let depth: Vec<&str> = parent.split('/').skip(1).collect();
    let known: &[&str] = match depth.as_slice() {
        [] => TOP_KEYS,
        ["problem"] => PROBLEM_KEYS,
        ["actions", _] => ACTION_KEYS,
        ["derived", _] => DERIVED_KEYS,
        _ => return Vec::new(),
    };
    let Some(obj) = source.pointer(parent).and_then(Value::as_object) else {
        return Vec::new();
    };
    let free = known.iter().copied().filter(|k| !obj.contains_key(*k));
    let near = nearest(&key, free, 2);
    let mut out: Vec<Fix> = near
        .iter()
        .map(|k| {
            Fix::new(
                format!("Rename the field '{key}' to '{k}'"),
                if near.len() == 1 {
                    Applicability::Machine
                } else {
                    Applicability::Maybe
                },
                vec![Op::move_to(pointer, format!("{parent}/{}", escape(k)))],
            )
        })
        .collect();
    out.push(Fix::new(
        format!("Remove the field '{key}'"),
        Applicability::Maybe,
        vec![Op::remove(pointer)],
    ));
    out
}
