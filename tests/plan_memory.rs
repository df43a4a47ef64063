//! The memory bound holds in every phase and every front end: one action with eight `forall`
//! effects over pairs of 1,300 objects (13.5 million ground adds, each effect under the expansion
//! bound) is stopped by the bound in the planner, in step 4 and in the plan's validation, with the
//! process's resident memory kept near the bound; the limit is named, never a verdict. Alone in
//! its test binary, one test: it watches the whole process's resident memory.
#![allow(clippy::unwrap_used)]

use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{parse_plan, solve, step4, validate_limited, Limits, Planner, Status};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

const MIB: usize = 1 << 20;
/// The bound of these runs, and how far above it the resident memory may be seen (one hash table
/// grown at once, the allocator's slack).
const BOUND: usize = 384 * MIB;
const SLACK: usize = 256 * MIB;

fn resident() -> usize {
    let text = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: usize = text.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// Runs `f` while a thread samples the resident memory every 2 ms: (its result, the peak growth).
fn peak_growth<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = resident();
    let done = Arc::new(AtomicBool::new(false));
    let peak = Arc::new(AtomicUsize::new(base));
    let (d, p) = (done.clone(), peak.clone());
    let watcher = std::thread::spawn(move || {
        while !d.load(Ordering::Relaxed) {
            p.fetch_max(resident(), Ordering::Relaxed);
            std::thread::sleep(Duration::from_millis(2));
        }
    });
    let r = f();
    done.store(true, Ordering::Relaxed);
    watcher.join().unwrap();
    (r, peak.load(Ordering::Relaxed).saturating_sub(base))
}

fn wide_effects(n: usize) -> pddl_forge::model::Model {
    let preds: Vec<String> = (1..=8).map(|k| format!("(r{k} ?x ?y - thing)")).collect();
    let effs: Vec<String> = (1..=8)
        .map(|k| format!("(forall (?x ?y - thing) (r{k} ?x ?y))"))
        .collect();
    let domain = format!(
        "(define (domain wide) (:requirements :adl :typing) (:types thing)
          (:predicates (ready) {})
          (:action blow :parameters () :precondition (ready) :effect (and {})))",
        preds.join(" "),
        effs.join(" ")
    );
    let objects: Vec<String> = (1..=n).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem w) (:domain wide) (:objects {} - thing) (:init (ready)) (:goal (r8 o1 o{n})))",
        objects.join(" ")
    );
    import(
        &Source::new("d.pddl", domain),
        Some(&Source::new("p.pddl", problem)),
    )
    .unwrap()
    .model
}

#[test]
fn eight_forall_effects_over_1300_objects_stay_within_the_bound_everywhere() {
    let m = wide_effects(1300);
    let limits = Limits {
        max_memory_bytes: Some(BOUND),
        timeout: Some(Duration::from_secs(900)),
        ..Limits::default()
    };
    let within = |what: &str, grown: usize| {
        assert!(
            grown < BOUND + SLACK,
            "{what}: the resident memory grew by {} MiB against a bound of {} MiB",
            grown / MIB,
            BOUND / MIB
        );
    };

    let (r, grown) = peak_growth(|| solve(&m, &limits));
    assert_eq!(r.outcome.status(), Status::MemoryLimit, "{:?}", r.outcome);
    assert!(
        r.outcome.message().contains("memory limit"),
        "{:?}",
        r.outcome
    );
    within("plan", grown);

    let dir = tempfile::tempdir().unwrap();
    let (r, grown) = peak_growth(|| step4(&m, &Planner::Builtin, &limits, dir.path()));
    assert_eq!(r.outcome.status(), Status::MemoryLimit, "{:?}", r.outcome);
    assert_eq!(r.analysis_stopped, Some(Status::MemoryLimit));
    within("step 4", grown);

    // The one-step plan `(blow)`: its single step adds every atom.
    let plan = parse_plan("(blow)").unwrap();
    let (v, grown) = peak_growth(|| validate_limited(&m, &plan, &limits));
    assert_eq!(v.stopped, Some(Status::MemoryLimit), "{}", v.summary());
    assert!(!v.valid);
    assert!(
        v.failure.is_none() && v.unsatisfied_goals.is_empty(),
        "no verdict"
    );
    assert!(v.summary().contains("memory limit"), "{}", v.summary());
    within("validate", grown);
}
