//! The alignment editor's row model: the alignment the comparison would use (proposed around what
//! the human gave, settled as the comparison settles it), one row per name, the names left
//! unaligned first; the names of each side a row's counterpart is picked from, filtered as typed;
//! and the text of each row. No drawing here.

use crate::behaviour::align::{norm, propose};
use crate::behaviour::settle::settle;
use crate::behaviour::translate::sides;
use crate::behaviour::{Alignment, Side};
use crate::model::{Model, OBJECT};
use std::collections::BTreeMap;

/// The kinds of names, in the order the editor lists them.
pub const KINDS: [&str; 4] = ["type", "predicate", "action", "object"];

/// One name of one side and what it is aligned with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AlignRow {
    /// Its kind (an index into [`KINDS`]).
    pub kind: usize,
    pub side: Side,
    pub name: String,
    /// A candidate name's counterpart (`Some(None)`: none on purpose); `None`: not aligned (which
    /// the comparison may not need: an object when both sides run on the model's problem).
    pub counterpart: Option<Option<String>>,
    /// The human gave this entry (not the proposal).
    pub given: bool,
    /// Why the comparison cannot use it as it is (`None`: aligned).
    pub unaligned: Option<String>,
    /// A predicate's or action's argument order against its counterpart's, when the reference
    /// takes them in another (`[1, 0]`: the model's first argument is the reference's second).
    pub order: Option<Vec<usize>>,
}

/// The editor's sheet: the rows (the names left unaligned first, then every kind's in order), and
/// each kind's names on each side (`[candidate, reference]`), to pick a counterpart from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sheet {
    pub rows: Vec<AlignRow>,
    pub names: [[Vec<String>; 2]; 4],
}

impl Sheet {
    /// How many rows are left unaligned.
    pub fn unaligned(&self) -> usize {
        self.rows.iter().filter(|r| r.unaligned.is_some()).count()
    }
}

