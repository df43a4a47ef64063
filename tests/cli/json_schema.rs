//! Every JSON document `check`, `plan`, `validate` and `analyze` print has one schema: in every
//! outcome (clean, errors, solved, unsolvable, a limit, an unusable input, either planner) it has
//! exactly the fields the tables of docs/cli.md list, `schema_version` first, and what is not known is
//! `null` rather than an empty list that reads as "none found".
#![allow(clippy::unwrap_used)]

use crate::util;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The field names of the docs/cli.md table under `<!-- json: NAME -->` (the first column's
/// backticked names; one row may name several).
fn documented(name: &str) -> BTreeSet<String> {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md")).unwrap();
    let marker = format!("<!-- json: {name} -->");
    let at = readme
        .find(&marker)
        .unwrap_or_else(|| panic!("docs/cli.md has no {marker}"));
    let mut fields = BTreeSet::new();
    for line in readme[at + marker.len()..].lines().skip(1) {
        let Some(row) = line.strip_prefix('|') else {
            break;
        };
        let first = row.split('|').next().unwrap();
        if first.trim() == "field" || first.trim().starts_with("---") {
            continue;
        }
        for part in first.split(',') {
            let f = part.trim().trim_matches('`');
            assert!(!f.is_empty(), "empty field name in {line}");
            fields.insert(f.to_string());
        }
    }
    assert!(fields.len() > 3, "docs/cli.md table {name}: {fields:?}");
    fields
}

fn keys(v: &Value) -> BTreeSet<String> {
    v.as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"))
        .keys()
        .cloned()
        .collect()
}

/// Runs `pddl-forge ARGS --format json` (with `env`), checks the exit code and that stdout is one
/// JSON document opening with `schema_version` 1, and returns it.
fn json(args: &[&str], env: &[(&str, &str)], code: i32) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .args(["--format", "json"])
        .env("FAST_DOWNWARD", util::fast_downward())
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(
        o.status.code(),
        Some(code),
        "pddl-forge {}\nstdout: {stdout}\nstderr: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.starts_with("{\n  \"schema_version\": 1,"),
        "{}: schema_version is not first:\n{stdout}",
        args.join(" ")
    );
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

fn assert_schema(what: &str, v: &Value, fields: &BTreeSet<String>) {
    let got = keys(v);
    assert_eq!(
        &got, fields,
        "{what}: fields differ from docs/cli.md\n{v:#}"
    );
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel)
}

/// The grounding of this task cannot end in a short time.
fn blowup(dir: &Path) -> (String, String) {
    let (d, p) = util::blowup_task(dir);
    (s(&d), s(&p))
}

fn gripper() -> (String, String) {
    (
        s(&util::bench("gripper/domain.pddl")),
        s(&util::bench("gripper/p01.pddl")),
    )
}

#[test]
fn check_has_one_schema() {
    let fields = documented("check");
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{\"domain\": ").unwrap();
    let fixed = s(&dir.path().join("fixed.json"));
    let clean = s(&fixture("models/gripper.json"));
    let mistakes = s(&fixture("models/gripper-llm-mistakes.json"));
    let cases: Vec<(&str, Vec<&str>, i32)> = vec![
        ("clean", vec!["check", &clean], 0),
        ("errors", vec!["check", &mistakes], 1),
        ("unreadable", vec!["check", broken.to_str().unwrap()], 2),
        (
            "--fix",
            vec!["check", &mistakes, "--fix", "--out", &fixed],
            1,
        ),
    ];
    for (what, args, code) in cases {
        let v = json(&args, &[], code);
        assert_schema(what, &v, &fields);
        assert_eq!(v["edits"].is_null(), what != "--fix", "{what}: {v:#}");
        for d in v["diagnostics"].as_array().unwrap() {
            for k in ["line", "column", "path", "suggestion"] {
                assert!(d.get(k).is_some(), "{what}: diagnostic without {k}: {d}");
            }
        }
    }
}

