//! Action costs end to end: the cost we compute for a real Fast Downward plan is the one Fast Downward
//! states (value and kind) on benchmarks with and without action costs; `validate` rejects a tampered
//! cost line, `plan` ends with the cost line, and an undefined cost value fails the step naming it.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{parse_plan_file, plan_cost, validate, CostKind, Plan};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn forge(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .output()
        .unwrap()
}

fn files(set: &str, problem: &str) -> (PathBuf, PathBuf) {
    (
        util::bench(&format!("{set}/domain.pddl")),
        util::bench(&format!("{set}/{problem}.pddl")),
    )
}

fn model(d: &Path, p: &Path) -> Model {
    let src = |f: &Path| Source::new(f.display().to_string(), util::read(f));
    import(&src(d), Some(&src(p))).unwrap().model
}

/// Fast Downward's own `sas_plan` for the task (lama-first), written in `dir`.
fn fd_plan(d: &Path, p: &Path, dir: &Path) -> String {
    let o = Command::new("python3")
        .arg(util::fast_downward())
        .args(["--alias", "lama-first"])
        .arg(d)
        .arg(p)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "Fast Downward failed on {}: {}",
        p.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    util::read(&dir.join("sas_plan"))
}

#[test]
fn our_cost_of_fast_downward_plans_is_the_cost_it_states() {
    let cases = [
        ("elevators", "p01", CostKind::General),
        ("elevators", "p02", CostKind::General),
        ("barman", "p01", CostKind::General),
        ("sokoban", "p01", CostKind::General),
        ("gripper", "p01", CostKind::Unit),
    ];
    for (set, problem, kind) in cases {
        let (d, p) = files(set, problem);
        let dir = tempfile::tempdir().unwrap();
        let text = fd_plan(&d, &p, dir.path());
        let file = parse_plan_file(&text).unwrap();
        let stated = file.stated_cost.expect("Fast Downward states the cost");
        assert_eq!(stated.kind, Some(kind), "{set}/{problem}: {text}");
        let m = model(&d, &p);
        let cost = plan_cost(&m, &file.plan).unwrap();
        assert_eq!(
            (cost.value, cost.kind),
            (stated.value, kind),
            "{set}/{problem}"
        );
        if kind == CostKind::General {
            // Action costs really count: the cost is not the step count.
            assert_ne!(cost.value, file.plan.steps.len() as u64, "{set}/{problem}");
        }
        let mut v = validate(&m, &file.plan);
        v.check_stated_cost(file.stated_cost);
        assert!(v.valid, "{set}/{problem}: {}", v.summary());
        assert_eq!(v.cost, Some(cost));

        // The command line: valid, with the cost in both formats.
        let plan_path = dir.path().join("sas_plan");
        let args = |fmt: &'static str| {
            vec![
                "validate".to_string(),
                d.display().to_string(),
                p.display().to_string(),
                plan_path.display().to_string(),
                "--format".into(),
                fmt.into(),
            ]
        };
        let human: Vec<String> = args("human");
        let o = forge(&human.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(0), "{set}/{problem}");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains(&format!("cost {cost}")), "{out}");
        let json: Vec<String> = args("json");
        let o = forge(&json.iter().map(String::as_str).collect::<Vec<_>>());
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["valid"], true);
        assert_eq!(j["cost"]["value"], cost.value);
        assert_eq!(j["stated_cost"]["value"], stated.value);
    }
}

