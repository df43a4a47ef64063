//! `pddl-forge test` with `expect: reference` cases on real PDDL (blocksworld, GPT-4's blocksworld
//! against its golden IPC domain): a case passes when the comparison finds no difference, fails
//! with a witness the independent validator confirms, fails naming the names it cannot align, is
//! unknown when a limit stops it, and is refused when its fields do not fit. The whole suite
//! shares one time budget.

use crate::compare::{model, witnesses_true, Parted};
use crate::util;
use pddl_forge::model::Literal;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn run_json(args: &[&str]) -> (i32, Value, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    (o.status.code().unwrap_or(-1), v, err)
}

fn text(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// Blocksworld typed and untyped (the golden one), GPT-4's blocksworld and the problems each
/// reads; blocksworld with one more action (`teleport`, or `beam` with other uses).
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let put = |name: &str, body: String| std::fs::write(dir.path().join(name), body).unwrap();
    let typed_p01 = text(&util::bench("blocks-typed/p01.pddl"));
    put("typed.pddl", text(&util::bench("blocks-typed/domain.pddl")));
    put("typed-p01.pddl", typed_p01.clone());
    put("golden-p01.pddl", typed_p01.replace(" - block", ""));
    put(
        "gpt4-p01.pddl",
        typed_p01.replace("(:domain BLOCKS)", "(:domain blocks-world)"),
    );
    put(
        "golden.pddl",
        text(&util::llm_output("tyrel2024/golden/blocks.pddl")),
    );
    put(
        "gpt4.pddl",
        text(&util::llm_output(
            "tyrel2024/gpt-4/blocks/default/domain.pddl",
        )),
    );
    let d = text(&util::bench("blocksworld/domain.pddl"));
    put("p05.pddl", text(&util::bench("blocksworld/p05.pddl")));
    put("p15.pddl", text(&util::bench("blocksworld/p15.pddl")));
    for (name, body) in [
        (
            "teleport",
            ":parameters (?ob) :precondition (clear ?ob) :effect (on-table ?ob)",
        ),
        (
            "beam",
            ":parameters (?ob) :precondition (holding ?ob) :effect (clear ?ob)",
        ),
    ] {
        let with = d.trim_end().strip_suffix(')').unwrap().to_string()
            + &format!("\n(:action {name} {body}))\n");
        put(&format!("{name}.pddl"), with);
    }
    put("domain.pddl", d);
    dir
}

fn suite(dir: &Path, cases: Value) -> String {
    let path = dir.join("suite.ptest.json");
    std::fs::write(&path, serde_json::json!({ "cases": cases }).to_string()).unwrap();
    path.display().to_string()
}

fn statuses(v: &Value) -> Vec<&str> {
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["status"].as_str().unwrap())
        .collect()
}

