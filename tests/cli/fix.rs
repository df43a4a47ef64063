//! `check --fix` as a user runs it: the fixes in `--format json`, the machine ones applied and listed
//! with their patches, an unreadable entry kept as written, and a file no fix applies to copied byte
//! for byte.
#![allow(clippy::unwrap_used)]

use serde_json::{json, Value};
use std::path::Path;
use std::process::Command;

fn forge(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

fn gripper() -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/gripper.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn a_file_no_fix_applies_to_is_copied_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.json");
    let out = dir.path().join("out.json");
    // Odd spacing, an unreadable precondition and a finding with only a `maybe` fix (a goal
    // object nobody declared).
    let mut m = gripper();
    m["actions"][0]["preconditions"][0] = json!("at_robby(from");
    m["problem"]["goal"][0] = json!("at(ball9, roomb)");
    let text = serde_json::to_string(&m).unwrap().replace(",", " ,  ") + "\n\n";
    std::fs::write(&input, &text).unwrap();
    let (code, stdout) = forge(&[
        "check",
        input.to_str().unwrap(),
        "--fix",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("no machine-applicable fix"), "{stdout}");
    assert_eq!(std::fs::read(&out).unwrap(), text.as_bytes());
}

#[test]
fn machine_fixes_are_applied_and_listed_and_unreadable_entries_stay() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.json");
    let out = dir.path().join("out.json");
    let mut m = gripper();
    m["actions"][0]["preconditions"][0] = json!("at_robby(from");
    m["actions"][1]["effects"][0] = json!("cary(ball, gripper)");
    m["predicates"]
        .as_array_mut()
        .unwrap()
        .push(json!("free(gripper: GRIPPER)"));
    std::fs::write(&input, serde_json::to_string_pretty(&m).unwrap()).unwrap();

    let (_, report) = forge(&["check", input.to_str().unwrap(), "--format", "json"]);
    let v: Value = serde_json::from_str(&report).unwrap();
    let missing = v["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["code"] == "missing-predicate")
        .unwrap();
    assert_eq!(
        missing["fixes"][0]["applicability"], "machine",
        "{missing:#}"
    );
    assert_eq!(
        missing["fixes"][0]["patch"],
        json!([{"op": "replace", "path": "/actions/1/effects/0", "value": "carry(ball, gripper)"}])
    );
    assert!(missing["suggestion"]
        .as_str()
        .unwrap()
        .contains("First fix (machine)"));

    let (code, stdout) = forge(&[
        "check",
        input.to_str().unwrap(),
        "--fix",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "the syntax error stays: {stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let applied: Vec<&str> = v["edits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["code"].as_str().unwrap())
        .collect();
    assert_eq!(
        applied,
        ["duplicated-predicate", "missing-predicate"],
        "{v:#}"
    );
    assert!(v["edits"][0]["patch"].is_array());
    let fixed: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(fixed["actions"][0]["preconditions"][0], "at_robby(from");
    assert_eq!(fixed["actions"][1]["effects"][0], "carry(ball, gripper)");
    assert_eq!(fixed["predicates"].as_array().unwrap().len(), 4);
    let codes: Vec<&str> = v["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["code"].as_str().unwrap())
        .collect();
    assert_eq!(codes, ["syntax-error"], "{v:#}");
}