#[test]
fn plan_has_one_schema_in_every_outcome() {
    let fields = documented("plan");
    let dir = tempfile::tempdir().unwrap();
    let (gd, gp) = gripper();
    let broken = s(&fixture("plan/broken-domain.pddl"));
    let unsolvable = s(&fixture("plan/broken-unsolvable.pddl"));
    let (bd, bp) = blowup(dir.path());
    let fd = ["--planner", "fast-downward"];
    let none: &[(&str, &str)] = &[];
    let no_driver: &[(&str, &str)] = &[("FAST_DOWNWARD", "/no/such/fast-downward.py")];
    type Env<'a> = &'a [(&'a str, &'a str)];
    let cases: Vec<(&str, Vec<&str>, Env, i32, &str)> = vec![
        ("solved", vec!["plan", &gd, &gp], none, 0, "solved"),
        (
            "fast downward",
            [vec!["plan", &gd, &gp], fd.to_vec()].concat(),
            none,
            0,
            "solved",
        ),
        (
            "unsolvable",
            vec!["plan", &broken, &unsolvable],
            none,
            1,
            "unsolvable",
        ),
        (
            "time limit",
            vec!["plan", &bd, &bp, "--timeout", "0.3"],
            none,
            1,
            "timeout",
        ),
        ("unusable", vec!["plan", &gd, "/dev/null"], none, 2, "error"),
        (
            "no driver",
            [vec!["plan", &gd, &gp], fd.to_vec()].concat(),
            no_driver,
            2,
            "error",
        ),
    ];
    for (what, args, env, code, status) in cases {
        let v = json(&args, env, code);
        assert_schema(what, &v, &fields);
        assert_eq!(v["status"], status, "{what}: {v:#}");
        let solved = status == "solved";
        assert_eq!(v["validated"], solved, "{what}");
        assert_eq!(v["cost"].is_null(), !solved, "{what}: {v:#}");
        assert_eq!(v["plan"].as_array().unwrap().is_empty(), !solved, "{what}");
        let fast_downward = args.contains(&"fast-downward");
        assert_eq!(
            v["log"].is_null(),
            !fast_downward || code == 2,
            "{what}: {v:#}"
        );
        if fast_downward || code == 2 {
            assert!(v["facts"].is_null(), "{what}: facts claimed: {v:#}");
        }
        if status == "timeout" {
            // The grounding never ended: its counts are not known, not zero.
            assert!(
                v["facts"].is_null() && v["ground_actions"].is_null(),
                "{v:#}"
            );
        }
    }
}

