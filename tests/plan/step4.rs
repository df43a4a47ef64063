//! `plan::step4`: planning, plan validation and the analysis over one grounding under one set of
//! limits — solved with both planners on a real benchmark, a grounding blow-up stopped by the memory
//! limit, the time limit and a cancel (typed, with their JSON words), a Fast Downward plan that does
//! not validate is an error, and `Status` reads the words back.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{step4, Limits, Outcome, Planner, Status, Step4Report, Verdict};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn gripper() -> Model {
    let d = util::bench("gripper/domain.pddl");
    let p = util::bench("gripper/p01.pddl");
    let ds = Source::new(d.display().to_string(), util::read(&d));
    let ps = Source::new(p.display().to_string(), util::read(&p));
    import(&ds, Some(&ps)).unwrap().model
}

/// One action with six parameters over 40 objects of one type: 40^6 ground actions.
/// Six parameters over 40 objects: about 4.1e9 ground instances, refused before grounding.
fn blowup() -> Model {
    blowup_sized(6, 40)
}

/// `params` parameters over `objects` objects and no precondition to narrow them: grounding builds
/// every combination (5 over 24: 8e6 instances, under the 8 GiB the limit tests allow; seconds of
/// grounding in a debug build).
fn blowup_sized(params: usize, objects: usize) -> Model {
    let vars: Vec<String> = (0..params).map(|i| format!("?p{i}")).collect();
    let domain = format!(
        "(define (domain blowup) (:requirements :strips :typing) (:types thing)
  (:predicates (ready) (done ?a - thing))
  (:action six :parameters ({} - thing)
    :precondition (ready) :effect (done ?p0)))",
        vars.join(" ")
    );
    let objects: Vec<String> = (1..=objects).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem blowup-p) (:domain blowup) (:objects {} - thing) (:init (ready)) (:goal (done o1)))",
        objects.join(" ")
    );
    let ds = Source::new("blowup-domain.pddl".to_string(), domain);
    let ps = Source::new("blowup-problem.pddl".to_string(), problem);
    import(&ds, Some(&ps)).unwrap().model
}

fn generous() -> Duration {
    Duration::from_secs(20)
}

fn run(model: &Model, planner: &Planner, limits: &Limits) -> (Step4Report, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let r = step4(model, planner, limits, dir.path());
    (r, dir)
}

fn status_word(r: &Step4Report) -> serde_json::Value {
    serde_json::to_value(r).unwrap()["status"].clone()
}

#[test]
fn builtin_solves_gripper_and_analyses_it() {
    let (r, _dir) = run(&gripper(), &Planner::Builtin, &Limits::standard(generous()));
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
    assert_eq!(r.planner, "built-in");
    let a = r.analysis.as_ref().expect("an analysis");
    assert_eq!(a.verdict, Verdict::Valid, "{}", a.verdict_text);
    assert!(a.plan.as_deref().unwrap().contains("valid"));
    assert!(r.analysis_stopped.is_none());
    assert!(r.facts > 0 && r.ground_actions > 0 && r.expanded > 0);
    assert_eq!(a.reachable_ground_actions, r.ground_actions);
    assert!(r.seconds >= r.planner_seconds);
    assert_eq!(status_word(&r), "solved");
}

#[test]
fn a_grounding_blowup_stops_at_the_memory_limit() {
    let limits = Limits {
        max_memory_bytes: Some(64 << 20),
        timeout: Some(generous()),
        ..Limits::default()
    };
    let (r, _dir) = run(&blowup(), &Planner::Builtin, &limits);
    assert!(
        matches!(&r.outcome, Outcome::MemoryLimit(m) if m.contains("action 'six'")),
        "{:?}",
        r.outcome
    );
    assert!(r.analysis.is_none());
    assert_eq!(r.analysis_stopped, Some(Status::MemoryLimit));
    assert_eq!(status_word(&r), "memory-limit");
    let v = serde_json::to_value(&r).unwrap();
    assert_eq!(v["analysis_stopped"], "memory-limit");
}

