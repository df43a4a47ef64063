//! One test per check code: a fixture derived from the clean gripper base triggers exactly that code,
//! at the expected JSON pointer; plus the clean cases that must raise nothing.

use pddl_forge::check::{check, check_text};
use pddl_forge::diagnostic::{Code, Diagnostic, Severity};
use pddl_forge::model::{read_model, Model};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

fn fixture_text(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/check")
        .join(format!("{name}.json"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()))
}

fn model(text: &str) -> Model {
    let out = read_model(text);
    assert!(out.diagnostics.is_empty(), "reader: {:?}", out.diagnostics);
    out.model.expect("a model")
}

/// The clean base with a change applied to its JSON.
fn base_with(f: impl FnOnce(&mut Value)) -> Model {
    let mut v: Value = serde_json::from_str(&fixture_text("base")).expect("base is JSON");
    f(&mut v);
    model(&v.to_string())
}

fn set(v: &mut Value, pointer: &str, to: &str) {
    *v.pointer_mut(pointer).expect("pointer into the base") = Value::String(to.into());
}

fn insert(v: &mut Value, list: &str, at: usize, s: &str) {
    v.pointer_mut(list)
        .and_then(Value::as_array_mut)
        .expect("a list in the base")
        .insert(at, Value::String(s.into()));
}

fn codes(diags: &[Diagnostic]) -> BTreeSet<Code> {
    diags.iter().map(|d| d.code).collect()
}

/// Checks the fixture named after the code: exactly that code, first at `path`, with a message
/// and a suggestion. Returns the diagnostics of that code.
fn exactly(code: &str, path: &str) -> Vec<Diagnostic> {
    let want = Code::parse(code).expect("a known code");
    let diags = check(&model(&fixture_text(code)));
    assert_eq!(
        codes(&diags),
        BTreeSet::from([want]),
        "fixture {code}: {diags:#?}"
    );
    assert_eq!(diags[0].path, path, "{:#?}", diags[0]);
    for d in &diags {
        assert_eq!(d.severity, want.severity());
        assert_eq!(d.kind(), want.kind());
        assert!(!d.message.is_empty() && !d.suggestion.is_empty());
    }
    diags
}

#[test]
fn clean_base_raises_nothing() {
    let diags = check(&model(&fixture_text("base")));
    assert!(diags.is_empty(), "{diags:#?}");
}

#[test]
fn parameter_named_like_its_type_is_that_parameter() {
    let m = model(
        r#"{"domain": "d", "types": ["ROOM"], "predicates": ["at_robby(room: ROOM)"],
        "actions": [{"signature": "go(room: ROOM)", "preconditions": ["not at_robby(room)"],
                     "effects": ["at_robby(room)"]}],
        "problem": {"name": "p", "objects": ["r1: ROOM"], "init": [], "goal": ["at_robby(r1)"]}}"#,
    );
    let diags = check(&m);
    assert!(diags.is_empty(), "{diags:#?}");
}

// ---------------------------------------------------------------- Table I

#[test]
fn wrong_type_use() {
    let d = exactly("wrong-type-use", "/actions/1/preconditions/0");
    assert_eq!(d.len(), 1);
    assert!(d[0].message.contains("predicate 'at'"), "{}", d[0].message);
    assert!(d[0]
        .message
        .contains("'room' of type 'ROOM' is argument 1 where 'BALL' is expected"));
}

#[test]
fn undeclared_parameter() {
    let d = exactly("undeclared-parameter", "/actions/2/preconditions/1");
    assert_eq!(
        d[0].message,
        "The parameter 'place' is not included in the signature of action 'drop'."
    );
}

#[test]
fn type_as_parameter() {
    let d = exactly("type-as-parameter", "/actions/1/preconditions/1");
    assert_eq!(
        d[0].message,
        "In predicate 'at_robby' the parameter 'ROOM' is a type while a parameter name is expected."
    );
    assert!(d[0]
        .suggestion
        .contains("action signature 'pick' (such as 'room')"));
}

#[test]
fn undefined_type_in_predicate() {
    let d = exactly("undefined-type-in-predicate", "/predicates/2");
    assert_eq!(
        d[0].message,
        "In predicate 'free' the type 'HAND' is undefined."
    );
}

