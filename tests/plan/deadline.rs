//! The time limit and the cancel flag hold on inputs generated to be slow: one action with a
//! thousand ground preconditions, a `forall` precondition or goal over thousands of objects, a
//! `forall` effect over a million pairs. `plan` and `analyze` end within their `--timeout` plus a
//! margin (the code before took minutes on these, also in a release build), and a cancelled step 4
//! ends soon after the flag is set. Not timed tests of speed: the margins are generous.
#![allow(clippy::unwrap_used)]

use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{step4, Limits, Planner, Status};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn objects(n: usize) -> String {
    (1..=n)
        .map(|i| format!("o{i}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn init_p(n: usize) -> String {
    (2..=n)
        .map(|i| format!("(p o{i})"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `finish` needs `(p o1) ... (p on)`, written out (`forall` false) or as one `forall`.
fn wide_precondition(n: usize, forall: bool) -> (String, String) {
    let pre = if forall {
        "(forall (?x - thing) (p ?x))".to_string()
    } else {
        let l: Vec<String> = (1..=n).map(|i| format!("(p o{i})")).collect();
        format!("(and {})", l.join(" "))
    };
    let domain = format!(
        "(define (domain wide) (:requirements :adl :typing) (:types thing)
          (:predicates (p ?x - thing) (done))
          (:action fix :parameters (?x - thing) :precondition (and) :effect (p ?x))
          (:action finish :parameters () :precondition {pre} :effect (done)))"
    );
    let problem = format!(
        "(define (problem w) (:domain wide) (:objects {} - thing) (:init {}) (:goal (done)))",
        objects(n),
        init_p(n)
    );
    (domain, problem)
}

/// The goal `(forall (?x - thing) (p ?x))` over `n` objects.
fn wide_goal(n: usize) -> (String, String) {
    let domain = "(define (domain wide) (:requirements :adl :typing) (:types thing)
          (:predicates (p ?x - thing))
          (:action fix :parameters (?x - thing) :precondition (and) :effect (p ?x)))"
        .to_string();
    let problem = format!(
        "(define (problem w) (:domain wide) (:objects {} - thing) (:init {})
           (:goal (forall (?x - thing) (p ?x))))",
        objects(n),
        init_p(n)
    );
    (domain, problem)
}

/// `blow` adds `(rK ?x ?y)` for every pair of `n` objects, K = 1..=eight.
fn wide_effects(n: usize, eight: usize) -> (String, String) {
    let preds: Vec<String> = (1..=eight)
        .map(|k| format!("(r{k} ?x ?y - thing)"))
        .collect();
    let effs: Vec<String> = (1..=eight)
        .map(|k| format!("(forall (?x ?y - thing) (r{k} ?x ?y))"))
        .collect();
    let domain = format!(
        "(define (domain wide) (:requirements :adl :typing) (:types thing)
          (:predicates (ready) {})
          (:action blow :parameters () :precondition (ready) :effect (and {})))",
        preds.join(" "),
        effs.join(" ")
    );
    let problem = format!(
        "(define (problem w) (:domain wide) (:objects {} - thing) (:init (ready)) (:goal (r{eight} o1 o{n})))",
        objects(n)
    );
    (domain, problem)
}

/// Runs `pddl-forge CMD domain problem --timeout T --format json`: (seconds, exit code, JSON).
fn timed(
    cmd: &str,
    task: &(String, String),
    timeout: f64,
) -> (f64, Option<i32>, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (dir.path().join("d.pddl"), dir.path().join("p.pddl"));
    std::fs::write(&d, &task.0).unwrap();
    std::fs::write(&p, &task.1).unwrap();
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .arg(cmd)
        .arg(&d)
        .arg(&p)
        .args(["--timeout", &timeout.to_string(), "--format", "json"])
        .output()
        .unwrap();
    let secs = started.elapsed().as_secs_f64();
    let j = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{cmd}: not JSON ({e}): {} {}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    });
    (secs, o.status.code(), j)
}

/// The margin over the time limit: generous, for a shared machine and a debug build (the old code
/// took more than 30 s on each of these, in a release build).
const MARGIN: f64 = 8.0;

fn ends_in_time(name: &str, task: &(String, String)) {
    for cmd in ["plan", "analyze"] {
        let (secs, code, j) = timed(cmd, task, 1.0);
        assert!(
            secs < 1.0 + MARGIN,
            "{name}: {cmd} --timeout 1 took {secs:.1} s: {j}"
        );
        let status = if cmd == "plan" {
            &j["status"]
        } else {
            &j["planner"]["status"]
        };
        // Solved within the limit, or stopped by it; never an error.
        assert!(
            status == "solved" || status == "timeout",
            "{name}: {cmd}: {j}"
        );
        assert_ne!(code, Some(2), "{name}: {cmd}: {j}");
    }
}

