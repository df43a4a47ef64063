//! Deterministic repairs: fixes a model where the right change is implied by the model itself, and
//! says what changed in words an author reads in a list. Applied only on request.
//!
//! Repairs, in the order they run:
//! 1. wrong-type-form: a type not in upper case is renamed to upper case everywhere (declaration,
//!    parents, signatures, predicates, constants, objects), unless the upper-case name is taken.
//! 2. undefined-type / undefined-type-in-predicate: a used but undeclared type that matches exactly
//!    one declared type ignoring case is rewritten to it; otherwise (if it is a valid name) it is
//!    declared as a root type, and step 1 runs again for those new declarations.
//! 3. untyped-parameter: an untyped action parameter gets a type when its uses in the action's
//!    literals imply one (the most specific of the slot types, which must fit every use; `OBJECT`
//!    when every use is an `OBJECT` slot). Conflicting or no uses: left alone.
//! 4. wrong-object-name: an object (or constant) named like a type is renamed everywhere to a fresh
//!    name: the name plus the smallest index not already used (`ball` -> `ball1`).
//! 5. duplicated-predicate / duplicated-action: a later copy identical to an earlier definition is
//!    dropped (for actions the description is not compared).
//!
//! Edit paths point at the entries of the input model (source positions); an added type points at
//! its place in the repaired model. The repaired model's `source_map` is the identity: it is a new
//! document, to be written out canonically.

use super::fixes::implied_type;
use super::index::TypeIndex;
use super::names::{is_reserved, is_upper_case, is_valid_name};
use crate::diagnostic::Code;
use crate::model::{Literal, Model, SourceMap, TypeDecl, OBJECT};
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// One change made by [`repair`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Edit {
    /// The diagnostic code this edit resolves.
    pub code: Code,
    /// JSON pointer of the changed entry.
    pub path: String,
    /// What changed, in words.
    pub description: String,
}

/// The repaired model and the list of edits (empty when nothing could be repaired).
#[derive(Clone, Debug)]
pub struct Repair {
    pub model: Model,
    pub edits: Vec<Edit>,
}

/// Applies every deterministic repair to a copy of the model. Each step is checked: one after
/// which some code has more errors than before is taken back (declaring a misspelled type as a
/// new root type, for one, makes the arguments of that type stop fitting their slots).
pub fn repair(model: &Model) -> Repair {
    let mut m = model.clone();
    let mut edits = Vec::new();
    guarded(&mut m, &mut edits, &|m, e| {
        type_case(m, e);
        let before = m.types.len();
        undeclared_types(m, e);
        if m.types.len() > before {
            type_case(m, e);
        }
    });
    guarded(&mut m, &mut edits, &|m, e| type_case(m, e));
    guarded(&mut m, &mut edits, &|m, e| untyped_params(m, e));
    guarded(&mut m, &mut edits, &|m, e| object_names(m, e));
    guarded(&mut m, &mut edits, &|m, e| duplicates(m, e));
    m.source_map = SourceMap::default();
    Repair { model: m, edits }
}

/// Runs one repair step on a copy and keeps it only when no code has more errors after it.
fn guarded(m: &mut Model, edits: &mut Vec<Edit>, step: &dyn Fn(&mut Model, &mut Vec<Edit>)) {
    let mut copy = m.clone();
    let mut new = Vec::new();
    step(&mut copy, &mut new);
    if new.is_empty() {
        return;
    }
    let errors = |m: &Model| {
        let mut n: HashMap<Code, usize> = HashMap::new();
        for d in super::check_only(m, &super::Index::new(m)) {
            if d.is_error() {
                *n.entry(d.code).or_default() += 1;
            }
        }
        n
    };
    let before = errors(m);
    if errors(&copy)
        .iter()
        .all(|(c, k)| *k <= before.get(c).copied().unwrap_or(0))
    {
        *m = copy;
        edits.extend(new);
    }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}

