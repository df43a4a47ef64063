//! Consistency checks of a model (Table I of Smirnov et al. 2024, plus checks of our own), and the
//! deterministic repairs of [`repair`].
//!
//! [`check`] never fails: every finding is a [`Diagnostic`] with the paper's "description for LLM" as
//! `message`, its "suggestion for LLM" as `suggestion` (names filled in), and a JSON pointer into
//! the source model as `path`. Findings come in model order, after the faults the PDDL importer
//! found in the files the model came from (`Origin::findings`): domain name, types, constants,
//! predicates, actions (signature, then preconditions, then effects), problem name, objects, init,
//! goal.
//!
//! Decisions the paper leaves open:
//! - Names are compared as PDDL compares them, ignoring case. The reader gives every reference the
//!   spelling of the one declaration it matches (`model::resolve`: the one place, so the checks,
//!   the planner, the validator and the export all read `At(x)` as the declared `at(x)`), and two
//!   declarations of one PDDL namespace that differ only in case are case-clash, at the later one,
//!   naming both. The namespaces: types; objects and constants (one); predicates (derived ones
//!   included); functions; actions; the variables of one action, derived rule or goal formula
//!   (parameters and quantified variables). Type references are not resolved (types are written
//!   upper case): `x: Ball` with `BALL` declared is undefined-type, naming `BALL`.
//! - Inside an action an argument naming a parameter *is* that parameter, even when a type has the
//!   same name in another case (`room: ROOM` with `at_robby(room)` is correct). Otherwise a constant;
//!   otherwise, compared *ignoring case*, a type name (`at(Ball, r)` with type `BALL` means the type:
//!   type-as-parameter or type-not-in-signature); otherwise undeclared-parameter.
//! - Types: `OBJECT` is the implicit root; an untyped object, constant or predicate parameter is
//!   `OBJECT`. A type declared twice with the same parent is harmless. One declared as a root
//!   (`AREA` or `AREA: OBJECT`) and again with a real parent (`AREA: SURFACE`, as in IPC Storage) is
//!   refined by the later parent; two different real parents are a duplicated-type error.
//!   Declaring `OBJECT` itself is allowed, giving it a parent is a reserved-name error.
//! - An argument fits a predicate slot when every one of its types (several = `either`) is a subtype
//!   of one of the slot's types. Undeclared types are reported once, where they are written, and
//!   count as fitting elsewhere; an untyped action parameter is reported as untyped-parameter and
//!   not also as a type mismatch.
//! - Cascades avoided: an undeclared predicate gives missing-predicate only (no arity or type
//!   errors); a wrong arity gives predicate-mismatch only (no type errors); a repeated undeclared
//!   name in one literal is reported once; a duplicated predicate's later copy is not checked again.
//! - Per-place granularity: wrong-type-use and predicate-mismatch give one finding per literal
//!   (listing every mismatched argument); unusable-init-predicate one per predicate (at its first
//!   init fact); unreachable-goal-predicate one per goal literal, polarity-aware (a positive goal needs
//!   an adding effect, a negated goal a deleting one), and one per goal formula that cannot hold
//!   without such a literal (`goal_reach` states the conservative rule: an `or` with a part that
//!   can hold is fine).
//! - Name clashes that really harm: an object redeclaring a constant with another type, and an
//!   action parameter with the name of a constant (the constant can no longer be used there, since
//!   arguments carry no `?`). A predicate and an action with one name are fine (PDDL keeps them
//!   apart). An object or constant named like a type (ignoring case) is wrong-object-name.
//! - Reserved names (ignoring case): `define domain problem and or not imply either exists forall when
//!   object assign increase decrease scale-up scale-down`, for types (except `OBJECT`), predicates,
//!   actions, objects and constants, and `number` for types (Fast Downward's type of numeric
//!   values); parameters are written `?name` in PDDL and are only checked for valid syntax.
//!   Temporal words such as `at` are allowed.
//! - Action costs (`costs`): a cost term's arguments resolve as a literal's do (a type or a
//!   problem object there is undeclared-parameter, saying so), wrong types are wrong-type-use;
//!   an undeclared function is undefined-function and a wrong arity function-mismatch (our own:
//!   Table I has no functions); a numeric value of the initial state gets undefined-object and
//!   function-mismatch as a ground literal gets undefined-object and predicate-mismatch.
//!   missing-function-value: no instance the static preconditions allow has a value is an error
//!   (a warning in an imported domain); some lacking one while others have one, a warning.
//!   Fast Downward's limits are errors (`costs` states them): `total-cost` as a cost term, two
//!   different values of one ground term, a cost or cost value above 2^31 - 2.
//! - Derived predicates must be stratified as Fast Downward stratifies them (`model::strata`, the
//!   computation the plan validator evaluates by, with Fast Downward's reading: a predicate read
//!   inside a `forall` counts as read negated); unstratified-derived names the rule that reads
//!   a predicate derived from its own head that way.

mod actions;
mod case;
mod costs;
mod domain;
pub mod fixes;
mod formulas;
mod goal_reach;
mod index;
mod literals;
mod messages;
mod names;
mod problem;
pub mod repair;