#[test]
fn undefined_object() {
    let d = exactly("undefined-object", "/problem/init/1");
    assert_eq!(
        d[0].message,
        "In initial state or goal the parameter 'ball2' is not defined."
    );
}

#[test]
fn type_not_in_signature() {
    let d = exactly("type-not-in-signature", "/actions/0/preconditions/1");
    assert_eq!(d[0].message, "In predicate 'free' the type 'GRIPPER' is not defined as parameter name in the action signature 'move'.");
}

#[test]
fn predicate_without_parameters() {
    let d = exactly("predicate-without-parameters", "/predicates/4");
    assert_eq!(d[0].message, "The predicate 'handempty' has no parameters.");
    assert!(d[0].suggestion.contains("signature of action 'pick'"));
}

#[test]
fn action_without_parameters() {
    let d = exactly("action-without-parameters", "/actions/3/signature");
    assert_eq!(d[0].message, "The action 'wait' has no parameters.");
}

#[test]
fn predicate_mismatch() {
    let d = exactly("predicate-mismatch", "/problem/init/2");
    assert!(
        d[0].message
            .contains("'rooma' of type 'ROOM' is argument 1 where 'GRIPPER' is expected"),
        "{}",
        d[0].message
    );
}

#[test]
fn predicate_mismatch_on_arity_inside_an_action() {
    let m = base_with(|v| set(v, "/actions/1/preconditions/2", "free(gripper, room)"));
    let diags = check(&m);
    assert_eq!(codes(&diags), BTreeSet::from([Code::PredicateMismatch]));
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].path, "/actions/1/preconditions/2");
    assert!(diags[0]
        .message
        .contains("defined with 1 parameter but used with 2 arguments"));
}

#[test]
fn wrong_type_form() {
    let d = exactly("wrong-type-form", "/types/2");
    assert_eq!(d.len(), 1);
    assert_eq!(
        d[0].message,
        "The type 'Gripper' is not written in upper case."
    );
}

#[test]
fn missing_predicate() {
    let d = exactly("missing-predicate", "/actions/1/preconditions/3");
    assert_eq!(d[0].message, "The predicate 'clean' has not been defined.");
}

#[test]
fn duplicated_predicate() {
    let d = exactly("duplicated-predicate", "/predicates/4");
    assert_eq!(d[0].message, "The predicate 'at' has already been defined.");
}

#[test]
fn unusable_init_predicate() {
    let d = exactly("unusable-init-predicate", "/problem/init/3");
    assert_eq!(
        d[0].message,
        "The Initial State predicate 'heavy' is not present in the preconditions of any action."
    );
}

#[test]
fn untyped_parameter() {
    let d = exactly("untyped-parameter", "/actions/1/signature");
    assert_eq!(
        d[0].message,
        "The parameter 'ball' do not have a type in the signature of action 'pick'."
    );
}

#[test]
fn undefined_type() {
    let d = exactly("undefined-type", "/problem/objects/3");
    assert_eq!(d[0].message, "The type name 'HAND' is not defined.");
}

#[test]
fn object_multiple_types() {
    let d = exactly("object-multiple-types", "/problem/objects/4");
    assert_eq!(
        d[0].message,
        "The object 'left' is at least of type 'GRIPPER' and 'ROOM'."
    );
}

#[test]
fn wrong_object_name() {
    let d = exactly("wrong-object-name", "/problem/objects/2");
    assert_eq!(
        d[0].message,
        "The object 'ball' has the same name as type 'BALL'."
    );
}

#[test]
fn unreachable_goal_predicate() {
    let d = exactly("unreachable-goal-predicate", "/problem/goal/1");
    assert_eq!(
        d[0].message,
        "The goal predicate 'painted' is not present in the effect of any action."
    );
}

#[test]
fn duplicated_action() {
    let d = exactly("duplicated-action", "/actions/3/signature");
    assert!(d[0]
        .message
        .starts_with("The action 'move' has already been defined"));
}