/// Rewrites every use of the type `from` (parents, constants, predicates, signatures, objects) to
/// `to`; returns how many uses changed. Declarations' own names are not touched.
fn rename_type_uses(m: &mut Model, from: &str, to: &str) -> usize {
    let mut n = 0;
    let mut set = |t: &mut String| {
        if t == from {
            *t = to.to_string();
            n += 1;
        }
    };
    for t in &mut m.types {
        if let Some(p) = &mut t.parent {
            set(p);
        }
    }
    for o in m.constants.iter_mut().chain(&mut m.problem.objects) {
        if let Some(t) = &mut o.ty {
            set(t);
        }
    }
    for p in &mut m.predicates {
        p.params
            .iter_mut()
            .flat_map(|q| &mut q.types)
            .for_each(&mut set);
    }
    for a in &mut m.actions {
        a.params
            .iter_mut()
            .flat_map(|q| &mut q.types)
            .for_each(&mut set);
    }
    m.formula_params_mut(&mut |q| q.types.iter_mut().for_each(&mut set));
    n
}

/// Renames an object or constant in what goes beyond STRIPS (`domain`: also inside actions and
/// derived predicates, as for a constant).
fn rename_beyond_strips_args(m: &mut Model, domain: bool, from: &str, to: &str) -> usize {
    let mut n = 0;
    m.formula_args_mut(domain, &mut |args| {
        for x in args.iter_mut().filter(|x| *x == from) {
            *x = to.to_string();
            n += 1;
        }
    });
    n
}

fn type_case(m: &mut Model, edits: &mut Vec<Edit>) {
    let declared: HashSet<String> = m.types.iter().map(|t| t.name.clone()).collect();
    let mut done: HashSet<String> = HashSet::new();
    let mut taken: HashSet<String> = HashSet::new();
    for i in 0..m.types.len() {
        let name = m.types[i].name.clone();
        if is_upper_case(&name) || !done.insert(name.clone()) {
            continue;
        }
        let upper = name.to_uppercase();
        if declared.contains(&upper) || !taken.insert(upper.clone()) {
            continue; // the upper-case name is already a type: renaming would merge two types
        }
        let path = m.pointer("/types", i);
        let mut decls = 0;
        for t in &mut m.types {
            if t.name == name {
                t.name = upper.clone();
                decls += 1;
            }
        }
        let uses = rename_type_uses(m, &name, &upper);
        edits.push(Edit {
            code: Code::WrongTypeForm,
            path,
            description: format!(
                "Renamed the type '{name}' to '{upper}' everywhere ({} and {}).",
                plural(decls, "declaration", "declarations"),
                plural(uses, "use", "uses")
            ),
        });
    }
}

/// Every place a type is written, in model order: (type, pointer, code of the finding there).
fn type_uses(m: &Model) -> Vec<(String, String, Code)> {
    let mut out = Vec::new();
    for (i, t) in m.types.iter().enumerate() {
        if let Some(p) = &t.parent {
            out.push((p.clone(), m.pointer("/types", i), Code::UndefinedType));
        }
    }
    for (i, c) in m.constants.iter().enumerate() {
        if let Some(t) = &c.ty {
            out.push((t.clone(), m.pointer("/constants", i), Code::UndefinedType));
        }
    }
    for (i, p) in m.predicates.iter().enumerate() {
        for t in p.params.iter().flat_map(|q| &q.types) {
            let path = m.pointer("/predicates", i);
            out.push((t.clone(), path, Code::UndefinedTypeInPredicate));
        }
    }
    for (i, a) in m.actions.iter().enumerate() {
        for t in a.params.iter().flat_map(|q| &q.types) {
            let path = m.action_pointer(i, "signature");
            out.push((t.clone(), path, Code::UndefinedType));
        }
    }
    for (i, o) in m.problem.objects.iter().enumerate() {
        if let Some(t) = &o.ty {
            out.push((
                t.clone(),
                m.pointer("/problem/objects", i),
                Code::UndefinedType,
            ));
        }
    }
    out
}