pub use names::{is_reserved, is_valid_name};
pub use repair::{repair, Edit, Repair};

use crate::diagnostic::Diagnostic;
use crate::model::{read_model, Model};
use index::Index;

/// Runs every consistency check on the model, in model order, each finding with its fixes. The
/// fixes are tried on the model's canonical JSON when the findings' pointers are its pointers (the
/// model was read from canonical text, or built); otherwise none is `machine` ([`check_text`]
/// tries them on the text as written).
pub fn check(model: &Model) -> Vec<Diagnostic> {
    let mut out = check_with_fixes(model);
    if out.iter().all(|d| d.fixes.is_empty()) {
        return out;
    }
    // With nothing in the source map the pointers are the canonical ones by construction (a built
    // model, or one read without skipping or reordering anything): no copy to compare with.
    let canonical = model.source_map.is_empty() || {
        let mut canon = model.clone();
        canon.source_map = Default::default();
        fixes::pointers_match(model, &canon)
    };
    if canonical {
        fixes::verify::verify(&fixes::Canonical::new(model), &mut out, &checked);
    } else {
        fixes::verify::unverified(&mut out);
    }
    out
}

/// The findings with their fixes as proposed, not yet tried.
fn check_with_fixes(model: &Model) -> Vec<Diagnostic> {
    let ix = Index::new(model);
    let mut out = check_only(model, &ix);
    let from = model.origin.findings.len().min(out.len());
    fixes::propose(model, &ix, &mut out[from..]);
    out
}

/// Reads and checks the JSON of a model file, without fixes (what a fix is tried by).
pub fn recheck(doc: &serde_json::Value) -> Vec<Diagnostic> {
    checked(crate::model::read_model_value(doc))
}

/// The reader's findings and the checks' on what it read.
fn checked(read: crate::model::ReadOutcome) -> Vec<Diagnostic> {
    let mut diags = read.diagnostics;
    if let Some(m) = &read.model {
        diags.extend(check_only(m, &Index::new(m)));
    }
    diags
}

/// The checks alone.
pub(crate) fn check_only(model: &Model, ix: &Index) -> Vec<Diagnostic> {
    let mut out = model.origin.findings.clone();
    domain::check_domain_name(model, &mut out);
    domain::check_types(model, ix, &mut out);
    domain::check_constants(model, ix, &mut out);
    domain::check_predicates(model, ix, &mut out);
    costs::check_functions(model, ix, &mut out);
    formulas::check_derived(model, ix, &mut out);
    actions::check_actions(model, ix, &mut out);
    problem::check_problem(model, ix, &mut out);
    if model.origin.imported {
        imported_findings(&mut out);
    }
    out
}

/// Legal PDDL that the paper's rules reject is only a warning in an imported domain (Fast Downward
/// and VAL accept it); in a model the LLM writes it stays the paper's error. The same holds for a
/// cost value the initial state lacks for an instance only the static preconditions allow: a
/// translator needs it only if the instance is reachable.
fn imported_findings(out: &mut [Diagnostic]) {
    use crate::diagnostic::{Code, Severity};
    for d in out {
        if matches!(d.code, Code::WrongObjectName | Code::MissingFunctionValue) {
            d.severity = Severity::Warning;
        }
    }
}

/// Reads a model from text and checks it: the reader's diagnostics first, then the checks' (when
/// a model could be read at all). The fixes are tried on the JSON as written.
pub fn check_text(text: &str) -> (Option<Model>, Vec<Diagnostic>) {
    if text.len() <= crate::model::read::MAX_MODEL_BYTES {
        let json = crate::model::extract::extract_json(text).1;
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(json) {
            return check_value(&v);
        }
    }
    let read = read_model(text);
    (read.model, read.diagnostics)
}

/// The checks' findings without fixes, for callers that need only the verdict and the messages
/// (`plan`, `validate`, `compile`, a suite's case): proposing and trying fixes checks the model
/// again per candidate, which costs more than the checks themselves.
pub fn findings(model: &Model) -> Vec<Diagnostic> {
    check_only(model, &Index::new(model))
}

/// [`check_text`] without fixes: the same reading and the same findings, for callers that need
/// only the verdict and the messages.
pub fn findings_of_text(text: &str) -> (Option<Model>, Vec<Diagnostic>) {
    if text.len() <= crate::model::read::MAX_MODEL_BYTES {
        let json = crate::model::extract::extract_json(text).1;
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(json) {
            let read = crate::model::read_model_value(&v);
            let mut diags = read.diagnostics;
            if let Some(m) = &read.model {
                diags.extend(findings(m));
            }
            return (read.model, diags);
        }
    }
    let read = read_model(text);
    (read.model, read.diagnostics)
}

/// Reads and checks the JSON of a model file as written, with its fixes tried on it.
pub fn check_value(v: &serde_json::Value) -> (Option<Model>, Vec<Diagnostic>) {
    let read = crate::model::read_model_value(v);
    let mut diags = read.diagnostics;
    if let Some(m) = &read.model {
        diags.extend(check_with_fixes(m));
    }
    fixes::propose_for_reader(v, &mut diags);
    fixes::verify::verify(&fixes::AsWritten(v), &mut diags, &checked);
    (read.model, diags)
}