#[test]
fn duplicated_parameter() {
    let d = exactly("duplicated-parameter", "/actions/0/signature");
    assert_eq!(d.len(), 1);
    assert_eq!(
        d[0].message,
        "The parameter 'to' is duplicated in signature of action 'move'."
    );
}

// ---------------------------------------------------------------- our own checks

#[test]
fn type_cycle() {
    let d = exactly("type-cycle", "/types/1");
    assert_eq!(d.len(), 1);
    assert!(
        d[0].message.contains("BALL -> TOY -> BALL"),
        "{}",
        d[0].message
    );
}

#[test]
fn duplicated_type() {
    let d = exactly("duplicated-type", "/types/4");
    assert!(d[0].message.contains("'PLACE'") && d[0].message.contains("'BALL'"));
}

#[test]
fn reserved_name() {
    exactly("reserved-name", "/actions/0/signature");
}

#[test]
fn invalid_name() {
    let d = exactly("invalid-name", "/problem/objects/2");
    assert_eq!(d[0].message, "The object '1ball' is not a valid PDDL name.");
}

#[test]
fn name_clash() {
    let d = exactly("name-clash", "/problem/objects/3");
    assert!(d[0].message.contains("constant 'left' of type 'BALL'"));
}

#[test]
fn duplicated_object() {
    exactly("duplicated-object", "/problem/objects/4");
}

#[test]
fn unused_predicate() {
    let d = exactly("unused-predicate", "/predicates/4");
    assert!(d[0].message.contains("'painted'"));
}

#[test]
fn goal_true_in_init() {
    let d = exactly("goal-true-in-init", "/problem/goal/1");
    assert!(d[0].message.contains("'at_robby(rooma)'"));
}

#[test]
fn empty_goal() {
    exactly("empty-goal", "/problem/goal");
}

#[test]
fn negative_init() {
    let d = exactly("negative-init", "/problem/init/3");
    assert!(d[0].message.contains("'not at(ball1, roomb)'"));
}

#[test]
fn equality_effect() {
    let d = exactly("equality-effect", "/actions/0/effects/2");
    assert_eq!(
        d[0].message,
        "The effect 'from != to' of action 'move' is an equality: an action cannot make two objects equal or different."
    );
}

#[test]
fn undefined_function() {
    let d = exactly("undefined-function", "/actions/0/cost");
    assert_eq!(
        d[0].message,
        "The function 'distance' used in the cost of action 'move' has not been defined."
    );
}

#[test]
fn function_mismatch() {
    let d = exactly("function-mismatch", "/actions/0/cost");
    assert!(
        d[0].message
            .contains("it is defined with 2 parameters but used with 1 argument"),
        "{}",
        d[0].message
    );
}

#[test]
fn missing_function_value() {
    let d = exactly("missing-function-value", "/actions/0/cost");
    assert_eq!(d.len(), 1);
    assert!(
        d[0].message
            .contains("no value to 'distance(rooma, rooma)' (and 3 other terms)"),
        "{}",
        d[0].message
    );
    assert!(
        d[0].message.contains("can never have its cost"),
        "{}",
        d[0].message
    );
}

#[test]
fn total_cost_in_cost() {
    let d = exactly("total-cost-in-cost", "/actions/0/cost");
    assert!(d[0].message.contains("'move'"), "{}", d[0].message);
}

#[test]
fn conflicting_function_value() {
    let d = exactly("conflicting-function-value", "/problem/init/7");
    assert_eq!(d.len(), 1);
    assert!(
        d[0].message
            .contains("'distance(rooma, roomb)' the value 5, but it already gives it the value 1 (at /problem/init/4)"),
        "{}",
        d[0].message
    );
}

#[test]
fn cost_out_of_range() {
    let d = exactly("cost-out-of-range", "/problem/init/4");
    assert!(
        d[0].message.contains("2147483648") && d[0].message.contains("2147483646"),
        "{}",
        d[0].message
    );
    // A whole-number cost: 2^31 - 2 is the largest Fast Downward plans with, 2^31 - 1 its infinity.
    let cost = |n: u64| {
        let diags = check(&base_with(|v| {
            v["actions"][0]["cost"] = Value::from(n);
        }));
        diags
            .into_iter()
            .map(|d| (d.code, d.path))
            .collect::<Vec<_>>()
    };
    assert_eq!(cost(2_147_483_646), vec![]);
    for n in [2_147_483_647, 2_147_483_648, u64::MAX] {
        assert_eq!(
            cost(n),
            vec![(Code::CostOutOfRange, "/actions/0/cost".to_string())],
            "{n}"
        );
    }
}