#[test]
fn a_reference_case_passes_fails_or_is_unknown_as_the_comparison_finds() {
    let dir = workspace();
    std::fs::write(
        dir.path().join("align.json"),
        r#"{"actions": {"teleport": null}}"#,
    )
    .unwrap();
    let s = suite(
        dir.path(),
        serde_json::json!([
            {"label": "typed is golden", "domain": "typed.pddl", "problem": "typed-p01.pddl",
             "expect": "reference", "reference": "golden.pddl", "referenceProblem": "golden-p01.pddl"},
            {"label": "gpt-4 is golden", "domain": "gpt4.pddl", "problem": "gpt4-p01.pddl",
             "expect": "reference", "reference": "golden.pddl"},
            {"label": "teleport is beam?", "domain": "teleport.pddl", "problem": "p05.pddl",
             "expect": "reference", "reference": "beam.pddl"},
            {"label": "teleport has none", "domain": "teleport.pddl", "problem": "p05.pddl",
             "expect": "reference", "reference": "beam.pddl", "align": "align.json"},
        ]),
    );
    let (code, v, err) = run_json(&["test", &s]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(statuses(&v), ["pass", "fail", "fail", "fail"], "{v:#}");
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.iter().all(|c| c["expect"] == "reference"));
    let pass = &cases[0]["evidence"];
    assert!(
        pass["summary"]
            .as_str()
            .unwrap()
            .contains("agreement 1.00 / 1.00"),
        "{pass:#}"
    );
    assert_eq!(pass["witness"], Value::Null);
    // GPT-4's blocksworld differs: its witness holds on both tasks, by the independent validator.
    let w = &cases[1]["evidence"]["witness"];
    let plan = |k: &str| -> Vec<String> {
        w[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect()
    };
    let (cp, rp) = (plan("candidate_plan"), plan("reference_plan"));
    assert_eq!(cases[1]["evidence"]["plan"], w["candidate_plan"]);
    let read = |n: &str| text(&dir.path().join(n));
    let candidate = model(&read("gpt4.pddl"), Some(&read("gpt4-p01.pddl")));
    // Both ran on the case's problem: the reference's task is that problem, untyped.
    let reference = model(&read("golden.pddl"), Some(&read("golden-p01.pddl")));
    let same = |l: &Literal, _: bool| l.clone();
    witnesses_true(
        (&candidate, &reference),
        &same,
        &[Parted {
            kind: w["kind"].as_str().unwrap(),
            candidate_plan: &cp,
            reference_plan: &rp,
            accepted_by: w["accepted_by"].as_str().unwrap(),
            diverges_at: w["diverges_at"].as_u64().unwrap() as usize,
            literal: w["literal"].as_str(),
            detail: w["detail"].as_str().unwrap(),
        }],
        &format!("{w:#}"),
    );
    // Names that could pair either way: a failure naming them.
    let unaligned: Vec<&str> = cases[2]["evidence"]["unaligned"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u.as_str().unwrap())
        .collect();
    assert!(
        unaligned
            .iter()
            .any(|u| u.starts_with("action teleport (candidate)"))
            && unaligned
                .iter()
                .any(|u| u.starts_with("action beam (reference)")),
        "{unaligned:?}"
    );
    // With the case's align file teleport has no counterpart: the reference rejects its steps.
    let w = &cases[3]["evidence"]["witness"];
    assert_eq!(w["accepted_by"], "candidate", "{:#}", cases[3]);
    assert!(cases[3]["evidence"]["unaligned"]
        .as_array()
        .unwrap()
        .is_empty());
    // A limit is unknown, never a pass.
    let s = suite(
        dir.path(),
        serde_json::json!([{"label": "big", "domain": "domain.pddl", "problem": "p15.pddl",
                            "expect": "reference", "reference": "domain.pddl"}]),
    );
    let (code, v, err) = run_json(&["test", &s, "--timeout", "0.001"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(statuses(&v), ["unknown"], "{v:#}");
    assert!(v["cases"][0]["evidence"]["stopped"].is_string(), "{v:#}");
}

#[test]
fn a_reference_case_whose_fields_do_not_fit_is_refused_naming_them() {
    let dir = workspace();
    std::fs::write(
        dir.path().join("bad-align.json"),
        r#"{"predicates": {"clear": "nope"}}"#,
    )
    .unwrap();
    let base = serde_json::json!({"domain": "domain.pddl", "problem": "p05.pddl"});
    let with = |extra: Value| {
        let mut c = base.clone();
        c.as_object_mut()
            .unwrap()
            .extend(extra.as_object().unwrap().clone());
        c
    };
    for (case, wanted) in [
        (
            with(serde_json::json!({"expect": "reference"})),
            "needs a `reference` domain",
        ),
        (
            with(serde_json::json!({"expect": "solvable", "reference": "domain.pddl"})),
            "read only with `expect: reference`",
        ),
        (
            with(
                serde_json::json!({"expect": "reference", "reference": "domain.pddl", "referenceProblm": "p05.pddl"}),
            ),
            "unknown field `referenceProblm`",
        ),
        (
            with(serde_json::json!({"expect": "reference", "reference": "missing.pddl"})),
            "missing.pddl",
        ),
        (
            with(
                serde_json::json!({"expect": "reference", "reference": "domain.pddl", "align": "bad-align.json"}),
            ),
            "bad-align.json: predicates: the reference has no predicate named nope",
        ),
    ] {
        let s = suite(dir.path(), serde_json::json!([case]));
        let (code, v, _) = run_json(&["test", &s]);
        assert_eq!(code, 2, "{v:#}");
        let why = v["error"].as_str().unwrap();
        assert!(why.contains(wanted), "{wanted}: {why}");
    }
}

#[test]
fn the_whole_suite_shares_one_time_budget() {
    let dir = workspace();
    let (d, p) = util::blowup_task(dir.path());
    let (d, p) = (d.display().to_string(), p.display().to_string());
    let s = suite(
        dir.path(),
        serde_json::json!([
            {"label": "big", "domain": d, "problem": p, "expect": "solvable"},
            {"label": "small", "domain": "domain.pddl", "problem": "p05.pddl"},
            {"label": "small again", "domain": "domain.pddl", "problem": "p05.pddl",
             "expect": "reference", "reference": "domain.pddl"},
        ]),
    );
    let (code, v, err) = run_json(&["test", &s, "--timeout", "0.5"]);
    assert_eq!(code, 1, "{err}");
    // The first case spends the budget; the cases after it get no time: unknown, never a verdict.
    assert_eq!(statuses(&v), ["unknown"; 3], "{v:#}");
    for c in &v["cases"].as_array().unwrap()[1..] {
        assert_eq!(
            c["evidence"]["stopped"], "the time budget of 0.5 s was spent before this case ran",
            "{c:#}"
        );
    }
    // Alone, with the same budget, the small cases pass.
    let all: Value = serde_json::from_str(&text(Path::new(&s))).unwrap();
    let cases = all["cases"].as_array().unwrap()[1..].to_vec();
    let s = suite(dir.path(), Value::Array(cases));
    let (code, v, err) = run_json(&["test", &s, "--timeout", "0.5"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(statuses(&v), ["pass", "pass"], "{v:#}");
}
