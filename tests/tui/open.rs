//! `--open` has one behaviour: whatever cannot be opened is refused before the screen takes over,
//! with the reason and its location on stderr and exit 2 (as a refused `--resume` is); a domain
//! alone gets a hint to add its problem. The real binary, no terminal needed (it stops first).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::util;
use std::process::Command;

fn open(args: &[&str]) -> (Option<i32>, String) {
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .arg("--sessions")
        .arg(tmp.path())
        .arg("--open")
        .args(args)
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn an_empty_or_invalid_model_is_refused_with_its_location() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = tmp.path().join("empty.json");
    std::fs::write(&empty, "").unwrap();
    let (code, err) = open(&[empty.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not a model"), "{err}");
    assert!(err.contains("empty.json:"), "{err}");
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, "{\n  \"domain\": \"x\",\n  \"types\": [\n").unwrap();
    let (code, err) = open(&[bad.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("bad.json:"), "{err}");
}

#[test]
fn a_domain_alone_gets_a_hint_to_add_its_problem() {
    let d = util::bench("elevators/domain.pddl");
    let d = d.to_str().unwrap();
    let (code, err) = open(&[d]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("needs its problem"), "{err}");
    assert!(err.contains(&format!("--open {d} PROBLEM.pddl")), "{err}");
}

#[test]
fn a_missing_file_and_bad_pddl_are_refused_the_same_way() {
    let (code, err) = open(&["/nonexistent/model.json"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("/nonexistent/model.json"), "{err}");
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p.pddl");
    std::fs::write(&p, "(define (problem p) (:domain d) (:init (at a)").unwrap();
    let (code, err) = open(&[
        util::bench("elevators/domain.pddl").to_str().unwrap(),
        p.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("p.pddl"), "{err}");
}

#[test]
fn import_warnings_are_printed_before_the_screen_takes_over() {
    // With no terminal the TUI stops after reading the files: the warnings are already out.
    // (tyreworld's problem declares objects its domain uses as constants: moved, with a warning.)
    let (code, err) = open(&[
        util::bench("tyreworld/domain.pddl").to_str().unwrap(),
        util::bench("tyreworld/p01.pddl").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("moved to the domain's constants"), "{err}");
    assert!(err.contains("needs a terminal"), "{err}");
}

/// JSON that is not a model — a report.json, `{}` — is refused as `check` refuses it (exit 2),
/// naming what is missing, not opened as an empty model.
#[test]
fn json_that_is_not_a_model_is_refused_as_check_refuses_it() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, text) in [
        (
            "report.json",
            "{\"schema_version\": 1, \"completed\": true, \"iterations\": 3}",
        ),
        ("empty-object.json", "{}"),
    ] {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        let (code, err) = open(&[p.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains("not a model"), "{name}: {err}");
        assert!(err.contains("'domain' is missing"), "{name}: {err}");
        let check = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args(["check", p.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(check.status.code(), Some(2), "check agrees: {name}");
    }
}