#[test]
fn unstratified_derived() {
    let d = exactly("unstratified-derived", "/derived/0/formula");
    assert_eq!(d.len(), 1);
    assert!(
        d[0].message.contains("'open'") && d[0].message.contains("'not blocked'"),
        "{}",
        d[0].message
    );
}

#[test]
fn a_type_named_number_is_reserved() {
    let diags = check(&base_with(|v| {
        let text = v.to_string().replace("GRIPPER", "NUMBER");
        *v = serde_json::from_str(&text).expect("still JSON");
    }));
    let got: Vec<_> = diags.iter().map(|d| (d.code, d.path.as_str())).collect();
    assert_eq!(got, vec![(Code::ReservedName, "/types/2")], "{diags:#?}");
}

#[test]
fn case_clash() {
    let d = exactly("case-clash", "/actions/3/signature");
    assert_eq!(
        d[0].message,
        "The action 'Move' differs from the action 'move' (at /actions/0/signature) only in case: PDDL reads names ignoring case, so both are one name there."
    );
}

/// The errors of the base changed by `f`, with their messages.
fn errors_of(f: impl FnOnce(&mut Value)) -> Vec<(Code, String, String)> {
    check(&base_with(f))
        .into_iter()
        .filter(|d| d.is_error())
        .map(|d| (d.code, d.path, d.message))
        .collect()
}

