//! The core subcommands as a user runs them: `check`, `compile`, `import`, their output and exit codes.
#![allow(clippy::unwrap_used)]

use crate::util;
use std::path::Path;
use std::process::{Command, Output};

fn forge(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .output()
        .unwrap()
}
fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/models")
        .join(name)
        .display()
        .to_string()
}
fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_exit_codes() {
    assert_eq!(
        forge(&["check", &fixture("gripper.json")]).status.code(),
        Some(0)
    );
    let o = forge(&["check", &fixture("gripper-llm-mistakes.json")]);
    assert_eq!(o.status.code(), Some(1));
    let out = stdout(&o);
    assert!(
        out.contains("/actions/0/signature: error[untyped-parameter]"),
        "{out}"
    );
    assert!(
        out.contains("suggestion: Add the type of the parameter 'to'"),
        "{out}"
    );

    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.display().to_string()
    };
    for (name, bytes) in [
        ("garbage.json", &b"this is not json {"[..]),
        ("latin1.json", &b"{\"domain\": \"caf\xe9\"}"[..]),
        ("array.json", &b"[1, 2, 3]"[..]),
        (
            "shape.json",
            &br#"{"domain": "d", "types": "ROOM", "predicates": [], "actions": [], "problem": {}}"#
                [..],
        ),
        ("empty.json", &b""[..]),
    ] {
        let o = forge(&["check", &write(name, bytes)]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{name}: {}{}",
            stdout(&o),
            stderr(&o)
        );
    }
    let o = forge(&["check", "/nonexistent/model.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/model.json"));
    let o = forge(&[
        "check",
        &write("latin1b.json", b"{\"domain\": \"caf\xe9\"}"),
    ]);
    assert!(stderr(&o).contains("not UTF-8"), "{}", stderr(&o));
}

#[test]
fn check_json_output_and_fix() {
    let o = forge(&[
        "check",
        &fixture("gripper-llm-mistakes.json"),
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = &v["diagnostics"][0];
    for key in ["code", "kind", "severity", "path", "message", "suggestion"] {
        assert!(d.get(key).is_some(), "missing {key} in {d}");
    }
    assert_eq!(v["counts"]["errors"], 8);

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fixed.json");
    let o = forge(&[
        "check",
        &fixture("gripper-llm-mistakes.json"),
        "--fix",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert!(text.contains("[wrong-type-form]"), "{text}");
    let fixed = std::fs::read_to_string(&out).unwrap();
    assert!(
        fixed.contains("\"ROOM\"") && !fixed.contains("Room"),
        "{fixed}"
    );
    // The repair cannot invent the missing gripper parameter: errors remain, exit 1.
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn compile_and_import_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().display().to_string();
    let o = forge(&["compile", &fixture("gripper.json"), "--out", &out]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let domain = std::fs::read_to_string(dir.path().join("domain.pddl")).unwrap();
    assert!(
        domain.contains("(:requirements :strips :typing :equality)"),
        "{domain}"
    );
    let o = forge(&[
        "import",
        dir.path().join("domain.pddl").to_str().unwrap(),
        dir.path().join("problem.pddl").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let back: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        back["actions"][1]["signature"],
        "pick(ball: BALL, room: ROOM, gripper: GRIPPER)"
    );

    // A model with errors is not compiled.
    let o = forge(&[
        "compile",
        &fixture("gripper-llm-mistakes.json"),
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not compiled"), "{}", stderr(&o));
}

#[test]
fn import_reports_parse_errors_with_location() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.pddl");
    std::fs::write(&p, "(define (domain d)\n  (:predicates (at ?x)\n  (:action a :parameters (?x) :effect (at ?x)))\n").unwrap();
    let o = forge(&["import", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("bad.pddl:"), "{err}");
    let model = dir.path().join("gripper.json");
    let o = forge(&[
        "import",
        util::bench("gripper/domain.pddl").to_str().unwrap(),
        util::bench("gripper/p01.pddl").to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        forge(&["check", model.to_str().unwrap()]).status.code(),
        Some(0)
    );
}
