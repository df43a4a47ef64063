//! The alignment a human gave in the TUI (its alignment editor): as the journal holds it, bounded,
//! checked against both models with the reader `--align` files go through, and fitted to a later
//! model of the run (the entries naming what that model or the reference does not have are left
//! out, so a correction that renames something does not make every later comparison fail).

use crate::behaviour::Alignment;
use crate::digest::Fingerprint;
use crate::model::{Model, OBJECT};

/// The most JSON an alignment given in the TUI may be (it is journaled in one line).
pub const MAX_ALIGNMENT_BYTES: usize = 256 << 10;

/// The alignment a human gave, and the model (its fingerprint) it was given for.
#[derive(Clone, Debug, PartialEq)]
pub struct GivenAlignment {
    pub fingerprint: Fingerprint,
    pub alignment: Alignment,
}

/// `a` read as `--align` reads a file: at most [`MAX_ALIGNMENT_BYTES`] of JSON, every name one of
/// its side's (matched as that reader matches them, and given back as the models spell them).
/// `Err` says what is wrong, in the reader's words.
pub fn check(a: &Alignment, model: &Model, reference: &Model) -> Result<Alignment, String> {
    let text = serde_json::to_string(a).map_err(|e| e.to_string())?;
    if text.len() > MAX_ALIGNMENT_BYTES {
        return Err(format!(
            "the alignment is {} bytes of JSON, more than the {MAX_ALIGNMENT_BYTES} a session keeps",
            text.len()
        ));
    }
    crate::behaviour::read_alignment(&text, model, reference).map_err(|e| e.to_string())
}

/// The names of each kind a model has: types (with `object`), predicates, actions, objects
/// (constants and the problem's objects).
fn names(m: &Model) -> [Vec<&str>; 4] {
    let mut types: Vec<&str> = m.types.iter().map(|t| t.name.as_str()).collect();
    types.push(OBJECT);
    [
        types,
        m.predicates.iter().map(|p| p.name.as_str()).collect(),
        m.actions.iter().map(|a| a.name.as_str()).collect(),
        m.constants
            .iter()
            .chain(&m.problem.objects)
            .map(|o| o.name.as_str())
            .collect(),
    ]
}

/// The entries of `a` whose names `model` (the key) and `reference` (the value) have, as
/// [`crate::behaviour::align::norm`] compares names. Whatever else `a` holds is kept as it is.
pub fn fit(a: &Alignment, model: &Model, reference: &Model) -> Alignment {
    use crate::behaviour::align::norm;
    let (c, r) = (names(model), names(reference));
    let has = |list: &[&str], n: &str| list.iter().any(|x| norm(x) == norm(n));
    let mut out = a.clone();
    let maps = [
        &mut out.types,
        &mut out.predicates,
        &mut out.actions,
        &mut out.objects,
    ];
    for (k, map) in maps.into_iter().enumerate() {
        map.retain(|key, v| has(&c[k], key) && v.as_deref().is_none_or(|x| has(&r[k], x)));
    }
    // An argument order stays only for a name the model still has with as many parameters, and
    // that is not aligned to nothing (the reader refuses both, which would stop every comparison).
    let pred_arity = |n: &str| {
        model
            .predicates
            .iter()
            .find(|p| norm(&p.name) == norm(n))
            .map(|p| p.params.len())
    };
    let act_arity = |n: &str| {
        model
            .actions
            .iter()
            .find(|a| norm(&a.name) == norm(n))
            .map(|a| a.params.len())
    };
    let (preds, acts) = (&out.predicates, &out.actions);
    out.parameters.predicates.retain(|key, order| {
        !matches!(preds.get(key), Some(None)) && pred_arity(key) == Some(order.len())
    });
    out.parameters.actions.retain(|key, order| {
        !matches!(acts.get(key), Some(None)) && act_arity(key) == Some(order.len())
    });
    out
}

/// What the TUI's alignment editor works on: the reference model, and the alignment file read
/// when one was asked for.
#[derive(Clone, Debug)]
pub struct Sources {
    pub reference: Model,
    pub loaded: Option<Alignment>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(json: &str) -> Model {
        crate::model::read_model(json).model.expect("a model")
    }

    const C: &str = r#"{"domain":"c","types":["ball"],"predicates":["at(b: ball)"],"actions":[],
        "problem":{"name":"p","objects":["b1: ball"],"init":[],"goal":["at(b1)"]}}"#;
    const R: &str = r#"{"domain":"r","types":["sphere"],"predicates":["loc(b: sphere)"],"actions":[],
        "problem":{"name":"p","objects":["ball1: sphere"],"init":[],"goal":["loc(ball1)"]}}"#;

    #[test]
    fn a_given_alignment_is_read_as_align_files_are_and_fitted_to_a_later_model() {
        let (c, r) = (model(C), model(R));
        let mut a = Alignment::default();
        a.types.insert("BALL".into(), Some("sphere".into()));
        a.predicates.insert("at".into(), Some("LOC".into()));
        let read = check(&a, &c, &r).unwrap();
        assert_eq!(read.types["ball"].as_deref(), Some("sphere"));
        assert_eq!(read.predicates["at"].as_deref(), Some("loc"));
        a.predicates.insert("gone".into(), None);
        let why = check(&a, &c, &r).unwrap_err();
        assert!(why.contains("gone"), "{why}");
        let fitted = fit(&a, &c, &r);
        assert!(!fitted.predicates.contains_key("gone"));
        assert_eq!(fitted.types.len(), 1);
        // An argument order for a name the later model no longer has, or has with another arity,
        // is left out; one that still fits is kept.
        let mut o = Alignment::default();
        o.parameters.predicates.insert("gone".into(), vec![0]);
        o.parameters.predicates.insert("at".into(), vec![1, 0]);
        assert!(fit(&o, &c, &r).parameters.predicates.is_empty());
        o.parameters.predicates.insert("at".into(), vec![0]);
        let kept = fit(&o, &c, &r);
        assert_eq!(kept.parameters.predicates.len(), 1);
        assert!(check(&kept, &c, &r).is_ok());
        a.actions
            .insert("x".into(), Some("y".repeat(MAX_ALIGNMENT_BYTES)));
        assert!(check(&a, &c, &r).unwrap_err().contains("bytes of JSON"));
    }
}
