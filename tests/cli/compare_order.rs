//! `compare` against a reference that takes a predicate's and an action's parameters in another
//! order: IPC gripper with `carry` and `pick` reordered, written from the benchmark. The order is
//! proposed from how the actions use the predicates, printed and in the JSON; no difference is
//! found either way round; a behavioural change differs, with witnesses the independent validator
//! confirms in both vocabularies (each plan in its own side's order); `--align` gives an order and
//! a bad one is refused naming the file and field; an `expect: reference` case uses the order too;
//! and the demo's gripper model is aligned with IPC gripper's `carry` despite its order.

use crate::compare::{edited, forge, independently_true, model, on_candidate_problem, text};
use crate::util;
use pddl_forge::behaviour::{compare, Alignment, Comparison, Options, Verdict};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

fn gripper() -> (String, String) {
    (
        text(&util::bench("gripper/domain.pddl")),
        text(&util::bench("gripper/p01.pddl")),
    )
}

/// `d` (IPC gripper) with `carry`'s arguments swapped, `(carry ?gripper ?obj)`, and `pick`'s
/// parameters as `(?obj ?gripper ?room)`.
fn reordered(d: &str) -> String {
    let d = edited(d, "(carry ?o ?g)", "(carry ?g ?o)");
    assert!(d.contains("(carry ?obj ?gripper)"));
    let d = d.replace("(carry ?obj ?gripper)", "(carry ?gripper ?obj)");
    edited(
        &d,
        ":parameters (?obj ?room ?gripper)",
        ":parameters (?obj ?gripper ?room)",
    )
}

fn opts() -> Options {
    Options::standard(Duration::from_secs(60))
}

fn orders(c: &Comparison) -> (BTreeMap<String, Vec<usize>>, BTreeMap<String, Vec<usize>>) {
    let p = &c.alignment.parameters;
    (p.predicates.clone(), p.actions.clone())
}

fn expected_orders() -> (BTreeMap<String, Vec<usize>>, BTreeMap<String, Vec<usize>>) {
    (
        [("carry".to_string(), vec![1, 0])].into_iter().collect(),
        [("pick".to_string(), vec![0, 2, 1])].into_iter().collect(),
    )
}

#[test]
fn a_copy_with_reordered_parameters_shows_no_difference_either_way_round() {
    let (d, p) = gripper();
    let r = reordered(&d);
    for (what, c) in [
        (
            "reordered reference",
            on_candidate_problem(&d, &p, &r, &opts()),
        ),
        (
            "reordered candidate",
            on_candidate_problem(&r, &p, &d, &opts()),
        ),
        (
            "on the reordered reference's problem",
            compare(
                &model(&d, Some(&p)),
                &model(&r, Some(&p)),
                true,
                &Alignment::default(),
                &opts(),
            ),
        ),
    ] {
        assert_eq!(
            c.verdict,
            Verdict::NoDifferenceFound,
            "{what}: {:#?} {:#?} {:?}",
            c.unaligned,
            c.witnesses,
            c.alignment
        );
        // pick's order [0, 2, 1] is its own inverse, carry's [1, 0] too.
        assert_eq!(orders(&c), expected_orders(), "{what}");
        let a = c.agreement.unwrap();
        assert_eq!(
            (a.candidate_in_reference, a.reference_in_candidate),
            (1.0, 1.0),
            "{what}"
        );
        assert!(c.explored.complete, "{what}");
        assert!(c.explored.breadth_first.states > 1, "{what}");
    }
}

/// Every `pick` step of `plan` has a gripper (`left`, `right`) at argument `at` (0-based).
fn picks_have_the_gripper_at(plan: &[String], at: usize) -> bool {
    plan.iter().filter(|s| s.starts_with("(pick ")).all(|s| {
        let args: Vec<&str> = s
            .trim_matches(['(', ')'])
            .split_whitespace()
            .skip(1)
            .collect();
        matches!(args.get(at), Some(&"left") | Some(&"right"))
    })
}