#[test]
fn a_grounding_blowup_stops_on_cancel() {
    let cancel = Arc::new(AtomicBool::new(false));
    let c2 = cancel.clone();
    let stopper = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        c2.store(true, Ordering::Relaxed);
    });
    let limits = Limits {
        cancel: Some(cancel),
        // Only so that the test cannot hang or exhaust the machine.
        timeout: Some(generous()),
        max_memory_bytes: Some(8 << 30),
    };
    let t = Instant::now();
    let (r, _dir) = run(&blowup_sized(5, 24), &Planner::Builtin, &limits);
    stopper.join().unwrap();
    assert_eq!(r.outcome, Outcome::Cancelled);
    assert!(t.elapsed() < generous());
    assert!(r.analysis.is_none());
    assert_eq!(r.analysis_stopped, Some(Status::Cancelled));
    assert_eq!(status_word(&r), "cancelled");
}

#[test]
fn a_grounding_blowup_stops_at_the_time_limit() {
    let limits = Limits {
        timeout: Some(Duration::from_secs(1)),
        max_memory_bytes: Some(8 << 30),
        ..Limits::default()
    };
    let (r, _dir) = run(&blowup_sized(5, 24), &Planner::Builtin, &limits);
    assert!(
        matches!(&r.outcome, Outcome::TimeLimit(m) if m.contains("time limit")),
        "{:?}",
        r.outcome
    );
    assert_eq!(r.analysis_stopped, Some(Status::TimeLimit));
    assert_eq!(status_word(&r), "timeout");
}

#[test]
fn fast_downward_solves_gripper_and_its_plan_is_validated() {
    let planner = Planner::FastDownward(util::fast_downward());
    let (r, dir) = run(
        &gripper(),
        &planner,
        &Limits::standard(Duration::from_secs(120)),
    );
    assert_eq!(
        r.outcome.status(),
        Status::Solved,
        "{:?}\n{}",
        r.outcome,
        r.log
    );
    assert_eq!(r.planner, "fast-downward");
    assert!(dir.path().join("fd/domain.pddl").is_file());
    assert!(dir.path().join("fd/problem.pddl").is_file());
    let a = r.analysis.as_ref().expect("an analysis");
    assert_eq!(a.verdict, Verdict::Valid, "{}", a.verdict_text);
    assert!(a.reachable_ground_actions > 0);
    let plan = r.outcome.plan().unwrap();
    assert!(pddl_forge::plan::validate(&gripper(), plan).valid);
}

#[test]
fn a_fast_downward_plan_that_does_not_solve_the_task_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    // A fake driver (run by python3, as `.py` drivers are): writes a bogus plan and reports success.
    let driver = dir.path().join("fake-downward.py");
    std::fs::write(
        &driver,
        "open('sas_plan', 'w').write('(pick ball1 roomb left)\\n; cost = 1 (unit cost)\\n')\n",
    )
    .unwrap();
    let (r, _work) = run(
        &gripper(),
        &Planner::FastDownward(driver),
        &Limits::standard(generous()),
    );
    assert!(
        matches!(&r.outcome, Outcome::Error(m) if m.contains("Fast Downward returned a plan that does not solve the task")),
        "{:?}",
        r.outcome
    );
    assert_eq!(r.outcome.status(), Status::Error);
    assert_eq!(status_word(&r), "error");
    // The analysis still runs on our own grounding, without the invalid plan.
    let a = r.analysis.as_ref().expect("an analysis");
    assert_eq!(a.verdict, Verdict::RelaxedReachable, "{}", a.verdict_text);
}