/// What is changed, the change, where the error is, and what its message names.
type Case = (
    &'static str,
    Box<dyn FnOnce(&mut Value)>,
    &'static str,
    [&'static str; 2],
);

#[test]
fn every_pair_that_differs_only_in_case_is_an_error_naming_both() {
    let cases: Vec<Case> = vec![
        (
            "parameters",
            Box::new(|v| {
                set(v, "/actions/0/signature", "move(from: ROOM, From: ROOM)");
                set(v, "/actions/0/effects/0", "at_robby(From)");
            }),
            "/actions/0/signature",
            ["'From'", "'from'"],
        ),
        (
            "objects",
            Box::new(|v| insert(v, "/problem/objects", 4, "Ball1: BALL")),
            "/problem/objects/4",
            ["object 'Ball1'", "object 'ball1' (at /problem/objects/2)"],
        ),
        (
            "predicates",
            Box::new(|v| {
                insert(v, "/predicates", 4, "At(ball: BALL, room: ROOM)");
                insert(v, "/problem/init", 3, "At(ball1, roomb)");
            }),
            "/predicates/4",
            ["predicate 'At'", "predicate 'at' (at /predicates/1)"],
        ),
        (
            "actions",
            Box::new(|v| {
                let mut m = v["actions"][0].clone();
                m["signature"] = Value::from("Move(from: ROOM, to: ROOM)");
                v["actions"].as_array_mut().expect("actions").push(m);
            }),
            "/actions/3/signature",
            ["action 'Move'", "action 'move' (at /actions/0/signature)"],
        ),
        (
            "an object and a constant",
            Box::new(|v| v["constants"] = serde_json::json!(["Left: GRIPPER"])),
            "/problem/objects/3",
            ["object 'left'", "constant 'Left' (at /constants/0)"],
        ),
        (
            "a quantified variable and a parameter",
            Box::new(|v| {
                insert(
                    v,
                    "/actions/0/preconditions",
                    1,
                    "not exists(FROM: ROOM): and(at_robby(FROM), FROM != from)",
                )
            }),
            "/actions/0/preconditions/1",
            ["variable 'FROM'", "'from'"],
        ),
        (
            "functions",
            Box::new(|v| {
                v["functions"] = serde_json::json!(["dist(a: ROOM)", "Dist(a: ROOM)"]);
                v["actions"][0]["cost"] = Value::from("dist(to)");
                v["actions"][1]["cost"] = Value::from("Dist(room)");
                v["problem"]["init"].as_array_mut().expect("init").extend(
                    ["dist(rooma) = 1", "dist(roomb) = 1", "Dist(rooma) = 1"].map(Value::from),
                );
            }),
            "/functions/1",
            ["function 'Dist'", "function 'dist' (at /functions/0)"],
        ),
    ];
    for (what, f, path, named) in cases {
        let e = errors_of(f);
        assert_eq!(e.len(), 1, "{what}: {e:#?}");
        assert_eq!((e[0].0, e[0].1.as_str()), (Code::CaseClash, path), "{what}");
        for n in named {
            assert!(e[0].2.contains(n), "{what}: {n} not in {}", e[0].2);
        }
    }
    // Types: the later one is also not upper case (wrong-type-form).
    let e = errors_of(|v| insert(v, "/types", 3, "Ball"));
    assert!(
        e.iter().any(|(c, p, m)| *c == Code::CaseClash
            && p == "/types/3"
            && m.contains("type 'Ball'")
            && m.contains("type 'BALL' (at /types/1)")),
        "{e:#?}"
    );
}

#[test]
fn a_reference_in_another_case_is_the_declared_name() {
    // PDDL reads `AT_ROBBY(From)` as `at_robby(from)`: the reader gives each reference the
    // spelling of its one declaration, so every consumer sees the declared name.
    let m = base_with(|v| {
        set(v, "/actions/0/preconditions/0", "AT_ROBBY(From)");
        set(v, "/actions/0/effects/0", "At_Robby(TO)");
        set(v, "/actions/1/preconditions/2", "Free(gripper)");
        set(v, "/problem/init/1", "AT(Ball1, RoomA)");
        set(v, "/problem/goal/0", "at(BALL1, ROOMB)");
    });
    let diags = check(&m);
    assert!(diags.is_empty(), "{diags:#?}");
    assert_eq!(m.actions[0].preconditions[0].to_string(), "at_robby(from)");
    assert_eq!(m.actions[0].effects[0].to_string(), "at_robby(to)");
    assert_eq!(m.problem.init[1].to_string(), "at(ball1, rooma)");
    assert_eq!(m.problem.goal[0].to_string(), "at(ball1, roomb)");
    // An argument naming a type in another case stays Table I's type used as a parameter.
    let e = errors_of(|v| set(v, "/actions/1/preconditions/1", "at_robby(Room)"));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert_eq!(e[0].0, Code::TypeAsParameter);
}

/// Every code `check` emits (Table I, then our own).
const CHECK_CODES: &[&str] = &[
    "wrong-type-use",
    "undeclared-parameter",
    "type-as-parameter",
    "undefined-type-in-predicate",
    "undefined-object",
    "type-not-in-signature",
    "predicate-without-parameters",
    "action-without-parameters",
    "predicate-mismatch",
    "wrong-type-form",
    "missing-predicate",
    "duplicated-predicate",
    "unusable-init-predicate",
    "untyped-parameter",
    "undefined-type",
    "object-multiple-types",
    "wrong-object-name",
    "unreachable-goal-predicate",
    "duplicated-action",
    "duplicated-parameter",
    "type-cycle",
    "duplicated-type",
    "reserved-name",
    "invalid-name",
    "name-clash",
    "duplicated-object",
    "unused-predicate",
    "goal-true-in-init",
    "empty-goal",
    "negative-init",
    "equality-effect",
    "undefined-function",
    "function-mismatch",
    "missing-function-value",
    "total-cost-in-cost",
    "conflicting-function-value",
    "cost-out-of-range",
    "unstratified-derived",
    "case-clash",
];

#[test]
fn every_check_code_is_known_and_has_a_fixture() {
    for code in CHECK_CODES {
        assert!(Code::parse(code).is_some(), "{code} is not a Code");
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/check")
            .join(format!("{code}.json"));
        assert!(p.exists(), "no fixture for {code}");
    }
}

// ---------------------------------------------------------------- semantics

#[test]
fn check_text_puts_reader_diagnostics_first() {
    let text = fixture_text("missing-predicate").replace("\"at_robby(from)\"", "\"at_robby(from\"");
    let (m, diags) = check_text(&text);
    assert!(m.is_some());
    assert_eq!(diags[0].code, Code::SyntaxError);
    assert!(diags.iter().any(|d| d.code == Code::MissingPredicate));
}

#[test]
fn missing_predicate_does_not_cascade() {
    let m = base_with(|v| insert(v, "/actions/1/preconditions", 3, "att(ball, room, room)"));
    let diags = check(&m);
    assert_eq!(codes(&diags), BTreeSet::from([Code::MissingPredicate]));
    assert_eq!(diags.len(), 1);
}

#[test]
fn equality_is_not_a_predicate_but_its_arguments_are_checked() {
    let m = base_with(|v| {
        insert(v, "/actions/0/preconditions", 0, "from != to");
        insert(v, "/actions/0/preconditions", 1, "from != there");
    });
    let diags = check(&m);
    assert_eq!(
        codes(&diags),
        BTreeSet::from([Code::UndeclaredParameter]),
        "{diags:#?}"
    );
    assert_eq!(diags[0].path, "/actions/0/preconditions/1");
}

#[test]
fn constants_are_valid_arguments_and_subtypes_fit() {
    let m = model(
        r#"{"domain": "d", "types": ["PLACE", "ROOM: PLACE", "THING"], "constants": ["kitchen: ROOM"],
        "predicates": ["at(t: THING, p: PLACE)", "in(t: THING | ROOM)"],
        "actions": [{"signature": "put(t: THING, r: ROOM)", "preconditions": ["at(t, kitchen)", "in(r)"],
                     "effects": ["at(t, r)", "not at(t, kitchen)", "in(kitchen)"]}],
        "problem": {"name": "p", "objects": ["box: THING", "hall: ROOM"],
                    "init": ["at(box, kitchen)", "in(hall)"], "goal": ["at(box, hall)"]}}"#,
    );
    let diags = check(&m);
    assert!(diags.is_empty(), "{diags:#?}");
}

