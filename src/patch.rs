//! JSON Patch (RFC 6902) as data and its application: `add`, `remove`, `replace` and `move` on JSON
//! pointers (RFC 6901), applied all or nothing, every failure naming the pointer it could not use.
//!
//! An operation may carry a `placeholder` member (RFC 6902 lets an operation hold members it does not
//! define; they are ignored when applying): its value was made up and only a human knows the right
//! one, and the member says what to put there.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// One operation of a patch.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "lowercase")]
pub enum Op {
    Add {
        path: String,
        value: Value,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        placeholder: Option<String>,
    },
    Remove {
        path: String,
    },
    Replace {
        path: String,
        value: Value,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        placeholder: Option<String>,
    },
    Move {
        from: String,
        path: String,
    },
}

impl Op {
    pub fn add(path: impl Into<String>, value: impl Into<Value>) -> Op {
        Op::Add {
            path: path.into(),
            value: value.into(),
            placeholder: None,
        }
    }
    pub fn remove(path: impl Into<String>) -> Op {
        Op::Remove { path: path.into() }
    }
    pub fn replace(path: impl Into<String>, value: impl Into<Value>) -> Op {
        Op::Replace {
            path: path.into(),
            value: value.into(),
            placeholder: None,
        }
    }
    pub fn move_to(from: impl Into<String>, path: impl Into<String>) -> Op {
        Op::Move {
            from: from.into(),
            path: path.into(),
        }
    }
    /// Marks the value as made up: `what` says what the human must put there.
    pub fn placeholder(mut self, what: impl Into<String>) -> Op {
        if let Op::Add { placeholder, .. } | Op::Replace { placeholder, .. } = &mut self {
            *placeholder = Some(what.into());
        }
        self
    }
    /// The pointer the operation writes or removes.
    pub fn path(&self) -> &str {
        match self {
            Op::Add { path, .. }
            | Op::Remove { path }
            | Op::Replace { path, .. }
            | Op::Move { path, .. } => path,
        }
    }
    /// True when the value is a placeholder only a human can fill.
    pub fn is_placeholder(&self) -> bool {
        matches!(
            self,
            Op::Add {
                placeholder: Some(_),
                ..
            } | Op::Replace {
                placeholder: Some(_),
                ..
            }
        )
    }
}

/// Why a patch could not be applied; every variant names the pointer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PatchError {
    #[error("`{0}` is not a JSON pointer (it must be empty or start with `/`)")]
    BadPointer(String),
    #[error("`{0}` points at nothing in the document")]
    Missing(String),
    #[error("`{0}`: the index is not a number in range of its list")]
    BadIndex(String),
    #[error("`{0}` points into a value that is neither an object nor a list")]
    NotAContainer(String),
    #[error("cannot move `{from}` into itself at `{path}`")]
    MoveIntoItself { from: String, path: String },
}

/// Whether `after` agrees with `ops` applied to `before`: the patch applies, and at each pointer it
/// touches (each operation's `path`, and a move's `from`) the patched document holds the value
/// `after` holds there (or both hold none). How a review tells that a proposal took a hint.
pub fn reaches(before: &Value, after: &Value, ops: &[Op]) -> bool {
    agreement(before, after, ops).is_some_and(|(agree, of)| agree == of)
}

/// At how many of the pointers `ops` touch `after` holds what `ops` applied to `before` holds, and
/// of how many (`None`: the patch does not apply to `before`). See [`reaches`].
pub fn agreement(before: &Value, after: &Value, ops: &[Op]) -> Option<(usize, usize)> {
    let mut patched = before.clone();
    apply(&mut patched, ops).ok()?;
    // `-` (the end of a list) names the element added there: the patched list's last.
    let resolved = |p: &str| match p.strip_suffix("/-") {
        Some(list) => {
            let n = patched
                .pointer(list)
                .and_then(Value::as_array)
                .map_or(0, Vec::len);
            format!("{list}/{}", n.saturating_sub(1))
        }
        None => p.to_string(),
    };
    let mut touched: Vec<String> = Vec::new();
    for op in ops {
        if let Op::Move { from, .. } = op {
            touched.push(resolved(from));
        }
        touched.push(resolved(op.path()));
    }
    touched.sort();
    touched.dedup();
    let agree = touched
        .iter()
        .filter(|p| patched.pointer(p) == after.pointer(p))
        .count();
    Some((agree, touched.len()))
}