#[test]
fn status_words_round_trip_and_unknown_words_are_errors() {
    let all = [
        (Status::Solved, "solved"),
        (Status::Unsolvable, "unsolvable"),
        (Status::TimeLimit, "timeout"),
        (Status::MemoryLimit, "memory-limit"),
        (Status::Cancelled, "cancelled"),
        (Status::Unsupported, "unsupported"),
        (Status::Error, "error"),
    ];
    for (s, w) in all {
        assert_eq!(s.as_str(), w);
        assert_eq!(s.to_string(), w);
        assert_eq!(serde_json::to_value(s).unwrap(), w);
        assert_eq!(serde_json::from_value::<Status>(w.into()).unwrap(), s);
    }
    #[derive(serde::Deserialize)]
    struct Saved {
        status: Status,
        n: u32,
    }
    let old: Saved = serde_json::from_str(r#"{"status": "timeout", "n": 1}"#).unwrap();
    assert_eq!((old.status, old.n), (Status::TimeLimit, 1));
    let newer: Saved = serde_json::from_str(r#"{"status": "out-of-coffee", "n": 2}"#).unwrap();
    assert_eq!((newer.status, newer.n), (Status::Error, 2));
}

fn wide(finish_pre: &str) -> Model {
    let vars: Vec<String> = (0..6).map(|i| format!("?p{i}")).collect();
    let domain = format!(
        "(define (domain wide) (:requirements :strips :typing :derived-predicates :existential-preconditions) (:types thing)
  (:predicates (ready) (linked {} - thing) (done))
  (:derived (linked {} - thing) (ready))
  (:action finish :parameters () :precondition {finish_pre} :effect (done)))",
        vars.join(" "),
        vars.join(" ")
    );
    let objects: Vec<String> = (1..=40).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem wide-p) (:domain wide) (:objects {} - thing) (:init (ready)) (:goal (done)))",
        objects.join(" ")
    );
    import(
        &Source::new("wide-domain.pddl".to_string(), domain),
        Some(&Source::new("wide-problem.pddl".to_string(), problem)),
    )
    .unwrap()
    .model
}

/// A derived predicate over six parameters of 40 objects: the analysis's own grounding (its rule as
/// a relaxed action) is refused by the memory estimate, which names the rule, never its hidden
/// action; an `exists` over six such variables is refused before normalisation expands it; a
/// cancel stops the analysis of a model beyond STRIPS.
#[test]
fn limits_stop_the_analysis_beyond_strips_in_the_users_terms() {
    let m = wide("(linked o1 o1 o1 o1 o1 o1)");
    let (r, _dir) = run(&m, &Planner::Builtin, &Limits::standard(generous()));
    assert!(r.analysis.is_none());
    assert_eq!(r.analysis_stopped, Some(Status::MemoryLimit));
    assert!(
        r.analysis_stop_message
            .contains("the rule of derived predicate 'linked'"),
        "{}",
        r.analysis_stop_message
    );
    assert!(!r.analysis_stop_message.contains("__rule"));
    // 40^6 bindings of an `exists`: refused at once, naming the action, by the search and the
    // analysis alike (no derived predicate needed: the rule is unused here).
    let started = Instant::now();
    let mut m = wide("(exists (?p0 ?p1 ?p2 ?p3 ?p4 ?p5 - thing) (linked ?p0 ?p1 ?p2 ?p3 ?p4 ?p5))");
    m.derived.clear();
    let (r, _dir) = run(&m, &Planner::Builtin, &Limits::standard(generous()));
    assert!(started.elapsed() < Duration::from_secs(10));
    match &r.outcome {
        Outcome::Unsupported(why) => assert!(
            why.contains("action 'finish'") && why.contains("fast-downward"),
            "{why}"
        ),
        o => panic!("expected unsupported, got {o:?}"),
    }
    let a = r.analysis.unwrap();
    assert_eq!(a.verdict, Verdict::InvalidModel);
    assert!(
        a.verdict_text.contains("action 'finish'"),
        "{}",
        a.verdict_text
    );
    // A cancel before the start: no analysis either, said as a cancel.
    let dir = util::benchmarks_adl_dir().join("briefcaseworld");
    let src = |f: &str| Source::new(f.to_string(), util::read(&dir.join(f)));
    let m = import(&src("domain.pddl"), Some(&src("p01.pddl")))
        .unwrap()
        .model;
    let cancel = Arc::new(AtomicBool::new(true));
    let limits = Limits {
        cancel: Some(cancel),
        ..Limits::standard(generous())
    };
    let (r, _dir) = run(&m, &Planner::Builtin, &limits);
    assert!(r.analysis.is_none());
    assert_eq!(r.analysis_stopped, Some(Status::Cancelled));
}
