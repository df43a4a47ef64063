//! `pddl-forge compare`: real blocksworld and gripper PDDL with behaviour faults injected (a
//! missing precondition, a missing delete, an extra effect, a goal made unreachable), renamed
//! copies, and an LLM-written blocksworld against its golden IPC domain. Every witness is checked by
//! the independent validator (unified-planning, `scripts/cross_validate.py`) on the two tasks the
//! comparison ran: on the accepting side every step applies (and a plan reaches the goal), on the
//! other the step `diverges_at` fails, or every step applies and the goal (or the witness's literal)
//! holds on one side only. Both directions: faults that let the candidate do more and less.

use crate::util;
use pddl_forge::behaviour::order::{inverse, placed};
use pddl_forge::behaviour::{compare, Alignment, Comparison, Options, Verdict, Witness};
use pddl_forge::model::{Literal, Model};
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

pub fn forge(args: &[&str]) -> (i32, Value, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let v = if args.contains(&"json") {
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
    } else {
        Value::String(stdout)
    };
    (
        o.status.code().unwrap_or(-1),
        v,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub fn text(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// `domain` with `from` replaced by `to` (which must occur).
pub fn edited(domain: &str, from: &str, to: &str) -> String {
    assert!(domain.contains(from), "{from} is not in the domain");
    domain.replacen(from, to, 1)
}

pub fn model(domain: &str, problem: Option<&str>) -> Model {
    import(
        &Source::new("domain.pddl", domain),
        problem.map(|p| Source::new("problem.pddl", p)).as_ref(),
    )
    .unwrap()
    .model
}

fn opts() -> Options {
    Options::standard(Duration::from_secs(60))
}

/// `candidate` (a domain's text) on `problem` compared with the reference domain `reference`, on
/// the candidate's problem, as `compare` does without `--align`.
pub fn on_candidate_problem(
    candidate: &str,
    problem: &str,
    reference: &str,
    opts: &Options,
) -> Comparison {
    compare(
        &model(candidate, Some(problem)),
        &model(reference, None),
        false,
        &Alignment::default(),
        opts,
    )
}

/// Every name of blocksworld renamed: predicates, actions, the domain, and the objects `bN` as
/// `blockN`.
fn renamed(domain: &str, problem: &str) -> (String, String) {
    let words = [
        ("(clear", "(free"),
        ("on-table", "ontable"),
        ("arm-empty", "handempty"),
        ("holding", "held"),
        ("pickup", "pick-up"),
        ("putdown", "put-down"),
        ("unstack", "take-off"),
        ("(on ", "(on-top "),
        ("blocksworld-4ops", "bw-renamed"),
    ];
    let mut d = domain.to_string();
    let mut p = problem.to_string();
    for (a, b) in words {
        d = d.replace(a, b);
        p = p.replace(a, b);
    }
    for i in 1..=9 {
        p = p.replace(&format!("b{i} "), &format!("block{i} "));
        p = p.replace(&format!("b{i})"), &format!("block{i})"));
    }
    (d, p)
}

/// One check for the independent validator: a task and a plan, and whether it must be valid.
pub struct Check {
    pub domain: PathBuf,
    pub problem: PathBuf,
    pub plan: Vec<String>,
    pub valid: bool,
    pub what: String,
}

/// Writes `m`'s domain and its problem with `goal` as the goal (empty: every plan whose steps
/// apply is valid) into `dir`, named by `tag`.
fn task(dir: &Path, tag: &str, m: &Model, goal: Option<Vec<Literal>>) -> (PathBuf, PathBuf) {
    let mut m = m.clone();
    if let Some(g) = goal {
        m.problem.goal = g;
        m.problem.goal_formulas.clear();
    }
    let d = dir.join(format!("{tag}-domain.pddl"));
    let p = dir.join(format!("{tag}-problem.pddl"));
    std::fs::write(&d, compile_domain(&m)).unwrap();
    std::fs::write(&p, compile_problem(&m)).unwrap();
    (d, p)
}

/// `on(a, b)` as a literal.
fn literal(t: &str) -> Literal {
    let (name, rest) = t.split_once('(').unwrap();
    let args: Vec<&str> = rest
        .trim_end_matches(')')
        .split(',')
        .map(str::trim)
        .filter(|a| !a.is_empty())
        .collect();
    Literal::pos(name, &args)
}

/// The literal put into the other vocabulary by the comparison's alignment.
pub fn across(l: &Literal, c: &Comparison, to_reference: bool) -> Literal {
    let find = |map: &std::collections::BTreeMap<String, Option<String>>, x: &str| -> String {
        if to_reference {
            map.get(x)
                .cloned()
                .flatten()
                .unwrap_or_else(|| x.to_string())
        } else {
            map.iter()
                .find(|(_, v)| v.as_deref() == Some(x))
                .map_or_else(|| x.to_string(), |(k, _)| k.clone())
        }
    };
    let args: Vec<String> = l
        .args
        .iter()
        .map(|a| find(&c.alignment.objects, a))
        .collect();
    let predicate = find(&c.alignment.predicates, &l.predicate);
    // The arguments in the other side's order: the candidate's argument i is the reference's
    // argument p[i].
    let candidate_name = if to_reference {
        &l.predicate
    } else {
        &predicate
    };
    let args = match c.alignment.parameters.predicates.get(candidate_name) {
        Some(p) if to_reference => placed(&args, Some(p)),
        Some(p) => placed(&args, Some(&inverse(p))),
        None => args,
    };
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    Literal::pos(predicate, &args)
}

/// A witness as the checks read it: from a [`Witness`] or from a suite case's JSON evidence.
pub struct Parted<'a> {
    pub kind: &'a str,
    pub candidate_plan: &'a [String],
    pub reference_plan: &'a [String],
    pub accepted_by: &'a str,
    pub diverges_at: usize,
    pub literal: Option<&'a str>,
    pub detail: &'a str,
}

impl<'a> From<&'a Witness> for Parted<'a> {
    fn from(w: &'a Witness) -> Self {
        Parted {
            kind: w.kind.word(),
            candidate_plan: &w.candidate_plan,
            reference_plan: &w.reference_plan,
            accepted_by: w.accepted_by,
            diverges_at: w.diverges_at,
            literal: w.literal.as_deref(),
            detail: &w.detail,
        }
    }
}

/// The checks that make `w` true, on the two tasks (`candidate`, `reference`) it was found on;
/// `across` puts a literal into the other vocabulary (`true`: into the reference's).
pub fn checks(
    dir: &Path,
    n: usize,
    (candidate, reference): (&Model, &Model),
    across: &dyn Fn(&Literal, bool) -> Literal,
    w: &Parted,
) -> Vec<Check> {
    let mut out = Vec::new();
    let tag = |side: &str, what: &str| format!("w{n}-{side}-{what}");
    let mut add =
        |side: &str, goal: Option<Vec<Literal>>, steps: usize, valid: bool, what: &str| {
            let (m, plan) = if side == "candidate" {
                (candidate, w.candidate_plan)
            } else {
                (reference, w.reference_plan)
            };
            let (domain, problem) = task(dir, &tag(side, what), m, goal);
            out.push(Check {
                domain,
                problem,
                plan: plan[..steps].to_vec(),
                valid,
                what: format!(
                    "witness {n} ({}) on the {side}: {what}, {steps} step(s)",
                    w.kind
                ),
            });
        };
    let len = w.candidate_plan.len();
    assert_eq!(len, w.reference_plan.len());
    let k = w.diverges_at;
    let free = || Some(Vec::new());
    match w.accepted_by {
        "both" => {
            assert_eq!(k, len);
            let lit = literal(w.literal.unwrap());
            add("candidate", free(), len, true, "every step applies");
            add("reference", free(), len, true, "every step applies");
            // The literal is said of the side it holds on; the other side gets its counterpart.
            let holds_on_candidate = w.detail.contains("holds on the candidate");
            let (lc, lr) = if holds_on_candidate {
                (lit.clone(), across(&lit, true))
            } else {
                (across(&lit, false), lit.clone())
            };
            add(
                "candidate",
                Some(vec![lc]),
                len,
                holds_on_candidate,
                "the literal",
            );
            add(
                "reference",
                Some(vec![lr]),
                len,
                !holds_on_candidate,
                "the literal",
            );
        }
        side => {
            let other = if side == "candidate" {
                "reference"
            } else {
                "candidate"
            };
            let whole_plan = matches!(w.kind, "plan" | "goal");
            if whole_plan {
                add(side, None, len, true, "the plan reaches the goal");
            } else {
                assert_eq!(k, len, "a step witness parts at its last step");
                add(side, free(), len, true, "every step applies");
            }
            if k <= len {
                add(
                    other,
                    free(),
                    k - 1,
                    true,
                    "the steps before diverges_at apply",
                );
                add(other, free(), k, false, "step diverges_at fails");
            } else {
                assert_eq!(k, len + 1);
                add(other, free(), len, true, "every step applies");
                add(other, None, len, false, "the goal is false at the end");
            }
        }
    }
    out
}

/// Runs every check through the independent validator in one call, and asserts each verdict.
pub fn independently_true(c: &Comparison) {
    let sides = c.sides.as_ref().unwrap();
    let across = |l: &Literal, to_reference: bool| across(l, c, to_reference);
    let parted: Vec<Parted> = c.witnesses.iter().map(Parted::from).collect();
    witnesses_true(
        (&sides.candidate, &sides.reference),
        &across,
        &parted,
        &format!("{:#?}", c.witnesses),
    );
}

/// Every witness of `witnesses`, found on the tasks `candidate` and `reference`, checked by the
/// independent validator in one call (`shown`: the witnesses, for a failure's message).
pub fn witnesses_true(
    sides: (&Model, &Model),
    across: &dyn Fn(&Literal, bool) -> Literal,
    witnesses: &[Parted],
    shown: &str,
) {
    assert!(!witnesses.is_empty());
    let dir = tempfile::tempdir().unwrap();
    let mut all = Vec::new();
    for (i, w) in witnesses.iter().enumerate() {
        all.extend(checks(dir.path(), i + 1, sides, across, w));
    }
    let mut list = String::new();
    for (i, ch) in all.iter().enumerate() {
        let plan = dir.path().join(format!("plan-{i}.txt"));
        std::fs::write(&plan, ch.plan.join("\n") + "\n").unwrap();
        list.push_str(&format!(
            "{}\t{}\t{}\n",
            s(&ch.domain),
            s(&ch.problem),
            s(&plan)
        ));
    }
    let tasks = dir.path().join("tasks.tsv");
    std::fs::write(&tasks, list).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/cross_validate.py");
    let o = Command::new(util::cross_validator_python())
        .arg(script)
        .arg("--tasks")
        .arg(&tasks)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines.len(),
        all.len(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for (ch, line) in all.iter().zip(&lines) {
        assert!(!line.starts_with("error"), "{}: {line}", ch.what);
        assert_eq!(
            line.starts_with("valid"),
            ch.valid,
            "{}: the independent validator says {line}\nplan: {:?}\nwitnesses: {shown}",
            ch.what,
            ch.plan,
        );
    }
}

fn blocksworld() -> (String, String) {
    (
        text(&util::bench("blocksworld/domain.pddl")),
        text(&util::bench("blocksworld/p05.pddl")),
    )
}

fn accepted_by(c: &Comparison, side: &str) -> bool {
    c.witnesses.iter().any(|w| w.accepted_by == side)
}

#[test]
fn injected_faults_are_found_in_both_directions_and_every_witness_is_true() {
    let (d, p) = blocksworld();
    let faults = [
        // A missing precondition: stack onto a block that is not clear.
        edited(&d, "(and (clear ?underob) (holding ?ob))", "(holding ?ob)"),
        // A missing delete: pickup leaves the block on the table.
        edited(&d, "(not (on-table ?ob)) \n", "\n"),
        // An extra effect: putdown keeps holding the block.
        edited(&d, "(on-table ?ob) \n", "(on-table ?ob) (holding ?ob)\n"),
    ];
    for (i, f) in faults.iter().enumerate() {
        let faulty = model(f, Some(&p));
        let good = model(&d, Some(&p));
        // The fault's side accepts more: candidate first, then as the reference.
        let c = compare(
            &faulty,
            &model(&d, None),
            false,
            &Alignment::default(),
            &opts(),
        );
        assert_eq!(c.verdict, Verdict::Differs, "fault {i}: {:#?}", c.witnesses);
        assert!(
            accepted_by(&c, "candidate"),
            "fault {i}: {:#?}",
            c.witnesses
        );
        let a = c.agreement.unwrap();
        assert!(a.candidate_in_reference < 1.0, "fault {i}: {a:?}");
        assert_eq!(a.reference_in_candidate, 1.0, "fault {i}: {a:?}");
        independently_true(&c);
        let r = compare(
            &good,
            &model(f, None),
            false,
            &Alignment::default(),
            &opts(),
        );
        assert_eq!(r.verdict, Verdict::Differs, "fault {i} reversed");
        assert!(
            accepted_by(&r, "reference"),
            "fault {i} reversed: {:#?}",
            r.witnesses
        );
        independently_true(&r);
    }
}

#[test]
fn a_stricter_candidate_is_rejected_by_its_own_steps_on_gripper() {
    let d = text(&util::bench("gripper/domain.pddl"));
    let p = text(&util::bench("gripper/p01.pddl"));
    // An extra precondition: drop demands a free gripper besides, never true while the gripper
    // carries the ball, so the candidate can never drop a ball.
    let strict = edited(
        &d,
        "(carry ?obj ?gripper) (at-robby ?room))",
        "(carry ?obj ?gripper) (at-robby ?room) (free ?gripper))",
    );
    let c = on_candidate_problem(&strict, &p, &d, &opts());
    assert_eq!(c.verdict, Verdict::Differs);
    assert!(accepted_by(&c, "reference"), "{:#?}", c.witnesses);
    let a = c.agreement.unwrap();
    assert!(a.reference_in_candidate < 1.0, "{a:?}");
    assert_eq!(a.candidate_in_reference, 1.0, "{a:?}");
    independently_true(&c);
}

#[test]
fn a_goal_one_side_proves_unreachable_has_the_other_sides_plan_as_witness() {
    let (d, p) = blocksworld();
    // stack never puts a block on another: the goal's on(b1, b3) is unreachable.
    let broken = edited(&d, "(on ?ob ?underob)\n", "\n");
    let c = on_candidate_problem(&broken, &p, &d, &opts());
    assert_eq!(c.verdict, Verdict::Differs);
    let plans = &c.explored.plans;
    assert_eq!(plans[0].outcome, "unsolvable", "{plans:?}");
    assert_eq!(plans[1].outcome, "solved", "{plans:?}");
    let w = c
        .witnesses
        .iter()
        .find(|w| w.kind == pddl_forge::behaviour::Kind::Plan)
        .expect("the reference's plan is a witness");
    assert_eq!(w.accepted_by, "reference");
    assert!(
        w.detail.contains("proves the goal unreachable")
            && w.detail
                .contains("); the reference accepts the plan, the candidate rejects"),
        "{}",
        w.detail
    );
    independently_true(&c);
}

#[test]
fn a_model_and_a_renamed_copy_of_it_show_no_difference() {
    let (d, p) = blocksworld();
    let same = on_candidate_problem(&d, &p, &d, &opts());
    assert_eq!(
        same.verdict,
        Verdict::NoDifferenceFound,
        "{:#?}",
        same.witnesses
    );
    let (rd, rp) = renamed(&d, &p);
    let c = compare(
        &model(&d, Some(&p)),
        &model(&rd, Some(&rp)),
        true,
        &Alignment::default(),
        &opts(),
    );
    assert_eq!(
        c.verdict,
        Verdict::NoDifferenceFound,
        "{:#?} {:#?}",
        c.unaligned,
        c.witnesses
    );
    for x in [&same, &c] {
        let a = x.agreement.unwrap();
        assert_eq!(
            (a.candidate_in_reference, a.reference_in_candidate),
            (1.0, 1.0)
        );
        assert!(x.explored.complete);
        assert!(x.explored.breadth_first.states > 1);
    }
    let al = &c.alignment;
    assert_eq!(al.predicates["on-table"].as_deref(), Some("ontable"));
    assert_eq!(al.predicates["clear"].as_deref(), Some("free"));
    assert_eq!(al.predicates["on"].as_deref(), Some("on-top"));
    assert_eq!(al.actions["unstack"].as_deref(), Some("take-off"));
    assert_eq!(al.objects["b1"].as_deref(), Some("block1"));
}

#[test]
fn an_llm_written_blocksworld_differs_from_its_golden_domain() {
    // GPT-4's blocksworld (typed, names as in the golden one) forgets that a held block is not
    // clear: it can stack a block on itself.
    let dir = tempfile::tempdir().unwrap();
    let golden_problem = text(&util::bench("blocks-typed/p01.pddl")).replace(" - block", "");
    let gp = dir.path().join("golden-p01.pddl");
    std::fs::write(&gp, &golden_problem).unwrap();
    let llm = util::llm_output("tyrel2024/gpt-4/blocks/default/domain.pddl");
    let golden = util::llm_output("tyrel2024/golden/blocks.pddl");
    let c = compare(
        &model(&text(&llm), None),
        &model(&text(&golden), Some(&golden_problem)),
        true,
        &Alignment::default(),
        &opts(),
    );
    assert_eq!(c.verdict, Verdict::Differs);
    let onto_itself = |step: &str| {
        let words: Vec<&str> = step.trim_matches(['(', ')']).split(' ').collect();
        words.len() == 3 && words[0] == "stack" && words[1] == words[2]
    };
    assert!(
        c.witnesses.iter().any(|w| w.accepted_by == "candidate"
            && w.candidate_plan.last().is_some_and(|s| onto_itself(s))),
        "{:#?}",
        c.witnesses
    );
    independently_true(&c);
    // GPT-3.5's has no hand (no handempty: compared through behaviour, it lifts two blocks at
    // once) and Mixtral's other faults: every witness true there too.
    for other in [
        "tyrel2024/gpt-3.5/blocks/no_context_temperature_0/domain.pddl",
        "tyrel2024/mistralai_Mixtral-8x7B-Instruct-v0.1/blocks/no_context_temperature_0.1/domain.pddl",
    ] {
        let c = compare(
            &model(&text(&util::llm_output(other)), None),
            &model(&text(&golden), Some(&golden_problem)),
            true,
            &Alignment::default(),
            &opts(),
        );
        assert_eq!(c.verdict, Verdict::Differs, "{other}: {:#?}", c.unaligned);
        independently_true(&c);
    }
    // The same through the command line, a domain alone as the candidate.
    let (code, v, err) = forge(&[
        "compare",
        s(&llm),
        "--reference",
        s(&golden),
        s(&gp),
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(v["verdict"], "differs");
    assert_eq!(v["alignment"]["types"]["BLOCK"], "OBJECT");
    assert_eq!(v["explored"]["problem"], "reference");
}

/// blocksworld with one more action (`teleport`, or `beam` with other uses).
fn with_action(d: &str, name: &str) -> String {
    let body = if name == "teleport" {
        ":parameters (?ob) :precondition (clear ?ob) :effect (on-table ?ob)"
    } else {
        ":parameters (?ob) :precondition (holding ?ob) :effect (clear ?ob)"
    };
    d.trim_end().strip_suffix(')').unwrap().to_string() + &format!("\n(:action {name} {body}))\n")
}

/// A workspace: blocksworld, p05, their renamed copies, and blocksworld with `teleport` and with
/// `beam`.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = blocksworld();
    std::fs::write(dir.path().join("domain.pddl"), &d).unwrap();
    std::fs::write(dir.path().join("p05.pddl"), &p).unwrap();
    let (rd, rp) = renamed(&d, &p);
    std::fs::write(dir.path().join("renamed.pddl"), rd).unwrap();
    std::fs::write(dir.path().join("renamed-p05.pddl"), rp).unwrap();
    std::fs::write(
        dir.path().join("teleport.pddl"),
        with_action(&d, "teleport"),
    )
    .unwrap();
    std::fs::write(dir.path().join("beam.pddl"), with_action(&d, "beam")).unwrap();
    dir
}

#[test]
fn exit_codes_say_no_difference_differs_and_cannot_compare() {
    let dir = workspace();
    let f = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (code, out, _) = forge(&[
        "compare",
        &f("domain.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("renamed.pddl"),
        &f("renamed-p05.pddl"),
    ]);
    assert_eq!(code, 0, "{out}");
    let out = out.as_str().unwrap().to_string();
    assert!(out.contains("verdict: no-difference-found"), "{out}");
    assert!(out.contains("clear -> free"), "{out}");
    assert!(out.contains("agreement: 1.00"), "{out}");
    // An action with no counterpart is compared through behaviour: the reference rejects its
    // steps.
    let (code, v, err) = forge(&[
        "compare",
        &f("teleport.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("domain.pddl"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(v["verdict"], "differs");
    assert_eq!(v["alignment"]["actions"]["teleport"], Value::Null);
    assert_eq!(v["without_counterpart"][0]["name"], "teleport", "{v:#}");
    let last_steps: Vec<String> = v["witnesses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            w["candidate_plan"]
                .as_array()
                .unwrap()
                .last()
                .unwrap()
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert!(
        last_steps.iter().any(|s| s.starts_with("(teleport")),
        "{last_steps:?}"
    );
    // Two leftovers that could pair: named, and nothing is compared.
    let (code, v, _) = forge(&[
        "compare",
        &f("teleport.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("beam.pddl"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 2);
    assert_eq!(v["verdict"], "cannot-compare");
    let named: Vec<(&str, &str)> = v["unaligned"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| (u["name"].as_str().unwrap(), u["side"].as_str().unwrap()))
        .collect();
    assert_eq!(
        named,
        [("teleport", "candidate"), ("beam", "reference")],
        "{v:#}"
    );
    assert!(v["witnesses"].as_array().unwrap().is_empty());
    // --align says which: teleport has no counterpart, so neither has beam.
    std::fs::write(
        dir.path().join("align.json"),
        r#"{"actions": {"TELEPORT": null}}"#,
    )
    .unwrap();
    let (code, v, err) = forge(&[
        "compare",
        &f("teleport.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("beam.pddl"),
        "--align",
        &f("align.json"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(v["verdict"], "differs");
    assert_eq!(
        v["without_counterpart"].as_array().unwrap().len(),
        1,
        "{v:#}"
    );
    assert_eq!(v["without_counterpart"][0]["name"], "beam", "{v:#}");
    // And when it says teleport is beam, that is what is compared.
    std::fs::write(
        dir.path().join("same.json"),
        r#"{"actions": {"teleport": "beam"}}"#,
    )
    .unwrap();
    let (code, v, err) = forge(&[
        "compare",
        &f("teleport.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("beam.pddl"),
        "--align",
        &f("same.json"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(v["alignment"]["actions"]["teleport"], "beam");
    assert!(v["without_counterpart"].as_array().unwrap().is_empty());
    // An --align naming what does not exist is refused, naming it.
    std::fs::write(
        dir.path().join("bad.json"),
        r#"{"predicates": {"clear": "nope"}}"#,
    )
    .unwrap();
    let (code, _, err) = forge(&[
        "compare",
        &f("domain.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("domain.pddl"),
        "--align",
        &f("bad.json"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("no predicate named nope"), "{err}");
    std::fs::write(dir.path().join("unknown.json"), r#"{"fluents": {}}"#).unwrap();
    let (code, _, err) = forge(&[
        "compare",
        &f("domain.pddl"),
        &f("p05.pddl"),
        "--reference",
        &f("domain.pddl"),
        "--align",
        &f("unknown.json"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("fluents"), "{err}");
    // A domain alone needs the reference's problem.
    let (code, _, err) = forge(&[
        "compare",
        &f("domain.pddl"),
        "--reference",
        &f("domain.pddl"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("needs the reference's problem"), "{err}");
}

#[test]
fn a_limit_is_never_a_finding() {
    let d = util::bench("blocksworld/domain.pddl");
    let p = util::bench("blocksworld/p15.pddl");
    let (code, v, _) = forge(&[
        "compare",
        s(&d),
        s(&p),
        "--reference",
        s(&d),
        "--timeout",
        "0.001",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{v:#}");
    assert_eq!(v["verdict"], "unknown", "{v:#}");
    assert!(v["witnesses"].as_array().unwrap().is_empty());
    assert_eq!(v["explored"]["complete"], false);
    assert!(v["explored"]["stopped"].is_string(), "{v:#}");
}

#[test]
fn a_difference_the_validator_cannot_confirm_is_never_no_difference_found() {
    // drop aligned to nothing, though the reference has a drop of its own: the walks that drop a
    // ball are rejected, yet such a step in the reference's names is the reference's drop, which
    // applies. No witness can be confirmed, and the verdict must not say there is no difference.
    let d = text(&util::bench("gripper/domain.pddl"));
    let p = text(&util::bench("gripper/p01.pddl"));
    let mut fixed = Alignment::default();
    fixed.actions.insert("drop".into(), None);
    let c = compare(
        &model(&d, Some(&p)),
        &model(&d, None),
        false,
        &fixed,
        &opts(),
    );
    assert_ne!(c.verdict, Verdict::NoDifferenceFound, "{c:#?}");
    let a = c.agreement.unwrap();
    assert!(a.candidate_in_reference < 1.0, "{a:?}");
    if c.witnesses.is_empty() {
        assert_eq!(c.verdict, Verdict::Unknown);
        assert!(c
            .explored
            .stopped
            .as_deref()
            .unwrap()
            .contains("does not confirm"));
    }
}

/// Miconic (benchmarks-adl, conditional effects) on `p`, its goal written as a formula: every
/// passenger served, and a disjunction that always holds.
fn miconic_with_formula_goal(p: &str) -> (String, String) {
    let adl = util::benchmarks_adl_dir().join("miconic-simpleadl");
    let d = text(&adl.join("domain.pddl"));
    let p = text(&adl.join(p));
    let goal = p.find("(:goal").unwrap();
    let p = format!(
        "{}(:goal (and (forall (?p - passenger) (served ?p)) (or (lift-at f0) (not (lift-at f0))))))\n",
        &p[..goal]
    );
    (d, p)
}

#[test]
fn a_goal_beyond_literals_is_put_into_the_other_vocabulary_and_checked_on_both_sides() {
    let (d, p) = miconic_with_formula_goal("p03.pddl");
    let rename = |s: &str| {
        [
            ("served", "done"),
            ("lift-at", "elevator-at"),
            ("passenger", "person"),
            ("(:action stop", "(:action halt"),
            ("domain miconic", "domain elevator"),
        ]
        .iter()
        .fold(s.to_string(), |s, (a, b)| s.replace(a, b))
    };
    // A renamed copy, on its own problem: the goal's formula in the model's names, no difference.
    let c = compare(
        &model(&d, Some(&p)),
        &model(&rename(&d), Some(&rename(&p))),
        true,
        &Alignment::default(),
        &opts(),
    );
    assert_eq!(
        c.verdict,
        Verdict::NoDifferenceFound,
        "{:#?} {:#?}",
        c.unaligned,
        c.reason
    );
    let a = c.agreement.unwrap();
    assert_eq!(
        (a.candidate_in_reference, a.reference_in_candidate),
        (1.0, 1.0)
    );
    let goal = c.sides.as_ref().unwrap().candidate.problem.goal_formulas[0].to_string();
    assert_eq!(goal, "forall(p: PASSENGER): served(p)");
    assert_eq!(c.alignment.predicates["served"].as_deref(), Some("done"));
    // A stop that serves every boarded passenger, wherever they go: the candidate reaches the
    // goal where the reference does not, both sides' goal tested by the validator.
    let faulty = edited(&d, "(destin ?p ?f))", "(or (destin ?p ?f) (boarded ?p)))");
    let c = on_candidate_problem(&faulty, &p, &d, &opts());
    assert_eq!(c.verdict, Verdict::Differs, "{:#?}", c.unaligned);
    let goal_witness = c.witnesses.iter().find(|w| {
        w.accepted_by == "candidate"
            && w.diverges_at == w.candidate_plan.len() + 1
            && w.literal.as_deref() == Some("forall(p: PASSENGER): served(p)")
    });
    assert!(goal_witness.is_some(), "{:#?}", c.witnesses);
    independently_true(&c);
}