#[test]
fn a_change_in_a_reordered_copy_differs_and_each_witness_is_true_in_both_vocabularies() {
    let (d, p) = gripper();
    // pick no longer takes the gripper: a busy gripper picks another ball.
    let loose = edited(&d, "(not (free ?gripper))", "");
    for (what, candidate, reference, accepting) in [
        (
            "the reordered reference picks more",
            model(&d, Some(&p)),
            model(&reordered(&loose), None),
            "reference",
        ),
        (
            "the reordered candidate picks more",
            model(&reordered(&loose), Some(&p)),
            model(&d, None),
            "candidate",
        ),
    ] {
        let c = compare(
            &candidate,
            &reference,
            false,
            &Alignment::default(),
            &opts(),
        );
        assert_eq!(c.verdict, Verdict::Differs, "{what}: {:#?}", c.unaligned);
        assert_eq!(orders(&c), expected_orders(), "{what}");
        assert!(
            c.witnesses.iter().any(|w| w.accepted_by == accepting),
            "{what}: {:#?}",
            c.witnesses
        );
        let (cand_at, ref_at) = if accepting == "reference" {
            (2, 1)
        } else {
            (1, 2)
        };
        let mut picks = 0;
        for w in &c.witnesses {
            assert!(
                picks_have_the_gripper_at(&w.candidate_plan, cand_at),
                "{what}: {w:#?}"
            );
            assert!(
                picks_have_the_gripper_at(&w.reference_plan, ref_at),
                "{what}: {w:#?}"
            );
            picks += w
                .candidate_plan
                .iter()
                .filter(|s| s.starts_with("(pick "))
                .count();
        }
        assert!(picks > 0, "{what}: {:#?}", c.witnesses);
        independently_true(&c);
    }
}

/// A directory with IPC gripper (`domain.pddl`, `p01.pddl`) and its reordered copy
/// (`reordered.pddl`).
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = gripper();
    let put = |name: &str, body: &str| std::fs::write(dir.path().join(name), body).unwrap();
    put("reordered.pddl", &reordered(&d));
    put(
        "loose-reordered.pddl",
        &reordered(&edited(&d, "(not (free ?gripper))", "")),
    );
    put("domain.pddl", &d);
    put("p01.pddl", &p);
    dir
}

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

