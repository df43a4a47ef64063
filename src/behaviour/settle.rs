//! What the proposed alignment leaves, settled: a `--align` file read against both models, names
//! without a counterpart told from names left unaligned (the comparison then cannot be made).

use super::align::{norm, objects_of, Alignment, Side, Unaligned};
use super::order::{is_permutation, Parameters};
use crate::model::{Model, OBJECT};
use serde::Serialize;
use std::collections::BTreeMap;

/// Why an `--align` file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum AlignmentError {
    /// The file is not the JSON of an [`Alignment`].
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// A name the file aligns does not exist on its side.
    #[error("{kind}s: the {side} has no {kind} named {name}")]
    NoSuchName {
        /// `type`, `predicate`, `action` or `object`.
        kind: &'static str,
        /// `candidate` or `reference`.
        side: &'static str,
        name: String,
    },
    /// An argument order the file gives (`parameters`) that cannot be used.
    #[error("parameters.{kind}s.{name}: {why}")]
    BadOrder {
        /// `predicate` or `action`.
        kind: &'static str,
        name: String,
        why: String,
    },
}

/// Reads `--align` JSON: the fields of [`Alignment`], each candidate name to a reference name or
/// `null`; names are matched as [`norm`] reads them and must exist on their side. An argument order
/// (`parameters`) must be an order of its candidate's arguments (each of `0..arity` once), of a
/// name the file does not align to `null`.
pub fn read_alignment(text: &str, c: &Model, r: &Model) -> Result<Alignment, AlignmentError> {
    let raw: Alignment = serde_json::from_str(text)?;
    let types = |m: &Model| -> Vec<String> {
        let mut v: Vec<String> = m.types.iter().map(|t| t.name.clone()).collect();
        v.push(OBJECT.into());
        v
    };
    let preds =
        |m: &Model| -> Vec<String> { m.predicates.iter().map(|p| p.name.clone()).collect() };
    let acts = |m: &Model| -> Vec<String> { m.actions.iter().map(|a| a.name.clone()).collect() };
    let objs = |m: &Model| -> Vec<String> { objects_of(m).into_iter().map(|o| o.0).collect() };
    let resolve = |kind: &'static str,
                   map: &BTreeMap<String, Option<String>>,
                   cn: Vec<String>,
                   rn: Vec<String>|
     -> Result<BTreeMap<String, Option<String>>, AlignmentError> {
        let find = |names: &[String], x: &str, side: &'static str| {
            names
                .iter()
                .find(|n| norm(n) == norm(x))
                .cloned()
                .ok_or_else(|| AlignmentError::NoSuchName {
                    kind,
                    side,
                    name: x.to_string(),
                })
        };
        map.iter()
            .map(|(k, v)| {
                let key = find(&cn, k, "candidate")?;
                let val = v
                    .as_deref()
                    .map(|x| find(&rn, x, "reference"))
                    .transpose()?;
                Ok((key, val))
            })
            .collect()
    };
    let mut a = Alignment {
        types: resolve("type", &raw.types, types(c), types(r))?,
        predicates: resolve("predicate", &raw.predicates, preds(c), preds(r))?,
        actions: resolve("action", &raw.actions, acts(c), acts(r))?,
        objects: resolve("object", &raw.objects, objs(c), objs(r))?,
        parameters: Parameters::default(),
    };
    let arities = |m: &Model, kind: &str| -> Vec<(String, usize)> {
        if kind == "predicate" {
            m.predicates
                .iter()
                .map(|p| (p.name.clone(), p.params.len()))
                .collect()
        } else {
            m.actions
                .iter()
                .map(|x| (x.name.clone(), x.params.len()))
                .collect()
        }
    };
    for kind in ["predicate", "action"] {
        let (given, names) = match kind {
            "predicate" => (&raw.parameters.predicates, &a.predicates),
            _ => (&raw.parameters.actions, &a.actions),
        };
        let mut out = std::collections::BTreeMap::new();
        for (name, order) in given {
            let bad = |why: String| AlignmentError::BadOrder {
                kind,
                name: name.clone(),
                why,
            };
            let Some((cn, arity)) = arities(c, kind)
                .into_iter()
                .find(|(n, _)| norm(n) == norm(name))
            else {
                return Err(bad(format!("the candidate has no {kind} named {name}")));
            };
            let what = if kind == "predicate" {
                "argument(s)"
            } else {
                "parameter(s)"
            };
            if order.len() != arity {
                return Err(bad(format!(
                    "{} position(s), but {cn} takes {arity} {what}",
                    order.len()
                )));
            }
            if !is_permutation(order) {
                return Err(bad(format!(
                    "{order:?} is not an order of {cn}'s {arity} {what}: each of 0 to {} must \
                     appear once (the candidate's argument i is the reference's argument p[i])",
                    arity.saturating_sub(1)
                )));
            }
            if names.get(&cn) == Some(&None) {
                return Err(bad(format!(
                    "{cn} is aligned to null (no counterpart), so its arguments have no order \
                     there"
                )));
            }
            out.insert(cn, order.clone());
        }
        match kind {
            "predicate" => a.parameters.predicates = out,
            _ => a.parameters.actions = out,
        }
    }
    Ok(a)
}