#[test]
fn validate_rejects_a_tampered_cost_line() {
    let (d, p) = files("elevators", "p01");
    let dir = tempfile::tempdir().unwrap();
    let text = fd_plan(&d, &p, dir.path());
    let stated = parse_plan_file(&text).unwrap().stated_cost.unwrap().value;
    let wrong = stated + 1;
    let tampered = text.replace(
        &format!("; cost = {stated} (general cost)"),
        &format!("; cost = {wrong} (general cost)"),
    );
    assert_ne!(tampered, text);
    let bad = dir.path().join("tampered");
    std::fs::write(&bad, &tampered).unwrap();
    let (ds, ps, bs) = (
        d.display().to_string(),
        p.display().to_string(),
        bad.display().to_string(),
    );
    let o = forge(&["validate", &ds, &ps, &bs]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!("states cost {wrong}")) && out.contains(&format!("costs {stated}")),
        "{out}"
    );
    let o = forge(&["validate", &ds, &ps, &bs, "--format", "json"]);
    assert_eq!(o.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["valid"], false);
    assert_eq!(j["cost_mismatch"], true);
    assert_eq!(j["cost"]["value"], stated);
    assert_eq!(j["stated_cost"]["value"], wrong);

    // A cost line that cannot be read is unusable input, with its line number.
    std::fs::write(&bad, text.replace("(general cost)", "(free)")).unwrap();
    let o = forge(&["validate", &ds, &ps, &bs]);
    assert_eq!(o.status.code(), Some(2));
    let lines = text.lines().count();
    assert!(
        String::from_utf8_lossy(&o.stderr).contains(&format!(":{lines}:")),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn the_plan_command_ends_with_the_real_cost_and_validates() {
    let (d, p) = files("elevators", "p01");
    let (ds, ps) = (d.display().to_string(), p.display().to_string());
    let o = forge(&["plan", &ds, &ps]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let last = text.lines().last().unwrap();
    assert!(last.ends_with("(general cost)"), "{text}");
    let file = parse_plan_file(&text).unwrap();
    let m = model(&d, &p);
    assert_eq!(
        file.stated_cost.map(|c| c.value),
        Some(plan_cost(&m, &file.plan).unwrap().value)
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.txt");
    std::fs::write(&path, &text).unwrap();
    let o = forge(&["validate", &ds, &ps, &path.display().to_string()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    let o = forge(&["plan", &ds, &ps, "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["cost"]["kind"], "general");
    assert_eq!(j["cost"]["value"], file.stated_cost.unwrap().value);

    // A task without action costs: one per step.
    let (d, p) = files("gripper", "p01");
    let o = forge(&["plan", &d.display().to_string(), &p.display().to_string()]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let steps = text.lines().filter(|l| l.starts_with('(')).count();
    assert_eq!(
        text.lines().last().unwrap(),
        format!("; cost = {steps} (unit cost)")
    );
}

#[test]
fn an_undefined_cost_value_fails_its_step() {
    let (d, p) = files("elevators", "p01");
    let dir = tempfile::tempdir().unwrap();
    let file = parse_plan_file(&fd_plan(&d, &p, dir.path())).unwrap();
    let full = model(&d, &p);
    // Remove the value the third step's cost reads.
    let third = &file.plan.steps[2];
    let ai = full
        .actions
        .iter()
        .position(|a| a.name.eq_ignore_ascii_case(&third.action))
        .unwrap();
    let Some(pddl_forge::model::formula::Cost::Term { function, args }) =
        full.actions[ai].cost.clone()
    else {
        panic!("{third} has no cost term");
    };
    let action = &full.actions[ai];
    let ground: Vec<String> = args
        .iter()
        .map(|a| {
            let j = action.params.iter().position(|p| &p.name == a).unwrap();
            third.args[j].to_ascii_lowercase()
        })
        .collect();
    let mut m = full.clone();
    m.problem.numeric_init.retain(|n| {
        !(n.function.eq_ignore_ascii_case(&function)
            && n.args
                .iter()
                .map(|a| a.to_ascii_lowercase())
                .eq(ground.iter().cloned()))
    });
    assert_eq!(
        m.problem.numeric_init.len() + 1,
        full.problem.numeric_init.len()
    );
    // The first step using that value is the failing one.
    let first = file
        .plan
        .steps
        .iter()
        .position(|s| s == third)
        .map(|i| i + 1)
        .unwrap();
    let e = plan_cost(&m, &file.plan).unwrap_err();
    assert_eq!((e.step, e.kind.as_str()), (first, "undefined-cost"), "{e}");
    assert!(e.message.contains(&function), "{e}");
    let v = validate(&m, &file.plan);
    assert!(!v.valid);
    let f = v.failure.unwrap();
    assert_eq!((f.step, f.kind.as_str()), (first, "undefined-cost"));
    assert_eq!(v.cost, None);
}

#[test]
fn without_the_metric_a_plan_costs_one_per_step() {
    let (d, p) = files("elevators", "p01");
    let dir = tempfile::tempdir().unwrap();
    let file = parse_plan_file(&fd_plan(&d, &p, dir.path())).unwrap();
    let mut m = model(&d, &p);
    m.problem.minimize_total_cost = false;
    let c = plan_cost(&m, &file.plan).unwrap();
    assert_eq!(
        (c.value, c.kind),
        (file.plan.steps.len() as u64, CostKind::Unit)
    );
    assert_eq!(
        plan_cost(&m, &Plan::default()).unwrap().value,
        0,
        "the empty plan"
    );
}

#[test]
fn a_step_summary_from_an_older_journal_reads_without_a_cost() {
    let s = pddl_forge::pipeline::PlanSummary {
        plan: vec!["(a)".into()],
        cost: Some(pddl_forge::plan::PlanCost::unit(1)),
        ..Default::default()
    };
    let mut v = serde_json::to_value(&s).unwrap();
    assert_eq!(v["cost"]["kind"], "unit");
    v.as_object_mut().unwrap().remove("cost");
    let old: pddl_forge::pipeline::PlanSummary = serde_json::from_value(v).unwrap();
    assert_eq!(old.cost, None);
    assert_eq!(old.plan, s.plan);
}

/// A run state whose current model is `m`, with step 4's summary folded in.
fn state_with_plan(
    m: &Model,
    summary: pddl_forge::pipeline::PlanSummary,
) -> pddl_forge::pipeline::RunState {
    use pddl_forge::pipeline::{Event, Origin, RunState, Verdict};
    let events = [
        Event::ModelProposed {
            iteration: 0,
            origin: Origin::Opened,
            model: Some(pddl_forge::model::to_json_string(m)),
            raw: None,
            diagnostics: vec![],
            edits: vec![],
        },
        Event::Decided {
            iteration: 0,
            verdict: Verdict::Accept,
            by: pddl_forge::pipeline::Actor::Auto,
        },
        Event::Planned { job: None, summary },
    ];
    let mut s = RunState::default();
    for e in &events {
        s.apply(e);
    }
    s
}

#[test]
fn run_files_state_the_plans_cost_also_from_an_older_journal() {
    let (d, p) = files("elevators", "p01");
    let m = model(&d, &p);
    let dir = tempfile::tempdir().unwrap();
    let planner = pddl_forge::pipeline::Planner::Builtin;
    let summary = pddl_forge::pipeline::engine::summarize(
        &m,
        &planner,
        &pddl_forge::plan::Limits::standard(std::time::Duration::from_secs(60)),
        dir.path(),
    );
    let cost = summary.cost.expect("step 4 states the cost");
    assert_eq!(cost.kind, CostKind::General);
    let plan = pddl_forge::plan::parse_plan(&summary.plan.join("\n")).unwrap();
    assert_eq!(cost, plan_cost(&m, &plan).unwrap());
    let mut old = summary.clone();
    old.cost = None;
    for s in [summary, old] {
        let state = state_with_plan(&m, s);
        assert!(state.plan_for_current().is_some());
        let out = pddl_forge::pipeline::outputs::files(&state);
        let get = |n: &str| {
            out.iter()
                .find(|(f, _)| f == n)
                .map(|(_, t)| t.clone())
                .unwrap_or_else(|| panic!("no {n}"))
        };
        let txt = get("plan.txt");
        assert!(txt.ends_with(&format!("; cost = {cost}\n")), "{txt}");
        assert_eq!(
            parse_plan_file(&txt).unwrap().stated_cost.map(|c| c.value),
            Some(cost.value)
        );
        let report: serde_json::Value = serde_json::from_str(&get("report.json")).unwrap();
        assert_eq!(report["plan_cost"]["value"], cost.value);
        assert_eq!(report["plan_cost"]["kind"], "general");
        assert!(get("report.md").contains(&format!("cost {cost}")));
    }
}

#[test]
fn step_4_with_fast_downward_compares_its_cost_line_with_ours() {
    use pddl_forge::plan::{step4, Limits, Outcome, Planner};
    for (set, kind) in [
        ("elevators", CostKind::General),
        ("sokoban", CostKind::General),
        ("barman", CostKind::General),
    ] {
        let (d, p) = files(set, "p01");
        let m = model(&d, &p);
        let dir = tempfile::tempdir().unwrap();
        let r = step4(
            &m,
            &Planner::FastDownward(util::fast_downward()),
            &Limits::standard(std::time::Duration::from_secs(120)),
            dir.path(),
        );
        let plan = match &r.outcome {
            Outcome::Solved(plan) => plan.clone(),
            o => panic!("{set}: expected solved, got {o:?}\n{}", r.log),
        };
        // Fast Downward's cost line, read from the plan file, is our cost of its plan.
        let stated = r
            .stated_cost
            .unwrap_or_else(|| panic!("{set}: no cost line in the plan file:\n{}", r.log));
        let ours = plan_cost(&m, &plan).unwrap();
        assert_eq!(
            (stated.value, stated.kind),
            (ours.value, Some(kind)),
            "{set}"
        );
        assert_ne!(
            ours.value,
            plan.steps.len() as u64,
            "{set}: costs really count"
        );
        // ... and the step-4 report says they match.
        let summary = r
            .analysis
            .as_ref()
            .and_then(|a| a.plan.clone())
            .unwrap_or_default();
        assert!(
            summary.contains(&format!("cost {ours} as the plan file states")),
            "{set}: {summary}"
        );
    }
}

/// Roads a→b, b→c and a→c, but only a→b and b→c have a length: Fast Downward's translator has no
/// instance `drive a c` (its cost has no value), so the only plans drive through b, at cost 2.
const PARTIAL_COSTS_DOMAIN: &str = "(define (domain roads)
  (:requirements :strips :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place))
  (:functions (road-length ?a ?b - place) (total-cost))
  (:action drive
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) (road-length ?from ?to)))))";

const PARTIAL_COSTS_PROBLEM: &str = "(define (problem trip) (:domain roads)
  (:objects a b c - place)
  (:init (at a) (road a b) (road b c) (road a c)
         (= (road-length a b) 1) (= (road-length b c) 1) (= (total-cost) 0))
  (:goal (at c))
  (:metric minimize (total-cost)))";

#[test]
fn an_instance_whose_cost_has_no_value_does_not_exist_for_any_front_end() {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (
        dir.path().join("domain.pddl"),
        dir.path().join("problem.pddl"),
    );
    std::fs::write(&d, PARTIAL_COSTS_DOMAIN).unwrap();
    std::fs::write(&p, PARTIAL_COSTS_PROBLEM).unwrap();
    let (ds, ps) = (d.display().to_string(), p.display().to_string());

    // The real Fast Downward: the cost it finds.
    let fd = parse_plan_file(&fd_plan(&d, &p, dir.path())).unwrap();
    let fd_cost = fd.stated_cost.expect("Fast Downward states the cost").value;
    assert_eq!(fd_cost, 2, "{:?}", fd.plan);

    // `plan` (built-in): solved, validated, at that cost.
    let o = forge(&["plan", &ds, &ps, "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(0), "{j}");
    assert_eq!(j["status"], "solved", "{j}");
    assert_eq!(j["cost"]["value"], fd_cost, "{j}");
    assert_eq!(j["plan"], serde_json::json!(["(drive a b)", "(drive b c)"]));

    // `analyze` (step 4 in one run): the same plan, no error.
    let o = forge(&["analyze", &ds, &ps, "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(0), "{j}");
    assert_eq!(j["planner"]["status"], "solved", "{j}");
    assert_eq!(j["plan"].as_array().map(Vec::len), Some(2), "{j}");

    // The instance the search must not use fails its step, also without the metric.
    let m = model(&d, &p);
    let short = pddl_forge::plan::parse_plan("(drive a c)").unwrap();
    for metric in [true, false] {
        let mut m = m.clone();
        m.problem.minimize_total_cost = metric;
        let v = validate(&m, &short);
        let f = v.failure.expect("drive a c does not exist");
        assert_eq!(
            (f.step, f.kind.as_str()),
            (1, "undefined-cost"),
            "{}",
            f.message
        );
        assert!(f.message.contains("road-length(a, c)"), "{}", f.message);
    }
}

#[test]
fn an_action_whose_every_cost_is_undefined_is_unreachable_for_that_reason() {
    // Only a→c is a road, and it has no length: `drive` has no instance at all.
    let problem = PARTIAL_COSTS_PROBLEM.replace("(road a b) (road b c) ", "");
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (
        dir.path().join("domain.pddl"),
        dir.path().join("problem.pddl"),
    );
    std::fs::write(&d, PARTIAL_COSTS_DOMAIN).unwrap();
    std::fs::write(&p, problem).unwrap();
    let a = pddl_forge::plan::analyze(&model(&d, &p), None);
    let u = &a.unreachable_actions;
    assert_eq!(u.len(), 1, "{a:?}");
    assert_eq!(u[0].reasons[0].kind, "undefined-cost", "{:?}", u[0].reasons);
}
