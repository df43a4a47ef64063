//! A deterministic fault injector: from a clean model, copies with one fault each, for every
//! diagnostic code the checks and the reader give whose cause can be written into a model (a
//! misspelled name, a dropped argument, a copy, a missing type, ...), at up to two places.

mod domain;
mod problem;

use pddl_forge::model::{to_json_value, Literal, Model};
use serde_json::Value;
use std::collections::HashSet;

/// One faulty copy: the code its fault should raise, what was done, and the model file (for
/// `invalid-json`, a JSON string holding the broken text).
pub struct Fault {
    pub code: &'static str,
    pub what: String,
    pub doc: Value,
}

/// The model file of a model, without the `origin` (so the paper's rules apply as to an LLM's model).
pub fn file(m: &Model) -> Value {
    let mut v = to_json_value(m);
    if let Some(o) = v.as_object_mut() {
        o.shift_remove("origin");
    }
    v
}

/// Places to inject at among `n`: the first and the middle one.
pub(super) fn picks(n: usize) -> Vec<usize> {
    let mut v = vec![0, n / 2];
    v.retain(|&i| i < n);
    v.dedup();
    v
}

/// Every name of the model, lower-cased.
pub(super) fn taken(m: &Model) -> HashSet<String> {
    let mut s: HashSet<String> = HashSet::new();
    s.extend(m.types.iter().map(|t| t.name.to_lowercase()));
    s.extend(m.predicates.iter().map(|p| p.name.to_lowercase()));
    s.extend(m.functions.iter().map(|p| p.name.to_lowercase()));
    s.extend(m.actions.iter().map(|p| p.name.to_lowercase()));
    s.extend(
        m.constants
            .iter()
            .chain(&m.problem.objects)
            .map(|o| o.name.to_lowercase()),
    );
    s.extend(
        m.actions
            .iter()
            .flat_map(|a| &a.params)
            .map(|p| p.name.to_lowercase()),
    );
    s
}

/// A misspelling at one edit: the second-to-last letter dropped (names of four or more letters),
/// else an `x` added; `None` when that is a name already.
pub(super) fn typo(name: &str, m: &Model) -> Option<String> {
    let c: Vec<char> = name.chars().collect();
    let t = if c.len() >= 4 {
        let mut d = c.clone();
        d.remove(c.len() - 2);
        d.into_iter().collect()
    } else {
        format!("{name}x")
    };
    (!taken(m).contains(&t.to_lowercase())).then_some(t)
}

pub(super) struct Out {
    pub(super) faults: Vec<Fault>,
}

impl Out {
    pub(super) fn model(&mut self, code: &'static str, what: String, m: Model) {
        self.faults.push(Fault {
            code,
            what,
            doc: file(&m),
        });
    }
    pub(super) fn doc(&mut self, code: &'static str, what: String, doc: Value) {
        self.faults.push(Fault { code, what, doc });
    }
}

/// (action, precondition or effect, index) of every plain literal with arguments of the actions.
pub(super) fn action_literals(m: &Model) -> Vec<(usize, bool, usize)> {
    let mut v = Vec::new();
    for (ai, a) in m.actions.iter().enumerate() {
        for j in 0..a.preconditions.len() {
            if !a.preconditions[j].args.is_empty() && !a.preconditions[j].is_equality() {
                v.push((ai, true, j));
            }
        }
        for j in 0..a.effects.len() {
            if !a.effects[j].args.is_empty() && !a.effects[j].is_equality() {
                v.push((ai, false, j));
            }
        }
    }
    v
}

pub(super) fn lit_mut(m: &mut Model, (ai, pre, j): (usize, bool, usize)) -> &mut Literal {
    let a = &mut m.actions[ai];
    if pre {
        &mut a.preconditions[j]
    } else {
        &mut a.effects[j]
    }
}

pub(super) fn lit(m: &Model, (ai, pre, j): (usize, bool, usize)) -> &Literal {
    let a = &m.actions[ai];
    if pre {
        &a.preconditions[j]
    } else {
        &a.effects[j]
    }
}

/// Every single-fault copy of `clean`.
pub fn inject(clean: &Model) -> Vec<Fault> {
    let mut out = Out { faults: Vec::new() };
    domain::references(clean, &mut out);
    domain::types(clean, &mut out);
    domain::copies(clean, &mut out);
    problem::problem(clean, &mut out);
    problem::names(clean, &mut out);
    problem::costs(clean, &mut out);
    problem::reader(clean, &mut out);
    out.faults
}
