//! Each deterministic repair on a fixture: the target diagnostic is gone afterwards, and the edit
//! list says what changed.

use pddl_forge::check::{check, repair, Edit};
use pddl_forge::diagnostic::Code;
use pddl_forge::model::{read_model, Model, ObjectDecl, Param, TypeDecl};
use serde_json::Value;
use std::path::Path;

fn fixture(name: &str) -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/check")
        .join(format!("{name}.json"));
    let text =
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
    serde_json::from_str(&text).expect("fixture is JSON")
}

fn model(v: &Value) -> Model {
    let out = read_model(&v.to_string());
    assert!(out.diagnostics.is_empty(), "reader: {:?}", out.diagnostics);
    out.model.expect("a model")
}

fn set(v: &mut Value, pointer: &str, to: &str) {
    *v.pointer_mut(pointer).expect("pointer into the fixture") = Value::String(to.into());
}

fn has(m: &Model, code: Code) -> bool {
    check(m).iter().any(|d| d.code == code)
}

/// Repairs the model, asserting the code was there before and is gone after; returns the repair.
fn repaired(m: &Model, code: Code) -> (Model, Vec<Edit>) {
    assert!(has(m, code), "{code} not raised before the repair");
    let r = repair(m);
    let after = check(&r.model);
    assert!(
        !after.iter().any(|d| d.code == code),
        "{code} still raised after the repair: {after:#?}"
    );
    (r.model, r.edits)
}

#[test]
fn clean_model_needs_no_edit() {
    let m = model(&fixture("base"));
    let r = repair(&m);
    assert!(r.edits.is_empty());
    assert_eq!(r.model, m);
}

#[test]
fn wrong_type_form_renames_the_type_everywhere() {
    let m = model(&fixture("wrong-type-form"));
    let (m2, edits) = repaired(&m, Code::WrongTypeForm);
    assert!(check(&m2).is_empty(), "{:#?}", check(&m2));
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0].code, Code::WrongTypeForm);
    assert_eq!(edits[0].path, "/types/2");
    assert_eq!(
        edits[0].description,
        "Renamed the type 'Gripper' to 'GRIPPER' everywhere (1 declaration and 5 uses)."
    );
    assert_eq!(m2.problem.objects[3], ObjectDecl::new("left", "GRIPPER"));
    assert_eq!(m2, model(&fixture("base")));
}

#[test]
fn wrong_type_form_is_left_alone_when_the_upper_case_name_is_taken() {
    let mut v = fixture("base");
    v["types"]
        .as_array_mut()
        .expect("types")
        .push("Ball".into());
    let m = model(&v);
    assert!(has(&m, Code::WrongTypeForm));
    let r = repair(&m);
    assert!(r.edits.is_empty(), "{:#?}", r.edits);
    assert!(has(&r.model, Code::WrongTypeForm));
}

#[test]
fn exact_duplicate_predicate_is_dropped() {
    let m = model(&fixture("duplicated-predicate"));
    let (m2, edits) = repaired(&m, Code::DuplicatedPredicate);
    assert!(check(&m2).is_empty());
    assert_eq!(m2.predicates.len(), 4);
    assert_eq!(
        edits,
        vec![Edit {
            code: Code::DuplicatedPredicate,
            path: "/predicates/4".into(),
            description: "Removed the predicate 'at(ball: BALL, room: ROOM)', an exact copy of the definition at /predicates/1.".into(),
        }]
    );
}

#[test]
fn different_duplicate_predicate_is_kept() {
    let mut v = fixture("duplicated-predicate");
    set(&mut v, "/predicates/4", "at(ball: BALL, gripper: GRIPPER)");
    let m = model(&v);
    let r = repair(&m);
    assert!(r.edits.is_empty());
    assert!(has(&r.model, Code::DuplicatedPredicate));
}

#[test]
fn exact_duplicate_action_is_dropped() {
    let m = model(&fixture("duplicated-action"));
    let (m2, edits) = repaired(&m, Code::DuplicatedAction);
    assert!(check(&m2).is_empty());
    assert_eq!(m2.actions.len(), 3);
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0].path, "/actions/3");
    assert_eq!(
        edits[0].description,
        "Removed the action 'move(from: ROOM, to: ROOM)', an exact copy of the action at /actions/0."
    );
}

#[test]
fn undeclared_type_is_declared_as_a_root_type() {
    let mut v = fixture("base");
    v["types"] = serde_json::json!(["BALL", "GRIPPER"]);
    let m = model(&v);
    assert!(has(&m, Code::UndefinedTypeInPredicate));
    let (m2, edits) = repaired(&m, Code::UndefinedType);
    assert!(check(&m2).is_empty(), "{:#?}", check(&m2));
    assert_eq!(
        m2.types[2],
        TypeDecl {
            name: "ROOM".into(),
            parent: None
        }
    );
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0].code, Code::UndefinedTypeInPredicate);
    assert_eq!(edits[0].path, "/types/2");
    assert_eq!(
        edits[0].description,
        "Declared the type 'ROOM', used at /predicates/0 but not defined, as a root type (without parent)."
    );
}

#[test]
fn type_written_in_another_case_is_rewritten_to_the_declared_one() {
    let mut v = fixture("base");
    set(&mut v, "/actions/0/signature", "move(from: Room, to: ROOM)");
    set(&mut v, "/problem/objects/1", "roomb: Room");
    let m = model(&v);
    let (m2, edits) = repaired(&m, Code::UndefinedType);
    assert!(check(&m2).is_empty());
    assert_eq!(m2.types.len(), 3, "nothing declared");
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0].path, "/actions/0/signature");
    assert_eq!(
        edits[0].description,
        "Replaced the undefined type 'Room' with the defined type 'ROOM' (2 uses)."
    );
}