#[test]
fn either_parameter_must_fit_with_every_type() {
    let m = model(
        r#"{"domain": "d", "types": ["A", "B"], "predicates": ["p(x: A)", "q(x: A | B)"],
        "actions": [{"signature": "act(x: A | B)", "preconditions": ["q(x)", "p(x)"], "effects": ["not p(x)"]}],
        "problem": {"name": "p", "objects": ["a1: A"], "init": ["p(a1)", "q(a1)"], "goal": ["not p(a1)"]}}"#,
    );
    let diags = check(&m);
    assert_eq!(
        codes(&diags),
        BTreeSet::from([Code::WrongTypeUse]),
        "{diags:#?}"
    );
    let paths: Vec<&str> = diags.iter().map(|d| d.path.as_str()).collect();
    assert_eq!(
        paths,
        ["/actions/0/preconditions/1", "/actions/0/effects/0"]
    );
}

#[test]
fn type_named_in_another_case_is_read_as_the_type() {
    let m = base_with(|v| set(v, "/actions/1/preconditions/0", "at(Ball, room)"));
    let diags = check(&m);
    assert_eq!(
        codes(&diags),
        BTreeSet::from([Code::TypeAsParameter]),
        "{diags:#?}"
    );
}

#[test]
fn problem_object_inside_an_action_is_undeclared_and_says_why() {
    let m = base_with(|v| set(v, "/actions/0/effects/0", "at_robby(roomb)"));
    let diags = check(&m);
    assert_eq!(
        codes(&diags),
        BTreeSet::from([Code::UndeclaredParameter]),
        "{diags:#?}"
    );
    assert!(diags[0]
        .message
        .contains("'roomb' is an object of the problem"));
}