/// Each kind's names of `m`: types (with `object`), predicates, actions, objects (constants and
/// the problem's objects).
fn names_of(m: &Model) -> [Vec<String>; 4] {
    let mut types: Vec<String> = m.types.iter().map(|t| t.name.clone()).collect();
    if !types.iter().any(|t| t == OBJECT) {
        types.push(OBJECT.into());
    }
    let mut objects: Vec<String> = Vec::new();
    for o in m.constants.iter().chain(&m.problem.objects) {
        if !objects.contains(&o.name) {
            objects.push(o.name.clone());
        }
    }
    let dedup = |v: Vec<String>| {
        let mut out: Vec<String> = Vec::new();
        for n in v {
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    };
    [
        dedup(types),
        dedup(m.predicates.iter().map(|p| p.name.clone()).collect()),
        dedup(m.actions.iter().map(|a| a.name.clone()).collect()),
        objects,
    ]
}

fn maps(a: &Alignment) -> [&BTreeMap<String, Option<String>>; 4] {
    [&a.types, &a.predicates, &a.actions, &a.objects]
}

/// The map of kind `k` of `a`.
pub fn map_mut(a: &mut Alignment, k: usize) -> &mut BTreeMap<String, Option<String>> {
    match k {
        0 => &mut a.types,
        1 => &mut a.predicates,
        2 => &mut a.actions,
        _ => &mut a.objects,
    }
}

/// The sheet of `c` (the model) against `r` (the reference; both sides run on its problem when
/// `on_reference_problem`) with `given` kept as given. What is unaligned is what the comparison
/// finds so before it explores: the names settling leaves, else what building both sides needs.
pub fn sheet(c: &Model, r: &Model, on_reference_problem: bool, given: &Alignment) -> Sheet {
    let mut a = propose(c, r, given);
    let (mut bad, _) = settle(c, r, &mut a);
    if bad.is_empty() {
        if let Err(b) = sides(c, r, on_reference_problem, &a) {
            bad = b;
        }
    }
    let (cn, rn) = (names_of(c), names_of(r));
    let why = |kind: usize, side: Side, name: &str| {
        bad.iter()
            .find(|u| u.kind == KINDS[kind] && u.side == side && u.name == name)
            .map(|u| {
                u.why
                    .replace("(or null) with --align", "(or no counterpart) here")
                    .replace("with --align", "here")
            })
    };
    let (mut first, mut rest) = (Vec::new(), Vec::new());
    for k in 0..KINDS.len() {
        let map = maps(&a)[k];
        let given_map = maps(given)[k];
        for n in &cn[k] {
            let counterpart = map.get(n).cloned();
            let unaligned = why(k, Side::Candidate, n);
            let row = AlignRow {
                kind: k,
                side: Side::Candidate,
                name: n.clone(),
                counterpart,
                given: given_map.keys().any(|g| norm(g) == norm(n)),
                unaligned,
                order: match k {
                    1 => a.parameters.predicates.get(n).cloned(),
                    2 => a.parameters.actions.get(n).cloned(),
                    _ => None,
                },
            };
            if row.unaligned.is_some() {
                first.push(row);
            } else {
                rest.push(row);
            }
        }
        // A reference name nothing is aligned to where something could be, or more than one is.
        for n in &rn[k] {
            let Some(w) = why(k, Side::Reference, n) else {
                continue;
            };
            first.push(AlignRow {
                kind: k,
                side: Side::Reference,
                name: n.clone(),
                counterpart: None,
                given: false,
                unaligned: Some(w),
                order: None,
            });
        }
    }
    first.extend(rest);
    Sheet {
        rows: first,
        names: [
            [cn[0].clone(), rn[0].clone()],
            [cn[1].clone(), rn[1].clone()],
            [cn[2].clone(), rn[2].clone()],
            [cn[3].clone(), rn[3].clone()],
        ],
    }
}

/// What a row's counterpart can be: the other side's names of its kind that `filter` matches
/// (case and `-`/`_` aside, anywhere in the name), and for a name of the model, "no counterpart"
/// (`None`) first when the filter is empty or matches it.
pub fn choices(s: &Sheet, row: &AlignRow, filter: &str) -> Vec<Option<String>> {
    let other = match row.side {
        Side::Candidate => &s.names[row.kind][1],
        Side::Reference => &s.names[row.kind][0],
    };
    let f = norm(filter);
    let mut out: Vec<Option<String>> = Vec::new();
    if row.side == Side::Candidate && (f.is_empty() || norm(NO_COUNTERPART).contains(&f)) {
        out.push(None);
    }
    out.extend(
        other
            .iter()
            .filter(|n| norm(n).contains(&f))
            .map(|n| Some(n.clone())),
    );
    out
}

/// How "no counterpart" is written.
pub const NO_COUNTERPART: &str = "(no counterpart)";

/// `given` with row `row` aligned to `choice`: a model's name to the reference's (or to none), a
/// reference's name from the model's `choice`.
pub fn choose(given: &mut Alignment, row: &AlignRow, choice: Option<String>) {
    let map = map_mut(given, row.kind);
    match (row.side, choice) {
        (Side::Candidate, c) => {
            map.insert(row.name.clone(), c);
        }
        (Side::Reference, Some(c)) => {
            map.insert(c, Some(row.name.clone()));
        }
        (Side::Reference, None) => {}
    }
}

/// `given` without what it says of row `row` (back to the proposal).
pub fn forget(given: &mut Alignment, row: &AlignRow) {
    let map = map_mut(given, row.kind);
    match row.side {
        Side::Candidate => map.retain(|k, _| norm(k) != norm(&row.name)),
        Side::Reference => map.retain(|_, v| v.as_deref() != Some(row.name.as_str())),
    }
}

/// A row's text: `predicate  at-robby → at-robby (given)`, a reference name as `← ?`.
pub fn row_text(r: &AlignRow) -> String {
    let kind = KINDS[r.kind];
    match r.side {
        Side::Candidate => {
            let to = match &r.counterpart {
                Some(Some(x)) => x.clone(),
                Some(None) => NO_COUNTERPART.into(),
                None if r.unaligned.is_some() => "?".into(),
                None => "(none proposed; not needed)".into(),
            };
            let how = if r.given { " (given)" } else { "" };
            let order = match &r.order {
                Some(o) => format!(
                    " (argument order {})",
                    o.iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
                None => String::new(),
            };
            format!("{kind:<9} {} → {to}{order}{how}", r.name)
        }
        Side::Reference => format!("{kind:<9} ? → {} (the reference's)", r.name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(json: &str) -> Model {
        crate::model::read_model(json).model.expect("a model")
    }

    const C: &str = r#"{"domain":"c","types":["ball"],"predicates":["at(b: ball)","held(b: ball)",
        "lifted(b: ball)"],"actions":[],"problem":{"name":"p","objects":["b1: ball"],"init":[],"goal":["at(b1)"]}}"#;
    const R: &str = r#"{"domain":"r","types":["ball"],"predicates":["at(b: ball)","carry(b: ball)",
        "taken(b: ball)"],"actions":[],"problem":{"name":"p","objects":["b1: ball"],"init":[],"goal":["at(b1)"]}}"#;

    #[test]
    fn the_names_left_unaligned_come_first_and_a_choice_aligns_them() {
        let (c, r) = (model(C), model(R));
        let mut given = Alignment::default();
        let s = sheet(&c, &r, false, &given);
        let before = s.unaligned();
        assert_eq!(before, 4, "two names on each side could pair: {:?}", s.rows);
        let first = &s.rows[0];
        assert!(first.unaligned.is_some(), "{:?}", s.rows);
        assert_eq!(first.name, "held");
        assert!(s.rows[..4]
            .iter()
            .any(|r| r.side == Side::Reference && r.name == "carry"));
        assert!(s.rows[4..].iter().all(|r| r.unaligned.is_none()));
        assert_eq!(
            choices(&s, first, "CAR"),
            vec![Some("carry".to_string())],
            "filtered as typed"
        );
        assert_eq!(choices(&s, first, "")[0], None, "no counterpart first");
        choose(&mut given, first, Some("carry".into()));
        let s = sheet(&c, &r, false, &given);
        assert!(s.unaligned() < before, "{:?}", s.rows);
        let held = s.rows.iter().find(|r| r.name == "held").unwrap();
        assert!(held.given);
        assert_eq!(row_text(held), "predicate held → carry (given)");
        forget(&mut given, held);
        assert_eq!(sheet(&c, &r, false, &given).unaligned(), before);
    }

    #[test]
    fn a_row_says_the_argument_order_its_counterpart_takes() {
        let c = model(
            r#"{"domain":"c","types":["ball","gripper"],"predicates":["holding(g: gripper, b: ball)"],
            "actions":[{"signature":"pick(b: ball, g: gripper)","preconditions":[],"effects":["holding(g, b)"]}],
            "problem":{"name":"p","objects":["b1: ball","l: gripper"],"init":[],"goal":["holding(l, b1)"]}}"#,
        );
        let r = model(
            r#"{"domain":"r","types":["ball","gripper"],"predicates":["carry(b: ball, g: gripper)"],
            "actions":[{"signature":"pick(b: ball, g: gripper)","preconditions":[],"effects":["carry(b, g)"]}],
            "problem":{"name":"p","objects":["b1: ball","l: gripper"],"init":[],"goal":["carry(b1, l)"]}}"#,
        );
        let mut given = Alignment::default();
        given
            .predicates
            .insert("holding".into(), Some("carry".into()));
        let s = sheet(&c, &r, false, &given);
        let row = s.rows.iter().find(|r| r.name == "holding").expect("a row");
        assert_eq!(row.order, Some(vec![1, 0]));
        assert_eq!(
            row_text(row),
            "predicate holding → carry (argument order 1 0) (given)"
        );
        let pick = s.rows.iter().find(|r| r.name == "pick").expect("a row");
        assert_eq!(pick.order, None);
    }
}