#[test]
fn a_thousand_ground_preconditions_end_within_the_timeout() {
    ends_in_time("pre-1000", &wide_precondition(1000, false));
}

#[test]
fn a_forall_precondition_over_a_thousand_objects_ends_within_the_timeout() {
    ends_in_time("forall-pre-1000", &wide_precondition(1000, true));
}

#[test]
fn a_forall_goal_over_two_thousand_objects_ends_within_the_timeout() {
    ends_in_time("forall-goal-2000", &wide_goal(2000));
}

#[test]
fn a_forall_effect_over_a_million_pairs_ends_within_the_timeout() {
    ends_in_time("effects-1000x2", &wide_effects(1000, 2));
}

fn model(task: &(String, String)) -> pddl_forge::model::Model {
    import(
        &Source::new("d.pddl", task.0.clone()),
        Some(&Source::new("p.pddl", task.1.clone())),
    )
    .unwrap()
    .model
}

/// Step 4 in a thread, cancelled after `after`: how long it ran on after the flag was set, and
/// its report's status.
fn cancelled(task: &(String, String), after: Duration) -> (Duration, Status, Option<Status>) {
    let m = model(task);
    let flag = Arc::new(AtomicBool::new(false));
    let limits = Limits {
        cancel: Some(flag.clone()),
        ..Limits::standard(Duration::from_secs(600))
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().to_path_buf();
    let (tx, rx) = std::sync::mpsc::channel();
    let job = std::thread::spawn(move || {
        let r = step4(&m, &Planner::Builtin, &limits, &path);
        let _ = tx.send(());
        r
    });
    std::thread::sleep(after);
    assert!(
        rx.try_recv().is_err(),
        "the job ended before it was cancelled: the input is too small to show anything"
    );
    flag.store(true, Ordering::Relaxed);
    let set = Instant::now();
    rx.recv_timeout(Duration::from_secs(30))
        .expect("the cancelled job ended");
    let ran_on = set.elapsed();
    let r = job.join().unwrap();
    (ran_on, r.outcome.status(), r.analysis_stopped)
}

#[test]
fn a_cancelled_step_4_ends_within_a_second() {
    // Each of these runs for minutes without a cancel (debug build); the flag stops it in any
    // phase: normalising the effects, grounding, the search.
    for (name, task) in [
        ("effects-1300x8", wide_effects(1300, 8)),
        ("forall-pre-3000", wide_precondition(3000, true)),
    ] {
        let (ran_on, status, analysis) = cancelled(&task, Duration::from_millis(700));
        assert!(
            ran_on < Duration::from_secs(1),
            "{name}: ran {ran_on:?} after the cancel"
        );
        assert_eq!(status, Status::Cancelled, "{name}");
        assert_eq!(analysis, Some(Status::Cancelled), "{name}");
    }
}

#[test]
fn validating_a_goal_that_quantifies_over_1e8_bindings_ends_within_the_timeout() {
    // `p` of five arguments is never true: the goal's existential tries all 40^5 bindings.
    let domain = "(define (domain q) (:requirements :adl :typing) (:types thing)
          (:predicates (p ?a ?b ?c ?d ?e - thing) (ready))
          (:action go :parameters () :precondition (and) :effect (ready)))"
        .to_string();
    let problem = format!(
        "(define (problem q) (:domain q) (:objects {} - thing) (:init)
           (:goal (and (ready) (exists (?a ?b ?c ?d ?e - thing) (p ?a ?b ?c ?d ?e)))))",
        objects(40)
    );
    let m = model(&(domain, problem));
    let plan = pddl_forge::plan::parse_plan("(go)").unwrap();
    let started = Instant::now();
    let v =
        pddl_forge::plan::validate_limited(&m, &plan, &Limits::standard(Duration::from_secs(1)));
    let secs = started.elapsed().as_secs_f64();
    assert!(secs < 1.0 + MARGIN, "took {secs:.1} s: {}", v.summary());
    assert_eq!(v.stopped, Some(Status::TimeLimit), "{}", v.summary());
    assert!(
        !v.valid && v.unsatisfied_goals.is_empty(),
        "no verdict: {}",
        v.summary()
    );
}