fn undeclared_types(m: &mut Model, edits: &mut Vec<Edit>) {
    let mut declared: HashSet<String> = m.types.iter().map(|t| t.name.clone()).collect();
    declared.insert(OBJECT.to_string());
    // Upper-cased name -> the declared names it matches.
    let mut by_upper: HashMap<String, Vec<String>> = HashMap::new();
    for name in &declared {
        by_upper
            .entry(name.to_uppercase())
            .or_default()
            .push(name.clone());
    }
    let mut handled: HashSet<String> = HashSet::new();
    for (ty, path, code) in type_uses(m) {
        if declared.contains(&ty) || !handled.insert(ty.clone()) {
            continue;
        }
        match by_upper.get(&ty.to_uppercase()).map(Vec::as_slice) {
            Some([target]) => {
                let target = target.clone();
                let n = rename_type_uses(m, &ty, &target);
                edits.push(Edit {
                    code,
                    path,
                    description: format!(
                        "Replaced the undefined type '{ty}' with the defined type '{target}' ({}).",
                        plural(n, "use", "uses")
                    ),
                });
            }
            Some(_) => {} // several declared types match ignoring case: ambiguous
            None if is_valid_name(&ty) && !is_reserved(&ty, true) => {
                let new_path = format!("/types/{}", m.types.len());
                m.types.push(TypeDecl {
                    name: ty.clone(),
                    parent: None,
                });
                edits.push(Edit {
                    code,
                    path: new_path,
                    description: format!(
                        "Declared the type '{ty}', used at {path} but not defined, as a root type (without parent)."
                    ),
                });
            }
            None => {}
        }
    }
}

fn untyped_params(m: &mut Model, edits: &mut Vec<Edit>) {
    let mut changes: Vec<(usize, usize, String)> = Vec::new();
    {
        let types = TypeIndex::new(m);
        for (ai, a) in m.actions.iter().enumerate() {
            for (k, p) in a.params.iter().enumerate() {
                let unique = a.params.iter().filter(|q| q.name == p.name).count() == 1;
                if p.types.is_empty() && unique {
                    if let Some(t) = implied_type(m, &types, ai, &p.name) {
                        changes.push((ai, k, t));
                    }
                }
            }
        }
    }
    for (ai, k, t) in changes {
        let path = m.action_pointer(ai, "signature");
        let a = &mut m.actions[ai];
        let p = &mut a.params[k];
        p.types = vec![t.clone()];
        edits.push(Edit {
            code: Code::UntypedParameter,
            path,
            description: format!(
                "Gave the parameter '{}' of action '{}' the type '{t}', the type its uses in the preconditions and effects require.",
                p.name, a.name
            ),
        });
    }
}

fn rename_args(lits: &mut [Literal], from: &str, to: &str) -> usize {
    let mut n = 0;
    for x in lits.iter_mut().flat_map(|l| &mut l.args) {
        if x == from {
            *x = to.to_string();
            n += 1;
        }
    }
    n
}