#[test]
fn imported_ipc_style_model_raises_no_errors() {
    // Hyphenated names, digits in types, OBJECT for untyped things, a declared OBJECT type (as
    // grippers does), a type refined from root to a real parent (as Storage does), a predicate and
    // an action without parameters, an `either` predicate slot.
    let m = model(
        r#"{"domain": "storage-propositional",
        "types": ["OBJECT", "SURFACE", "AREA", "CAR-1", "STOREAREA: AREA", "AREA: SURFACE", "CRATE: SURFACE"],
        "constants": ["depot-1: CAR-1"],
        "predicates": ["at-robby(x: OBJECT)", "in(x: STOREAREA | CRATE, c: CAR-1)", "handempty()", "on(c: CRATE, s: SURFACE)"],
        "actions": [
          {"signature": "lift(c: CRATE, a: STOREAREA, x: OBJECT)", "preconditions": ["handempty", "at-robby(x)", "on(c, a)", "in(a, depot-1)"],
           "effects": ["not handempty", "in(c, depot-1)", "not on(c, a)"]},
          {"signature": "reset", "preconditions": [], "effects": ["handempty"]}
        ],
        "problem": {"name": "p01", "objects": ["c1: CRATE", "s1: STOREAREA", "r: OBJECT"],
                    "init": ["handempty", "at-robby(r)", "on(c1, s1)", "in(s1, depot-1)"],
                    "goal": ["in(c1, depot-1)"]}}"#,
    );
    let diags = check(&m);
    let errors: Vec<_> = diags.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    assert_eq!(
        codes(&diags),
        BTreeSet::from([
            Code::PredicateWithoutParameters,
            Code::ActionWithoutParameters
        ])
    );
    assert!(diags.iter().all(|d| d.severity == Severity::Warning));
}

#[test]
fn output_is_in_model_order_and_deterministic() {
    let text = fixture_text("base")
        .replace("\"ROOM\",", "\"room\",")
        .replace("\"at(ball1, roomb)\"", "\"at(ball9, roomb)\"");
    let m = model(&text);
    let a = check(&m);
    let b = check(&m);
    assert_eq!(a, b);
    let paths: Vec<&str> = a.iter().map(|d| d.path.as_str()).collect();
    assert_eq!(paths.first(), Some(&"/types/0"));
    assert_eq!(paths.last(), Some(&"/problem/goal/0"));
}

/// A generated model: `actions` actions over `predicates` predicates and 10 types, all consistent.
fn generated(actions: usize, predicates: usize) -> Model {
    use pddl_forge::model::{Action, Literal, ObjectDecl, Param, PredicateDecl, Problem, TypeDecl};
    let ty = |i: usize| format!("T{}", i % 10);
    let mut m = Model {
        domain: "generated".into(),
        types: (0..10)
            .map(|i| TypeDecl {
                name: ty(i),
                parent: None,
            })
            .collect(),
        ..Model::default()
    };
    m.predicates = (0..predicates)
        .map(|i| PredicateDecl {
            name: format!("p{i}"),
            params: vec![Param::new("a", ty(i)), Param::new("b", ty(i + 1))],
        })
        .collect();
    m.actions = (0..actions)
        .map(|i| {
            let p = i % predicates;
            let params = vec![Param::new("x", ty(p)), Param::new("y", ty(p + 1))];
            let lit = |k: usize, neg: bool| Literal {
                negated: neg,
                predicate: format!("p{}", (p + 10 * k) % predicates),
                args: vec!["x".into(), "y".into()],
            };
            Action {
                name: format!("act{i}"),
                params,
                description: None,
                preconditions: vec![lit(0, false), lit(1, false), lit(2, true)],
                effects: vec![lit(0, true), lit(3, false)],
                ..Action::default()
            }
        })
        .collect();
    m.problem = Problem {
        name: "gen".into(),
        objects: (0..10)
            .map(|i| ObjectDecl::new(format!("o{i}"), ty(i)))
            .collect(),
        init: (0..predicates)
            .map(|i| {
                Literal::pos(
                    format!("p{i}"),
                    &[&format!("o{}", i % 10), &format!("o{}", (i + 1) % 10)],
                )
            })
            .collect(),
        goal: vec![Literal::neg("p0", &["o0", "o1"])],
        ..Problem::default()
    };
    m
}

#[test]
fn large_model_checks_cleanly() {
    // Speed is measured by `cargo bench --bench core`, not here (the machine is shared and noisy).
    let m = generated(10_000, 1_000);
    let diags = check(&m);
    assert!(diags.is_empty(), "{:#?}", &diags[..diags.len().min(5)]);
}