/// Applies `ops` in order to `doc`. All or nothing: on an error `doc` is left as it was.
pub fn apply(doc: &mut Value, ops: &[Op]) -> Result<(), PatchError> {
    let mut work = doc.clone();
    for op in ops {
        apply_one(&mut work, op)?;
    }
    *doc = work;
    Ok(())
}

fn apply_one(doc: &mut Value, op: &Op) -> Result<(), PatchError> {
    match op {
        Op::Add { path, value, .. } => add(doc, path, value.clone()),
        Op::Remove { path } => remove(doc, path).map(drop),
        Op::Replace { path, value, .. } => {
            let slot = lookup_mut(doc, path)?;
            *slot = value.clone();
            Ok(())
        }
        Op::Move { from, path } => {
            if path.starts_with(&format!("{from}/")) {
                return Err(PatchError::MoveIntoItself {
                    from: from.clone(),
                    path: path.clone(),
                });
            }
            if from == path {
                return lookup_mut(doc, from).map(drop);
            }
            let v = remove(doc, from)?;
            add(doc, path, v)
        }
    }
}

/// The reference tokens of a pointer, unescaped (`~1` is `/`, `~0` is `~`).
fn tokens(pointer: &str) -> Result<Vec<String>, PatchError> {
    if pointer.is_empty() {
        return Ok(Vec::new());
    }
    let Some(rest) = pointer.strip_prefix('/') else {
        return Err(PatchError::BadPointer(pointer.to_string()));
    };
    Ok(rest
        .split('/')
        .map(|t| t.replace("~1", "/").replace("~0", "~"))
        .collect())
}

/// Escapes one reference token for a pointer.
pub fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

fn index(token: &str, len: usize, pointer: &str) -> Result<usize, PatchError> {
    let ok = !token.is_empty()
        && token.bytes().all(|b| b.is_ascii_digit())
        && (token == "0" || !token.starts_with('0'));
    match token.parse::<usize>() {
        Ok(i) if ok && i < len => Ok(i),
        _ => Err(PatchError::BadIndex(pointer.to_string())),
    }
}

fn lookup_mut<'a>(doc: &'a mut Value, pointer: &str) -> Result<&'a mut Value, PatchError> {
    let mut cur = doc;
    for t in tokens(pointer)? {
        cur = match cur {
            Value::Object(o) => o
                .get_mut(&t)
                .ok_or_else(|| PatchError::Missing(pointer.to_string()))?,
            Value::Array(a) => {
                let i = index(&t, a.len(), pointer)?;
                &mut a[i]
            }
            _ => return Err(PatchError::NotAContainer(pointer.to_string())),
        };
    }
    Ok(cur)
}

/// The parent of the value at `pointer` and the last token.
fn parent<'a>(doc: &'a mut Value, pointer: &str) -> Result<(&'a mut Value, String), PatchError> {
    let mut toks = tokens(pointer)?;
    let last = toks
        .pop()
        .ok_or_else(|| PatchError::Missing(pointer.to_string()))?;
    let parent_ptr: String = toks.iter().map(|t| format!("/{}", escape(t))).collect();
    let p = lookup_mut(doc, &parent_ptr).map_err(|_| PatchError::Missing(pointer.to_string()))?;
    Ok((p, last))
}

fn add(doc: &mut Value, pointer: &str, value: Value) -> Result<(), PatchError> {
    if pointer.is_empty() {
        *doc = value;
        return Ok(());
    }
    let (p, last) = parent(doc, pointer)?;
    match p {
        Value::Object(o) => {
            o.insert(last, value);
            Ok(())
        }
        Value::Array(a) => {
            let i = if last == "-" {
                a.len()
            } else {
                index(&last, a.len() + 1, pointer)?
            };
            a.insert(i, value);
            Ok(())
        }
        _ => Err(PatchError::NotAContainer(pointer.to_string())),
    }
}