#[test]
fn the_order_is_printed_given_with_align_and_a_bad_one_is_refused_naming_the_field() {
    let dir = workspace();
    let at = |n: &str| path(dir.path(), n);
    let (d, p, r) = (at("domain.pddl"), at("p01.pddl"), at("reordered.pddl"));
    let (code, out, err) = forge(&["compare", &d, &p, "--reference", &r]);
    assert_eq!(code, 0, "{out}\n{err}");
    let out = out.as_str().unwrap();
    assert!(
        out.contains(
            "  parameters: predicate carry -> carry [1, 0], action pick -> pick [0, 2, 1] \
             (argument i of the candidate's is argument p[i] of the reference's)"
        ),
        "{out}"
    );
    let (code, v, _) = forge(&["compare", &d, &p, "--reference", &r, "--format", "json"]);
    assert_eq!(code, 0);
    assert_eq!(
        v["alignment"]["parameters"],
        serde_json::json!({"predicates": {"carry": [1, 0]}, "actions": {"pick": [0, 2, 1]}})
    );
    let align = |name: &str, body: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, body).unwrap();
        f.display().to_string()
    };
    // The order given: the same as the one proposed, no difference; the written order forced on
    // pick, pick's steps land on other parameters and the sides differ.
    let given = align(
        "given.json",
        r#"{"parameters": {"predicates": {"CARRY": [1, 0]}, "actions": {"pick": [0, 2, 1]}}}"#,
    );
    let (code, v, _) = forge(&[
        "compare",
        &d,
        &p,
        "--reference",
        &r,
        "--align",
        &given,
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{v:#}");
    let forced = align(
        "forced.json",
        r#"{"parameters": {"actions": {"pick": [0, 1, 2]}}}"#,
    );
    let (code, v, _) = forge(&[
        "compare",
        &d,
        &p,
        "--reference",
        &r,
        "--align",
        &forced,
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{v:#}");
    assert_eq!(v["verdict"], "differs");
    assert_eq!(
        v["alignment"]["parameters"]["actions"]["pick"],
        serde_json::json!([0, 1, 2])
    );
    for (name, body, wanted) in [
        (
            "twice.json",
            r#"{"parameters": {"predicates": {"carry": [0, 0]}}}"#,
            "twice.json: parameters.predicates.carry: [0, 0] is not an order of carry's 2 \
             argument(s): each of 0 to 1 must appear once",
        ),
        (
            "short.json",
            r#"{"parameters": {"actions": {"pick": [1, 0]}}}"#,
            "short.json: parameters.actions.pick: 2 position(s), but pick takes 3 parameter(s)",
        ),
        (
            "nothing.json",
            r#"{"parameters": {"predicates": {"holding": [1, 0]}}}"#,
            "nothing.json: parameters.predicates.holding: the candidate has no predicate named \
             holding",
        ),
        (
            "null.json",
            r#"{"predicates": {"carry": null}, "parameters": {"predicates": {"carry": [1, 0]}}}"#,
            "null.json: parameters.predicates.carry: carry is aligned to null",
        ),
        (
            "unknown.json",
            r#"{"parameters": {"predicate": {"carry": [1, 0]}}}"#,
            "unknown field `predicate`",
        ),
    ] {
        let f = align(name, body);
        let (code, _, err) = forge(&["compare", &d, &p, "--reference", &r, "--align", &f]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(wanted), "{name}: {err}");
        let (code, v, _) = forge(&[
            "compare",
            &d,
            &p,
            "--reference",
            &r,
            "--align",
            &f,
            "--format",
            "json",
        ]);
        assert_eq!(code, 2, "{name}");
        assert!(
            v["error"].as_str().unwrap().contains(wanted),
            "{name}: {v:#}"
        );
    }
}

#[test]
fn a_reference_case_compares_through_the_order_proposed_or_given() {
    let dir = workspace();
    std::fs::write(
        dir.path().join("order.json"),
        r#"{"parameters": {"predicates": {"carry": [1, 0]}, "actions": {"pick": [0, 2, 1]}}}"#,
    )
    .unwrap();
    let cases = serde_json::json!([
        {"label": "proposed", "domain": "domain.pddl", "problem": "p01.pddl",
         "expect": "reference", "reference": "reordered.pddl"},
        {"label": "given", "domain": "domain.pddl", "problem": "p01.pddl",
         "expect": "reference", "reference": "reordered.pddl", "referenceProblem": "p01.pddl",
         "align": "order.json"},
        {"label": "changed", "domain": "domain.pddl", "problem": "p01.pddl",
         "expect": "reference", "reference": "loose-reordered.pddl", "align": "order.json"},
    ]);
    let suite = dir.path().join("suite.ptest.json");
    std::fs::write(&suite, serde_json::json!({ "cases": cases }).to_string()).unwrap();
    let (code, v, err) = forge(&["test", suite.to_str().unwrap(), "--format", "json"]);
    assert_eq!(code, 1, "{v:#}\n{err}");
    let statuses: Vec<&str> = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["status"].as_str().unwrap())
        .collect();
    assert_eq!(statuses, ["pass", "pass", "fail"], "{v:#}");
    let w = &v["cases"][2]["evidence"]["witness"];
    assert_eq!(w["accepted_by"], "reference", "{w:#}");
}

#[test]
fn the_demo_gripper_aligns_with_ipc_gripper_despite_its_argument_order() {
    let reply = include_str!("../../src/pipeline/demo/gripper/3-correction-2.md");
    let demo = pddl_forge::model::read_model(reply).model.unwrap();
    let (d, p) = gripper();
    for (what, reference, own) in [
        ("on the demo's problem", model(&d, None), false),
        ("on IPC p01", model(&d, Some(&p)), true),
    ] {
        let c = compare(&demo, &reference, own, &Alignment::default(), &opts());
        assert_eq!(
            c.alignment.predicates.get("holding"),
            Some(&Some("carry".to_string())),
            "{what}"
        );
        assert_eq!(
            c.alignment.parameters.predicates.get("holding"),
            Some(&vec![1, 0]),
            "{what}"
        );
        assert!(
            !c.unaligned
                .iter()
                .any(|u| u.kind == "predicate" || u.kind == "action"),
            "{what}: {:#?}",
            c.unaligned
        );
        if !own {
            // IPC gripper needs its typing predicates (room, ball, gripper) in the problem,
            // which the demo's problem does not have: a real difference, shown by witnesses.
            assert_eq!(c.verdict, Verdict::Differs, "{what}");
            independently_true(&c);
        }
    }
}