fn object_names(m: &mut Model, edits: &mut Vec<Edit>) {
    if m.origin.imported {
        return; // legal PDDL in an imported domain: a warning, not renamed (see `check`)
    }
    let type_upper: HashSet<String> = m
        .types
        .iter()
        .map(|t| t.name.to_uppercase())
        .chain([OBJECT.to_string()])
        .collect();
    let mut taken: HashSet<String> = m
        .problem
        .objects
        .iter()
        .chain(&m.constants)
        .map(|o| o.name.clone())
        .chain(
            m.actions
                .iter()
                .flat_map(|a| &a.params)
                .map(|p| p.name.clone()),
        )
        .collect();
    let objects: HashSet<String> = m.problem.objects.iter().map(|o| o.name.clone()).collect();
    let wrong = |name: &str| !is_reserved(name, false) && type_upper.contains(&name.to_uppercase());
    let fresh = |name: &str, taken: &mut HashSet<String>| {
        let mut n = 1usize;
        loop {
            let cand = format!("{name}{n}");
            if !taken.contains(&cand) && !type_upper.contains(&cand.to_uppercase()) {
                taken.insert(cand.clone());
                return cand;
            }
            n += 1;
        }
    };
    let mut done: HashSet<String> = HashSet::new();
    for i in 0..m.constants.len() {
        let name = m.constants[i].name.clone();
        if !wrong(&name) || objects.contains(&name) || !done.insert(name.clone()) {
            continue;
        }
        let to = fresh(&name, &mut taken);
        let path = m.pointer("/constants", i);
        for c in &mut m.constants {
            if c.name == name {
                c.name = to.clone();
            }
        }
        let mut uses = rename_args(&mut m.problem.init, &name, &to);
        uses += rename_args(&mut m.problem.goal, &name, &to);
        uses += rename_beyond_strips_args(m, true, &name, &to);
        for a in &mut m.actions {
            if a.params.iter().all(|p| p.name != name) {
                uses += rename_args(&mut a.preconditions, &name, &to);
                uses += rename_args(&mut a.effects, &name, &to);
            }
        }
        edits.push(Edit {
            code: Code::WrongObjectName,
            path,
            description: format!(
                "Renamed the constant '{name}' to '{to}' everywhere ({}), since '{name}' is also the name of a type.",
                plural(uses, "use", "uses")
            ),
        });
    }
    for i in 0..m.problem.objects.len() {
        let name = m.problem.objects[i].name.clone();
        if !wrong(&name) || !done.insert(name.clone()) {
            continue;
        }
        let to = fresh(&name, &mut taken);
        let path = m.pointer("/problem/objects", i);
        for o in &mut m.problem.objects {
            if o.name == name {
                o.name = to.clone();
            }
        }
        let uses = rename_args(&mut m.problem.init, &name, &to)
            + rename_args(&mut m.problem.goal, &name, &to)
            + rename_beyond_strips_args(m, false, &name, &to);
        edits.push(Edit {
            code: Code::WrongObjectName,
            path,
            description: format!(
                "Renamed the object '{name}' to '{to}' everywhere ({} in the initial state and goal), since '{name}' is also the name of a type.",
                plural(uses, "use", "uses")
            ),
        });
    }
}

fn duplicates(m: &mut Model, edits: &mut Vec<Edit>) {
    let mut drop_pred = vec![false; m.predicates.len()];
    let mut first: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, p) in m.predicates.iter().enumerate() {
        let kept = first.entry(p.name.as_str()).or_default();
        if let Some(&orig) = kept.iter().find(|&&k| m.predicates[k] == *p) {
            drop_pred[i] = true;
            edits.push(Edit {
                code: Code::DuplicatedPredicate,
                path: m.pointer("/predicates", i),
                description: format!(
                    "Removed the predicate '{p}', an exact copy of the definition at {}.",
                    m.pointer("/predicates", orig)
                ),
            });
        } else {
            kept.push(i);
        }
    }
    let mut drop_action = vec![false; m.actions.len()];
    let mut first: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, a) in m.actions.iter().enumerate() {
        let kept = first.entry(a.name.as_str()).or_default();
        let same = |k: &usize| {
            let b = &m.actions[*k];
            b.params == a.params
                && b.preconditions == a.preconditions
                && b.effects == a.effects
                && b.precondition_formulas == a.precondition_formulas
                && b.compound_effects == a.compound_effects
                && b.cost == a.cost
        };
        if let Some(&orig) = kept.iter().find(|k| same(k)) {
            drop_action[i] = true;
            let note = if a.description != m.actions[orig].description {
                " Its description differed and was dropped with it."
            } else {
                ""
            };
            edits.push(Edit {
                code: Code::DuplicatedAction,
                path: m.pointer("/actions", i),
                description: format!(
                    "Removed the action '{}', an exact copy of the action at {}.{note}",
                    a.signature(),
                    m.pointer("/actions", orig)
                ),
            });
        } else {
            kept.push(i);
        }
    }
    let mut it = drop_pred.into_iter();
    m.predicates.retain(|_| !it.next().unwrap_or(false));
    let mut it = drop_action.into_iter();
    m.actions.retain(|_| !it.next().unwrap_or(false));
}