fn remove(doc: &mut Value, pointer: &str) -> Result<Value, PatchError> {
    let (p, last) = parent(doc, pointer)?;
    match p {
        Value::Object(o) => o
            .shift_remove(&last)
            .ok_or_else(|| PatchError::Missing(pointer.to_string())),
        Value::Array(a) => {
            let i = index(&last, a.len(), pointer)?;
            Ok(a.remove(i))
        }
        _ => Err(PatchError::NotAContainer(pointer.to_string())),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_document_reaches_a_patch_where_it_holds_the_patched_values() {
        use super::{reaches, Op};
        let before = serde_json::json!({"a": ["x", "y"], "b": 1, "c": {"d": 2}});
        let after = serde_json::json!({"a": ["x", "z", "w"], "b": 1, "e": 2, "other": true});
        // Each pointer the patch touches holds what the patched document holds; the rest may differ.
        assert!(reaches(&before, &after, &[Op::replace("/a/1", "z")]));
        assert!(reaches(
            &before,
            &after,
            &[Op::add("/a/-", "w"), Op::replace("/a/1", "z")]
        ));
        assert!(reaches(&before, &after, &[Op::move_to("/c/d", "/e")]));
        assert!(reaches(&before, &after, &[Op::remove("/c")]));
        // A value the proposal does not hold, a patch that does not apply: not reached.
        assert!(!reaches(&before, &after, &[Op::replace("/a/1", "q")]));
        assert!(!reaches(&before, &after, &[Op::remove("/b")]));
        assert!(!reaches(&before, &after, &[Op::add("/a/-", "v")]));
        assert!(!reaches(&before, &after, &[Op::remove("/nothing")]));
        // Partly: one pointer of two holds the patched value.
        let two = [Op::replace("/a/1", "z"), Op::replace("/b", 5)];
        assert_eq!(super::agreement(&before, &after, &two), Some((1, 2)));
        assert_eq!(
            super::agreement(&before, &after, &[Op::remove("/nothing")]),
            None
        );
    }

    use super::*;
    use serde_json::json;

    #[test]
    fn the_four_operations_follow_rfc_6902() {
        let mut d = json!({"a": [1, 2, 3], "b": {"c": "x"}, "k/~": 0});
        let ops = vec![
            Op::add("/a/1", 9),
            Op::add("/a/-", 4),
            Op::remove("/a/0"),
            Op::replace("/b/c", "y"),
            Op::move_to("/b/c", "/d"),
            Op::replace("/k~1~0", 1),
        ];
        apply(&mut d, &ops).unwrap();
        assert_eq!(d, json!({"a": [9, 2, 3, 4], "b": {}, "k/~": 1, "d": "y"}));
    }

    #[test]
    fn a_failing_operation_leaves_the_document_and_names_the_pointer() {
        let mut d = json!({"a": [1]});
        let before = d.clone();
        let err = apply(&mut d, &[Op::remove("/a/0"), Op::remove("/a/0")]).unwrap_err();
        assert_eq!(err, PatchError::BadIndex("/a/0".into()));
        assert_eq!(d, before);
        assert!(apply(&mut d, &[Op::replace("/z", 1)])
            .unwrap_err()
            .to_string()
            .contains("`/z`"));
        assert_eq!(
            apply(&mut d, &[Op::add("a", 1)]).unwrap_err(),
            PatchError::BadPointer("a".into())
        );
        assert_eq!(
            apply(&mut d, &[Op::add("/a/01", 1)]).unwrap_err(),
            PatchError::BadIndex("/a/01".into())
        );
        assert!(matches!(
            apply(&mut d, &[Op::move_to("/a", "/a/0")]).unwrap_err(),
            PatchError::MoveIntoItself { .. }
        ));
    }

    #[test]
    fn operations_read_and_write_as_rfc_6902_json() {
        let ops = vec![
            Op::replace("/x", "T").placeholder("a type"),
            Op::move_to("/a", "/b"),
        ];
        let text = serde_json::to_string(&ops).unwrap();
        assert_eq!(
            text,
            r#"[{"op":"replace","path":"/x","value":"T","placeholder":"a type"},{"op":"move","from":"/a","path":"/b"}]"#
        );
        let back: Vec<Op> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, ops);
        assert!(back[0].is_placeholder());
    }
}