/// A name of one side that has no counterpart on the other: the other side has nothing left of
/// its kind and arity to pair it with. Its literals are not compared, its steps are steps the
/// other side rejects.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Unmatched {
    /// `predicate` or `action`.
    pub kind: &'static str,
    pub side: Side,
    pub name: String,
}

/// Settles what the proposal leaves: a leftover action or predicate that the other side has no
/// leftover of the same arity for has no counterpart (a candidate name is then aligned to `null`
/// in `a`, and both sides' are listed as [`Unmatched`]); one that could pair with a leftover of the
/// other side is [`Unaligned`]: the user says which with `--align`. Also unaligned: two candidate
/// names aligned to one reference name, and names aligned across different arities.
pub fn settle(c: &Model, r: &Model, a: &mut Alignment) -> (Vec<Unaligned>, Vec<Unmatched>) {
    let mut out = Vec::new();
    let mut unmatched = Vec::new();
    let mut need = |kind: &'static str,
                    map: &mut BTreeMap<String, Option<String>>,
                    cn: Vec<(&str, usize)>,
                    rn: Vec<(&str, usize)>| {
        let images: Vec<String> = map.values().flatten().cloned().collect();
        let left_c: Vec<(&str, usize)> = cn
            .iter()
            .copied()
            .filter(|(n, _)| !map.contains_key(*n))
            .collect();
        let left_r: Vec<(&str, usize)> = rn
            .iter()
            .copied()
            .filter(|(n, _)| !images.iter().any(|x| x == n))
            .collect();
        let names = |left: &[(&str, usize)], arity: usize| -> Vec<String> {
            left.iter()
                .filter(|(_, k)| *k == arity)
                .map(|(n, _)| n.to_string())
                .collect()
        };
        for &(n, arity) in &left_c {
            let could = names(&left_r, arity);
            if could.is_empty() {
                map.insert(n.to_string(), None);
                unmatched.push(Unmatched {
                    kind,
                    side: Side::Candidate,
                    name: n.to_string(),
                });
            } else {
                out.push(Unaligned {
                    kind,
                    side: Side::Candidate,
                    name: n.to_string(),
                    why: format!(
                        "it could be the reference's {}: say which (or null) with --align",
                        could.join(" or ")
                    ),
                });
            }
        }
        for &(n, arity) in &left_r {
            let could = names(&left_c, arity);
            if could.is_empty() {
                unmatched.push(Unmatched {
                    kind,
                    side: Side::Reference,
                    name: n.to_string(),
                });
            } else {
                out.push(Unaligned {
                    kind,
                    side: Side::Reference,
                    name: n.to_string(),
                    why: format!(
                        "it could be the candidate's {}: say which with --align",
                        could.join(" or ")
                    ),
                });
            }
        }
        for (n, _) in &rn {
            if images.iter().filter(|x| x == n).count() > 1 {
                out.push(Unaligned {
                    kind,
                    side: Side::Reference,
                    name: n.to_string(),
                    why: format!("more than one candidate {kind} is aligned to it"),
                });
            }
        }
    };
    need(
        "predicate",
        &mut a.predicates,
        c.predicates
            .iter()
            .map(|p| (p.name.as_str(), p.params.len()))
            .collect(),
        r.predicates
            .iter()
            .map(|p| (p.name.as_str(), p.params.len()))
            .collect(),
    );
    need(
        "action",
        &mut a.actions,
        c.actions
            .iter()
            .map(|p| (p.name.as_str(), p.params.len()))
            .collect(),
        r.actions
            .iter()
            .map(|p| (p.name.as_str(), p.params.len()))
            .collect(),
    );
    for (cn, rn) in a.actions.iter().filter_map(|(k, v)| Some((k, v.as_ref()?))) {
        let (Some(x), Some(y)) = (
            c.actions.iter().find(|x| &x.name == cn),
            r.actions.iter().find(|y| &y.name == rn),
        ) else {
            continue;
        };
        if x.params.len() != y.params.len() {
            out.push(Unaligned {
                kind: "action",
                side: Side::Candidate,
                name: cn.clone(),
                why: format!(
                    "aligned to {rn}, which takes {} parameter(s), not {}",
                    y.params.len(),
                    x.params.len()
                ),
            });
        }
    }
    for (cn, rn) in a
        .predicates
        .iter()
        .filter_map(|(k, v)| Some((k, v.as_ref()?)))
    {
        let (Some(x), Some(y)) = (
            c.predicates.iter().find(|x| &x.name == cn),
            r.predicates.iter().find(|y| &y.name == rn),
        ) else {
            continue;
        };
        if x.params.len() != y.params.len() {
            out.push(Unaligned {
                kind: "predicate",
                side: Side::Candidate,
                name: cn.clone(),
                why: format!(
                    "aligned to {rn}, which takes {} argument(s), not {}",
                    y.params.len(),
                    x.params.len()
                ),
            });
        }
    }
    for (kind, orders, names) in [
        ("predicate", &a.parameters.predicates, &a.predicates),
        ("action", &a.parameters.actions, &a.actions),
    ] {
        for name in orders.keys() {
            let named = out
                .iter()
                .any(|u| u.kind == kind && u.side == Side::Candidate && &u.name == name);
            if !named && !matches!(names.get(name), Some(Some(_))) {
                out.push(Unaligned {
                    kind,
                    side: Side::Candidate,
                    name: name.clone(),
                    why: format!(
                        "--align gives its arguments an order (parameters.{kind}s), but it is \
                         aligned to no reference {kind}: say which under {kind}s"
                    ),
                });
            }
        }
    }
    (out, unmatched)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pddl::{import, Source};

    fn model(action: &str) -> Model {
        let domain = format!(
            "(define (domain d) (:predicates (p)) (:action {action} :parameters () :effect (p)))"
        );
        let problem = "(define (problem t) (:domain d) (:init) (:goal (p)))";
        match import(
            &Source::new("d.pddl", domain),
            Some(&Source::new("p.pddl", problem)),
        ) {
            Ok(i) => i.model,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn an_align_file_that_names_nothing_on_its_side_or_is_no_json_is_said_so() {
        let (c, r) = (model("go"), model("walk"));
        let read = |text: &str| read_alignment(text, &c, &r).map_err(|e| e.to_string());
        let a = read(r#"{"actions": {"GO": "walk"}}"#).expect("the names exist");
        assert_eq!(a.actions.get("go"), Some(&Some("walk".to_string())));
        assert_eq!(
            read(r#"{"actions": {"go": "run"}}"#).unwrap_err(),
            "actions: the reference has no action named run"
        );
        assert_eq!(
            read(r#"{"predicates": {"q": null}}"#).unwrap_err(),
            "predicates: the candidate has no predicate named q"
        );
        assert_eq!(
            read(r#"{"parameters": {"actions": {"go": [0]}}}"#).unwrap_err(),
            "parameters.actions.go: 1 position(s), but go takes 0 parameter(s)"
        );
        let json = serde_json::from_str::<Alignment>("{")
            .unwrap_err()
            .to_string();
        assert_eq!(read("{").unwrap_err(), json);
    }

    #[test]
    fn an_order_for_a_name_left_without_counterpart_is_unaligned() {
        let domain = "(define (domain d) (:predicates (p))
            (:action go :parameters () :effect (p))
            (:action jump :parameters (?x) :effect (p)))";
        let problem = "(define (problem t) (:domain d) (:objects a) (:init) (:goal (p)))";
        let c = match import(
            &Source::new("d.pddl", domain),
            Some(&Source::new("p.pddl", problem)),
        ) {
            Ok(i) => i.model,
            Err(e) => panic!("{e}"),
        };
        let r = model("walk");
        let given = read_alignment(r#"{"parameters": {"actions": {"jump": [0]}}}"#, &c, &r)
            .expect("jump takes one parameter");
        let mut a = super::super::align::propose(&c, &r, &given);
        let (bad, unmatched) = settle(&c, &r, &mut a);
        assert!(unmatched.iter().any(|u| u.name == "jump"), "{unmatched:?}");
        assert_eq!(bad.len(), 1, "{bad:?}");
        assert_eq!(bad[0].name, "jump");
        assert!(bad[0]
            .why
            .starts_with("--align gives its arguments an order"));
    }
}
