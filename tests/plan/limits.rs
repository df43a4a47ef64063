//! The memory bound of the built-in planner and the analysis: an action schema whose ground
//! instances provably cannot fit is refused by name as soon as the grounding reaches it; static
//! preconditions and relaxed reachability keep what fits; no benchmark is refused by the bound.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{solve, step4, validate, Limits, Outcome, Planner, Status};
use std::time::Duration;

/// A `link` action of six parameters over `n` nodes; `(on ?a)` is static, and with `edges` also
/// `(edge ?a ?b) (edge ?b ?c) ... (edge ?e ?f)` over a chain of the nodes.
fn blowup(n: usize, edges: bool) -> Model {
    let pre = if edges {
        "(and (on ?a) (edge ?a ?b) (edge ?b ?c) (edge ?c ?d) (edge ?d ?e) (edge ?e ?f))"
    } else {
        "(on ?a)"
    };
    let domain = format!(
        "(define (domain blowup) (:requirements :strips :typing) (:types node)
          (:predicates (on ?a - node) (edge ?a ?b - node) (linked ?a ?b ?c ?d ?e ?f - node))
          (:action link :parameters (?a ?b ?c ?d ?e ?f - node) :precondition {pre}
            :effect (linked ?a ?b ?c ?d ?e ?f)))"
    );
    let nodes: Vec<String> = (1..=n).map(|i| format!("n{i}")).collect();
    let mut init: Vec<String> = nodes.iter().map(|o| format!("(on {o})")).collect();
    for w in nodes.windows(2) {
        init.push(format!("(edge {} {})", w[0], w[1]));
    }
    let problem = format!(
        "(define (problem p) (:domain blowup) (:objects {} - node) (:init {}) (:goal (linked n1 n2 n3 n4 n5 n6)))",
        nodes.join(" "),
        init.join(" ")
    );
    import(
        &Source::new("domain.pddl", domain),
        Some(&Source::new("problem.pddl", problem)),
    )
    .unwrap()
    .model
}

#[test]
fn an_action_too_large_to_ground_is_refused_by_name() {
    let m = blowup(40, false);
    let limits = Limits::standard(Duration::from_secs(600));
    let r = solve(&m, &limits);
    let Outcome::MemoryLimit(msg) = &r.outcome else {
        panic!("expected a memory limit, got {:?}", r.outcome)
    };
    assert!(msg.contains("action 'link'"), "{msg}");
    // Each of the 40 bindings of ?a (the static `on`) has the 40^5 combinations of the others.
    assert!(msg.contains("at least 1.0e8 ground instances"), "{msg}");
    assert!(msg.contains("about 4.1e9 in all"), "{msg}");
    assert!(msg.contains("2048 MiB"), "{msg}");
    assert_eq!(
        r.ground_actions, 0,
        "refused before its first instance is stored"
    );

    // Step 4 (planning and analysis on one grounding) stops the same way, and so does the analysis.
    let dir = tempfile::tempdir().unwrap();
    let s = step4(&m, &Planner::Builtin, &limits, dir.path());
    assert_eq!(s.outcome.status(), Status::MemoryLimit, "{:?}", s.outcome);
    assert!(s.outcome.message().contains("action 'link'"));
    assert!(s.analysis.is_none());
}

#[test]
fn static_preconditions_narrow_the_estimate() {
    // The same schema behind a chain of static edges has one instance per chain of six nodes.
    let m = blowup(40, true);
    let r = solve(&m, &Limits::standard(Duration::from_secs(600)));
    assert_eq!(r.outcome.status(), Status::Solved, "{:?}", r.outcome);
    assert_eq!(r.ground_actions, 35);
}

#[test]
fn without_a_memory_bound_nothing_is_refused() {
    // Unlimited: the estimate is not applied (the run stops at its time limit instead).
    let m = blowup(40, false);
    let r = solve(&m, &Limits::with_timeout(Duration::from_millis(50)));
    assert_eq!(r.outcome.status(), Status::TimeLimit, "{:?}", r.outcome);
}

/// The model of a benchmark problem, `set` "adl" or "strips".
fn benchmark(set: &str, domain: &str, problem: &str) -> Model {
    let root = if set == "adl" {
        util::benchmarks_adl_dir()
    } else {
        util::benchmarks_dir()
    };
    let d = root.join(domain).join("domain.pddl");
    let p = root.join(domain).join(problem);
    import(
        &Source::new(d.display().to_string(), util::read(&d)),
        Some(&Source::new(p.display().to_string(), util::read(&p))),
    )
    .unwrap()
    .model
}

#[test]
fn a_grounding_far_below_the_type_product_is_not_refused() {
    // caldera p03-p05: `smb_copy` has about 9e6 instances by its parameters' types after static
    // preconditions (several GiB), but its fluent preconditions (what the attacker knows) leave
    // about 12 800 ground actions in all, which relaxed reachability finds. Once refused by the
    // up-front estimate; now grounded, solved and valid.
    for p in ["p03.pddl", "p04.pddl", "p05.pddl"] {
        let m = benchmark("adl", "caldera-sat18", p);
        let r = solve(&m, &Limits::standard(Duration::from_secs(120)));
        let Outcome::Solved(plan) = &r.outcome else {
            panic!("caldera {p}: {:?}", r.outcome)
        };
        assert!(
            r.ground_actions > 10_000 && r.ground_actions < 20_000,
            "{p}: {}",
            r.ground_actions
        );
        let v = validate(&m, plan);
        assert!(v.valid, "caldera {p}: {:?}", v.failure);
    }
}

#[test]
fn no_benchmark_is_refused_by_the_estimate() {
    let mut checked = 0;
    for root in [util::benchmarks_dir(), util::benchmarks_adl_dir()] {
        let Ok(dirs) = std::fs::read_dir(&root) else {
            continue;
        };
        for dir in dirs.flatten() {
            let d = dir.path().join("domain.pddl");
            if !d.exists() {
                continue;
            }
            let ds = Source::new(d.display().to_string(), util::read(&d));
            for p in std::fs::read_dir(dir.path()).unwrap().flatten() {
                let name = p.file_name().to_string_lossy().into_owned();
                if name == "domain.pddl" || !name.ends_with(".pddl") {
                    continue;
                }
                // Beyond STRIPS, normalisation runs before the first limit check (and is slow in a
                // debug build on the large problems): the first problem of each set is checked.
                if root.ends_with("benchmarks-adl")
                    && !matches!(name.as_str(), "p01.pddl" | "p02.pddl")
                {
                    continue;
                }
                let ps = Source::new(name.clone(), util::read(&p.path()));
                let Ok(imp) = import(&ds, Some(&ps)) else {
                    continue;
                };
                // A short time limit: the grounding reaches its first bindings of most action
                // schemas (where a schema that cannot fit is refused) and then stops.
                let limits = Limits::standard(Duration::from_millis(50));
                let r = solve(&imp.model, &limits);
                // No benchmark is refused (caldera p03-p06 and nurikabe p06 once were, by an
                // up-front estimate that charged the whole type product and every lifted
                // conditional effect).
                assert_ne!(
                    r.outcome.status(),
                    Status::MemoryLimit,
                    "{}/{name}: {}",
                    dir.path().display(),
                    r.outcome.message()
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "only {checked} benchmark problems checked");
}