/// Reads a model reply and returns its canonical JSON (when readable) and every diagnostic: the
/// reader's findings on the reply, then the checks on the canonical model (whose JSON pointers match
/// that canonical text, which is what every screen and prompt shows).
pub fn read_and_check(text: &str) -> (Option<String>, Vec<Diagnostic>) {
    let out = read_model(text);
    let Some(m) = out.model else {
        return (None, out.diagnostics);
    };
    let json = crate::model::to_json_string(&m);
    let mut diags = out.diagnostics;
    match read_model(&json).model {
        Some(canon) => diags.extend(check(&canon)),
        None => diags.extend(check(&m)),
    }
    (Some(json), diags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Code;

    fn codes(text: &str) -> Vec<(Code, String)> {
        let (m, diags) = check_text(text);
        assert!(m.is_some());
        diags.into_iter().map(|d| (d.code, d.path)).collect()
    }

    fn with(
        types: &str,
        preds: &str,
        action: &str,
        objects: &str,
        init: &str,
        goal: &str,
    ) -> String {
        format!(
            r#"{{"domain": "d", "types": [{types}], "predicates": [{preds}],
            "actions": [{action}],
            "problem": {{"name": "p", "objects": [{objects}], "init": [{init}], "goal": [{goal}]}}}}"#
        )
    }

    /// A model with the predicate `p(x: A)`, the action [`ACT`] and the object `a1: A`.
    fn one_predicate(types: &str, init: &str, goal: &str) -> String {
        with(types, r#""p(x: A)""#, ACT, r#""a1: A""#, init, goal)
    }

    const ACT: &str =
        r#"{"signature": "go(x: A)", "preconditions": ["p(x)"], "effects": ["not p(x)"]}"#;

    #[test]
    fn self_parent_is_a_cycle_and_checks_still_end() {
        let c = codes(&one_predicate(r#""A: A""#, r#""p(a1)""#, r#""not p(a1)""#));
        assert_eq!(c, vec![(Code::TypeCycle, "/types/0".to_string())]);
    }

    #[test]
    fn root_then_refined_type_is_harmless_and_refines() {
        // AREA is first a root, then a SURFACE: an AREA object fits a SURFACE slot.
        let c = codes(&with(
            r#""SURFACE", "AREA", "AREA: SURFACE", "A""#,
            r#""p(x: A)", "on(s: SURFACE)""#,
            r#"{"signature": "go(x: A, s: AREA)", "preconditions": ["p(x)", "on(s)"], "effects": ["not p(x)"]}"#,
            r#""a1: A", "r: AREA""#,
            r#""p(a1)", "on(r)""#,
            r#""not p(a1)""#,
        ));
        assert!(c.is_empty(), "{c:?}");
    }

    #[test]
    fn object_type_may_be_declared_but_not_given_a_parent() {
        let ok = codes(&one_predicate(
            r#""OBJECT", "A: OBJECT""#,
            r#""p(a1)""#,
            r#""not p(a1)""#,
        ));
        assert!(ok.is_empty(), "{ok:?}");
        let bad = codes(&one_predicate(
            r#""A", "OBJECT: A""#,
            r#""p(a1)""#,
            r#""not p(a1)""#,
        ));
        assert_eq!(bad, vec![(Code::ReservedName, "/types/1".to_string())]);
    }

    #[test]
    fn goal_reachability_follows_polarity() {
        // p is only ever deleted: a positive goal p(a1) (false in init) cannot be reached.
        let c = codes(&one_predicate(r#""A""#, "", r#""p(a1)""#));
        assert_eq!(
            c,
            vec![(
                Code::UnreachableGoalPredicate,
                "/problem/goal/0".to_string()
            )]
        );
        // ... while its negation, true in init here, is trivially reached.
        let c = codes(&one_predicate(r#""A""#, "", r#""not p(a1)""#));
        assert_eq!(
            c,
            vec![(Code::GoalTrueInInit, "/problem/goal/0".to_string())]
        );
    }

    #[test]
    fn question_mark_parameters_are_invalid_names() {
        let act =
            r#"{"signature": "go(?x: A)", "preconditions": ["p(?x)"], "effects": ["not p(?x)"]}"#;
        let c = codes(&with(
            r#""A""#,
            r#""p(x: A)""#,
            act,
            r#""a1: A""#,
            r#""p(a1)""#,
            r#""not p(a1)""#,
        ));
        assert_eq!(
            c,
            vec![(Code::InvalidName, "/actions/0/signature".to_string())]
        );
    }

    #[test]
    fn parameter_named_like_a_constant_clashes() {
        let text = one_predicate(r#""A""#, r#""p(a1)""#, r#""not p(a1)""#)
            .replace(r#""types""#, r#""constants": ["x: A"], "types""#);
        let c = codes(&text);
        assert_eq!(
            c,
            vec![(Code::NameClash, "/actions/0/signature".to_string())]
        );
    }
}
