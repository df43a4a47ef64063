//! Trying a fix: applying its patch to the model's JSON and reading the result back. On a model's
//! canonical JSON the patched document writes out only the actions the patch touches, and reading
//! it takes every other action from the model as it is, so trying a fix costs the checks and not a
//! copy and a parse of the whole model.

use crate::model::{read_model_value, read_model_value_reusing, Action, Model, ReadOutcome};
use crate::patch::{self, Op};
use serde_json::Value;
use std::collections::BTreeSet;

/// How a patch is applied to the model's document and the result read back.
pub(crate) trait Trier {
    type Doc;
    /// The patched document, or `None` when the patch does not apply.
    fn apply(&self, ops: &[Op]) -> Option<Self::Doc>;
    /// What reading the patched document gives.
    fn read(&self, doc: Self::Doc) -> ReadOutcome;
}

/// Fixes tried on the JSON as written.
pub(crate) struct AsWritten<'v>(pub &'v Value);

impl Trier for AsWritten<'_> {
    type Doc = Value;
    fn apply(&self, ops: &[Op]) -> Option<Value> {
        let mut doc = self.0.clone();
        patch::apply(&mut doc, ops).ok()?;
        Some(doc)
    }
    fn read(&self, doc: Value) -> ReadOutcome {
        read_model_value(&doc)
    }
}

/// Fixes tried on the canonical JSON of a model whose pointers are the canonical ones.
pub(crate) struct Canonical<'m> {
    model: &'m Model,
    /// The canonical JSON with `null` in place of every action.
    skeleton: Value,
}

impl<'m> Canonical<'m> {
    pub fn new(model: &'m Model) -> Canonical<'m> {
        Canonical {
            model,
            skeleton: crate::model::write::to_json_value_sparse(model, |_| false),
        }
    }
}

/// A patched document and the actions written out in it before the patch (`None`: all of them).
pub(crate) struct Patched {
    doc: Value,
    written: Option<BTreeSet<usize>>,
}

impl Trier for Canonical<'_> {
    type Doc = Patched;
    fn apply(&self, ops: &[Op]) -> Option<Patched> {
        let written = touched_actions(ops);
        let mut doc = match &written {
            Some(touched) => {
                let mut doc = self.skeleton.clone();
                if let Some(items) = doc.get_mut("actions").and_then(Value::as_array_mut) {
                    for &i in touched {
                        if let (Some(item), Some(a)) = (items.get_mut(i), self.model.actions.get(i))
                        {
                            *item = crate::model::write::action_value(a);
                        }
                    }
                }
                doc
            }
            None => crate::model::to_json_value(self.model),
        };
        patch::apply(&mut doc, ops).ok()?;
        Some(Patched { doc, written })
    }
    fn read(&self, p: Patched) -> ReadOutcome {
        let Some(written) = p.written else {
            return read_model_value(&p.doc);
        };
        let known = |i: usize, item: &Value| -> Option<&Action> {
            if item.is_null() && !written.contains(&i) {
                self.model.actions.get(i)
            } else {
                None
            }
        };
        read_model_value_reusing(&p.doc, &known)
    }
}

/// The indices of the actions a patch reads or writes inside of, when it keeps every action at its
/// index; `None` when it adds, removes or moves a whole action or replaces the list or the document.
fn touched_actions(ops: &[Op]) -> Option<BTreeSet<usize>> {
    let mut touched = BTreeSet::new();
    for op in ops {
        let from = match op {
            Op::Move { from, .. } => Some(from.as_str()),
            _ => None,
        };
        for (pointer, is_target) in [(op.path(), true), (from.unwrap_or(""), false)] {
            if pointer.is_empty() {
                if is_target {
                    return None;
                }
                continue;
            }
            let Some(rest) = pointer.strip_prefix("/actions") else {
                continue;
            };
            let Some(rest) = rest.strip_prefix('/') else {
                if rest.is_empty() {
                    return None;
                }
                continue;
            };
            let (token, deeper) = match rest.split_once('/') {
                Some((t, _)) => (t, true),
                None => (rest, false),
            };
            let whole_replaced = matches!(op, Op::Replace { .. }) && is_target;
            match token.parse::<usize>() {
                Ok(i) if deeper || whole_replaced => {
                    touched.insert(i);
                }
                _ => return None,
            }
        }
    }
    Some(touched)
}

#[cfg(test)]
mod tests {
    use super::touched_actions;
    use crate::patch::Op;

    #[test]
    fn a_patch_inside_actions_touches_those_actions() {
        let ops = [
            Op::replace("/actions/3/preconditions/0", "p(x)"),
            Op::remove("/actions/7/effects/1"),
            Op::replace("/actions/9", serde_json::json!({})),
            Op::add("/problem/goal/-", "q(a)"),
            Op::move_to("/actions/1/effects/0", "/actions/2/effects/0"),
        ];
        let t = touched_actions(&ops).unwrap();
        assert_eq!(t.into_iter().collect::<Vec<_>>(), vec![1, 2, 3, 7, 9]);
    }

    #[test]
    fn a_patch_that_shifts_actions_writes_them_all() {
        for op in [
            Op::remove("/actions/3"),
            Op::add("/actions/-", serde_json::json!({})),
            Op::add("/actions/0", serde_json::json!({})),
            Op::replace("/actions", serde_json::json!([])),
            Op::replace("", serde_json::json!({})),
            Op::move_to("/actions/2", "/actions/0"),
        ] {
            assert_eq!(touched_actions(std::slice::from_ref(&op)), None, "{op:?}");
        }
        assert!(touched_actions(&[Op::replace("/actionsx/1", 1)]).is_some());
    }
}