#[test]
fn undeclared_lower_case_type_is_declared_then_upper_cased() {
    let mut v = fixture("base");
    v["types"] = serde_json::json!(["BALL", "GRIPPER"]);
    let s = v.to_string().replace("ROOM", "room");
    let m = model(&serde_json::from_str(&s).expect("json"));
    let r = repair(&m);
    assert!(check(&r.model).is_empty(), "{:#?}", check(&r.model));
    let codes: Vec<Code> = r.edits.iter().map(|e| e.code).collect();
    assert_eq!(codes, [Code::UndefinedTypeInPredicate, Code::WrongTypeForm]);
    // Same as the clean base, except that ROOM is now declared last.
    assert_eq!(
        r.model.types[2],
        TypeDecl {
            name: "ROOM".into(),
            parent: None
        }
    );
    let base = model(&fixture("base"));
    assert_eq!(
        r.model,
        Model {
            types: r.model.types.clone(),
            ..base
        }
    );
}

#[test]
fn untyped_parameter_gets_the_type_its_uses_imply() {
    let m = model(&fixture("untyped-parameter"));
    let (m2, edits) = repaired(&m, Code::UntypedParameter);
    assert!(check(&m2).is_empty());
    assert_eq!(m2.actions[1].params[0], Param::new("ball", "BALL"));
    assert_eq!(
        edits,
        vec![Edit {
            code: Code::UntypedParameter,
            path: "/actions/1/signature".into(),
            description: "Gave the parameter 'ball' of action 'pick' the type 'BALL', the type its uses in the preconditions and effects require.".into(),
        }]
    );
}

#[test]
fn untyped_parameter_with_conflicting_uses_is_left_alone() {
    let mut v = fixture("untyped-parameter");
    set(&mut v, "/actions/1/preconditions/2", "free(ball)");
    let m = model(&v);
    let r = repair(&m);
    assert!(r.edits.is_empty(), "{:#?}", r.edits);
    assert!(has(&r.model, Code::UntypedParameter));
}

#[test]
fn untyped_parameter_takes_the_most_specific_type_of_a_chain() {
    let m = model(&serde_json::json!({
        "domain": "d", "types": ["THING", "BALL: THING"],
        "predicates": ["held(t: THING)", "round(b: BALL)"],
        "actions": [{"signature": "roll(x)", "preconditions": ["held(x)", "round(x)"], "effects": ["not held(x)"]}],
        "problem": {"name": "p", "objects": ["b1: BALL"], "init": ["held(b1)", "round(b1)"], "goal": ["not held(b1)"]}
    }));
    let (m2, _) = repaired(&m, Code::UntypedParameter);
    assert_eq!(m2.actions[0].params[0], Param::new("x", "BALL"));
    assert!(check(&m2).is_empty(), "{:#?}", check(&m2));
}

#[test]
fn wrong_object_name_renames_the_object_everywhere() {
    let m = model(&fixture("wrong-object-name"));
    let (m2, edits) = repaired(&m, Code::WrongObjectName);
    assert!(check(&m2).is_empty());
    assert_eq!(m2, model(&fixture("base")));
    assert_eq!(
        edits,
        vec![Edit {
            code: Code::WrongObjectName,
            path: "/problem/objects/2".into(),
            description: "Renamed the object 'ball' to 'ball1' everywhere (2 uses in the initial state and goal), since 'ball' is also the name of a type.".into(),
        }]
    );
}

#[test]
fn wrong_object_name_picks_a_fresh_name() {
    let mut v = fixture("wrong-object-name");
    v["problem"]["objects"]
        .as_array_mut()
        .expect("objects")
        .push("ball1: BALL".into());
    let m = model(&v);
    let (m2, _) = repaired(&m, Code::WrongObjectName);
    assert_eq!(m2.problem.objects[2].name, "ball2");
    assert_eq!(m2.problem.init[1].args[0], "ball2");
}

#[test]
fn every_repair_at_once_and_edits_serialize() {
    let mut v = fixture("wrong-type-form");
    set(
        &mut v,
        "/actions/1/signature",
        "pick(ball, room: ROOM, gripper: Gripper)",
    );
    set(&mut v, "/problem/objects/2", "ball: BALL");
    set(&mut v, "/problem/init/1", "at(ball, rooma)");
    set(&mut v, "/problem/goal/0", "at(ball, roomb)");
    let dup = v["actions"][2].clone();
    v["actions"].as_array_mut().expect("actions").push(dup);
    let m = model(&v);
    let r = repair(&m);
    assert!(check(&r.model).is_empty(), "{:#?}", check(&r.model));
    let codes: Vec<Code> = r.edits.iter().map(|e| e.code).collect();
    assert_eq!(
        codes,
        [
            Code::WrongTypeForm,
            Code::UntypedParameter,
            Code::WrongObjectName,
            Code::DuplicatedAction
        ]
    );
    assert_eq!(r.model, model(&fixture("base")));
    let json = serde_json::to_value(&r.edits).expect("serialize");
    assert_eq!(json[0]["code"], "wrong-type-form");
    assert_eq!(json[3]["path"], "/actions/3");
}