#[test]
fn analyze_has_one_schema_and_a_limit_leaves_its_findings_unknown() {
    let fields = documented("analyze");
    let planner_fields: BTreeSet<String> = documented("plan")
        .into_iter()
        .filter(|f| {
            !["schema_version", "plan", "validated", "cost", "improvement"].contains(&f.as_str())
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let (gd, gp) = gripper();
    let broken = s(&fixture("plan/broken-domain.pddl"));
    let unsolvable = s(&fixture("plan/broken-unsolvable.pddl"));
    let solvable = s(&fixture("plan/broken-problem.pddl"));
    let (bd, bp) = blowup(dir.path());
    let cases: Vec<(&str, Vec<&str>, i32)> = vec![
        ("valid", vec!["analyze", &gd, &gp], 0),
        ("unused action", vec!["analyze", &broken, &solvable], 0),
        ("unsolvable", vec!["analyze", &broken, &unsolvable], 1),
        (
            "fast downward",
            vec!["analyze", &gd, &gp, "--planner", "fast-downward"],
            0,
        ),
        (
            "time limit",
            vec!["analyze", &bd, &bp, "--timeout", "0.3"],
            1,
        ),
        ("unusable", vec!["analyze", &gd, "/dev/null"], 2),
    ];
    for (what, args, code) in cases {
        let v = json(&args, &[], code);
        assert_schema(what, &v, &fields);
        assert_eq!(keys(&v["planner"]), planner_fields, "{what}: {v:#}");
        let finished = !v["verdict"].is_null();
        assert_eq!(
            v["analysis_stopped"].is_null(),
            finished || code == 2,
            "{what}"
        );
        for list in [
            "unreachable_actions",
            "unreachable_goals",
            "never_produced",
            "never_required",
            "dead_conditional_effects",
            "diagnostics",
        ] {
            // A finding list is a list exactly when the analysis finished.
            assert_eq!(v[list].is_array(), finished, "{what}: {list}: {v:#}");
        }
        if what == "unused action" {
            let reason = &v["unreachable_actions"][0]["reasons"][0];
            assert_eq!(
                keys(reason),
                ["kind", "message", "path", "precondition", "predicate"]
                    .map(String::from)
                    .into(),
                "{reason}"
            );
            assert_eq!(v["unused_actions"], serde_json::json!(["polish"]), "{v:#}");
        }
        if what == "time limit" {
            assert_eq!(v["analysis_stopped"], "timeout", "{v:#}");
            assert!(v["unused_actions"].is_null() && v["reachable_facts"].is_null());
        }
    }
}

#[test]
fn validate_has_one_schema_in_every_outcome() {
    let fields = documented("validate");
    let dir = tempfile::tempdir().unwrap();
    let (gd, gp) = gripper();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let good = write(
        "good.plan",
        "(pick ball1 rooma left)\n(pick ball2 rooma right)\n(move rooma roomb)\n(drop ball1 roomb left)\n(drop ball2 roomb right)\n(move roomb rooma)\n(pick ball3 rooma left)\n(pick ball4 rooma right)\n(move rooma roomb)\n(drop ball3 roomb left)\n(drop ball4 roomb right)\n; cost = 11 (unit cost)\n",
    );
    let failing = write("failing.plan", "(move roomb rooma)\n");
    let short = write("short.plan", "(pick ball1 rooma left)\n");
    let unreadable = write("bad.plan", "(pick ball1\n");
    let cases: Vec<(&str, Vec<&str>, i32)> = vec![
        ("valid", vec!["validate", &gd, &gp, &good], 0),
        ("failing step", vec!["validate", &gd, &gp, &failing], 1),
        ("goals left", vec!["validate", &gd, &gp, &short], 1),
        (
            "unreadable plan",
            vec!["validate", &gd, &gp, &unreadable],
            2,
        ),
        (
            "unusable task",
            vec!["validate", &gd, "/dev/null", &good],
            2,
        ),
    ];
    for (what, args, code) in cases {
        let v = json(&args, &[], code);
        assert_schema(what, &v, &fields);
        assert_eq!(v["error"].is_null(), code != 2, "{what}: {v:#}");
        assert_eq!(v["valid"].is_null(), code == 2, "{what}");
        match what {
            "valid" => assert_eq!(v["cost_mismatch"], false),
            "failing step" => {
                assert_eq!(v["failure"]["step"], 1);
                // The plan stopped at step 1: which goals hold at its end is not known.
                assert!(v["unsatisfied_goals"].is_null(), "{v:#}");
                assert!(v["failure"].get("literal").is_some());
            }
            "goals left" => assert!(!v["unsatisfied_goals"].as_array().unwrap().is_empty()),
            _ => {}
        }
    }
}

#[test]
fn test_has_one_schema_and_its_evidence_one_shape() {
    let fields = documented("test");
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = gripper();
    let good = dir.path().join("good.json");
    std::fs::write(
        &good,
        serde_json::json!({"defaultDomain": d, "defaultProblem": p, "cases": [
            {"label": "plans", "expect": "solvable"},
            {"label": "does not", "expect": "unsolvable"},
        ]})
        .to_string(),
    )
    .unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"cases": [{"lable": "typo"}]}"#).unwrap();
    let evidence = [
        "summary",
        "plan",
        "plan_file",
        "failing_step",
        "failing_action",
        "failing_literal",
        "goals_left_false",
        "stopped",
        "witness",
        "unaligned",
    ];
    for (what, file, code) in [("ran", &good, 1), ("unusable", &bad, 2)] {
        let v = json(&["test", &s(file)], &[], code);
        assert_schema(what, &v, &fields);
        for c in v["cases"].as_array().unwrap() {
            let got: BTreeSet<String> = keys(c);
            let want: BTreeSet<String> = ["label", "status", "expect", "evidence"]
                .iter()
                .map(|k| k.to_string())
                .collect();
            assert_eq!(got, want, "{what}: {c:#}");
            let got = keys(&c["evidence"]);
            let want: BTreeSet<String> = evidence.iter().map(|k| k.to_string()).collect();
            assert_eq!(got, want, "{what}: {c:#}");
        }
    }
}

#[test]
fn compare_has_one_schema_in_every_verdict() {
    let fields = documented("compare");
    let dir = tempfile::tempdir().unwrap();
    let d = s(&util::bench("blocksworld/domain.pddl"));
    let p05 = s(&util::bench("blocksworld/p05.pddl"));
    let p15 = s(&util::bench("blocksworld/p15.pddl"));
    let domain = std::fs::read_to_string(&d).unwrap();
    let loose = dir.path().join("no-clear-check.pddl");
    std::fs::write(
        &loose,
        domain.replacen("(and (clear ?underob) (holding ?ob))", "(holding ?ob)", 1),
    )
    .unwrap();
    let with = |name: &str, body: &str| {
        let file = dir.path().join(format!("{name}.pddl"));
        let text = domain.trim_end().strip_suffix(')').unwrap().to_string()
            + &format!("(:action {name} :parameters (?ob) {body}))");
        std::fs::write(&file, text).unwrap();
        s(&file)
    };
    // Two actions that could be each other's counterpart, by arity: left unaligned.
    let extra = with(
        "teleport",
        ":precondition (clear ?ob) :effect (on-table ?ob)",
    );
    let beam = with("beam", ":precondition (holding ?ob) :effect (clear ?ob)");
    let missing = s(&dir.path().join("missing.pddl"));
    let loose = s(&loose);
    let cases: Vec<(&str, Vec<&str>, i32)> = vec![
        (
            "no difference",
            vec!["compare", &d, &p05, "--reference", &d],
            0,
        ),
        (
            "differs",
            vec!["compare", &loose, &p05, "--reference", &d],
            1,
        ),
        (
            "unaligned",
            vec!["compare", &extra, &p05, "--reference", &beam],
            2,
        ),
        (
            "unusable",
            vec!["compare", &d, &p05, "--reference", &missing],
            2,
        ),
        (
            "cut short",
            vec!["compare", &d, &p15, "--reference", &d, "--timeout", "0.001"],
            1,
        ),
    ];
    let witness: BTreeSet<String> = [
        "kind",
        "candidate_plan",
        "reference_plan",
        "accepted_by",
        "diverges_at",
        "literal",
        "detail",
    ]
    .iter()
    .map(|k| k.to_string())
    .collect();
    let explored: BTreeSet<String> = [
        "problem",
        "plans",
        "max_depth",
        "max_states",
        "breadth_first",
        "walks",
        "candidate_walk_steps",
        "reference_walk_steps",
        "complete",
        "stopped",
        "seconds",
    ]
    .iter()
    .map(|k| k.to_string())
    .collect();
    for (what, args, code) in cases {
        let v = json(&args, &[], code);
        assert_schema(what, &v, &fields);
        let verdict = match what {
            "no difference" => "no-difference-found",
            "differs" => "differs",
            "cut short" => "unknown",
            _ => "cannot-compare",
        };
        assert_eq!(v["verdict"], verdict, "{what}: {v:#}");
        assert_eq!(v["error"].is_null(), what != "unusable", "{what}: {v:#}");
        assert_eq!(
            keys(&v["alignment"]),
            ["actions", "objects", "parameters", "predicates", "types"]
                .iter()
                .map(|k| k.to_string())
                .collect(),
            "{what}"
        );
        assert_eq!(
            keys(&v["alignment"]["parameters"]),
            ["actions", "predicates"]
                .iter()
                .map(|k| k.to_string())
                .collect(),
            "{what}"
        );
        assert_eq!(keys(&v["explored"]), explored, "{what}");
        for w in v["witnesses"].as_array().unwrap() {
            assert_eq!(keys(w), witness, "{what}: {w:#}");
        }
        assert_eq!(
            v["witnesses"].as_array().unwrap().is_empty(),
            what != "differs",
            "{what}: {v:#}"
        );
        assert_eq!(
            v["agreement"].is_null(),
            matches!(what, "unaligned" | "unusable") || v["explored"]["walks"].is_null(),
            "{what}: {v:#}"
        );
    }
}
