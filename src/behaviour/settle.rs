//! What the proposed alignment leaves, settled: a `--align` file read against both models, names
//! without a counterpart told from names left unaligned (the comparison then cannot be made).

use super::align::{norm, objects_of, Alignment, Side, Unaligned};
use crate::model::{Model, OBJECT};
use serde::Serialize;
use std::collections::BTreeMap;

/// Reads `--align` JSON: the fields of [`Alignment`], each candidate name to a reference name or
/// `null`; names are matched as [`norm`] reads them and must exist on their side.
pub fn read_alignment(text: &str, c: &Model, r: &Model) -> Result<Alignment, String> {
    let raw: Alignment = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let types = |m: &Model| -> Vec<String> {
        let mut v: Vec<String> = m.types.iter().map(|t| t.name.clone()).collect();
        v.push(OBJECT.into());
        v
    };
    let preds =
        |m: &Model| -> Vec<String> { m.predicates.iter().map(|p| p.name.clone()).collect() };
    let acts = |m: &Model| -> Vec<String> { m.actions.iter().map(|a| a.name.clone()).collect() };
    let objs = |m: &Model| -> Vec<String> { objects_of(m).into_iter().map(|o| o.0).collect() };
    let resolve = |kind: &str,
                   map: &BTreeMap<String, Option<String>>,
                   cn: Vec<String>,
                   rn: Vec<String>|
     -> Result<BTreeMap<String, Option<String>>, String> {
        let find = |names: &[String], x: &str, side: &str| -> Result<String, String> {
            names
                .iter()
                .find(|n| norm(n) == norm(x))
                .cloned()
                .ok_or_else(|| format!("{kind}s: the {side} has no {kind} named {x}"))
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
    Ok(Alignment {
        types: resolve("type", &raw.types, types(c), types(r))?,
        predicates: resolve("predicate", &raw.predicates, preds(c), preds(r))?,
        actions: resolve("action", &raw.actions, acts(c), acts(r))?,
        objects: resolve("object", &raw.objects, objs(c), objs(r))?,
    })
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
    (out, unmatched)
}
