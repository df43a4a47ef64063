//! The built-in planner and the analysis on the real benchmarks (imported from PDDL): every plan it
//! returns passes the validator, Fast Downward's plans validate on the imported model too, and the
//! analysis agrees with Fast Downward's translator on which action schemas are unreachable.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{analyze, fast_downward, solve, validate, Limits, Outcome, Verdict};
use std::time::Duration;

fn load(domain: &str, problem: &str) -> Option<Model> {
    let d = util::bench(&format!("{domain}/domain.pddl"));
    let p = util::bench(&format!("{domain}/{problem}"));
    let ds = Source::new(d.display().to_string(), util::read(&d));
    let ps = Source::new(p.display().to_string(), util::read(&p));
    import(&ds, Some(&ps)).ok().map(|i| i.model)
}

#[test]
fn every_builtin_plan_on_the_benchmarks_validates() {
    let mut solved = Vec::new();
    let mut others = Vec::new();
    let mut dirs: Vec<String> = std::fs::read_dir(util::benchmarks_dir())
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("domain.pddl").exists())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    for dir in &dirs {
        for problem in ["p01.pddl", "p02.pddl"] {
            if !util::benchmarks_dir().join(dir).join(problem).exists() {
                continue;
            }
            let Some(m) = load(dir, problem) else {
                others.push(format!("{dir}/{problem}: not importable"));
                continue;
            };
            let r = solve(&m, &Limits::with_timeout(Duration::from_millis(400)));
            match &r.outcome {
                Outcome::Solved(plan) => {
                    let v = validate(&m, plan);
                    assert!(v.valid, "{dir}/{problem}: {}\n{plan}", v.summary());
                    solved.push(format!("{dir}/{problem} ({} steps)", plan.steps.len()));
                }
                Outcome::Unsolvable(why) => {
                    panic!("{dir}/{problem} is solvable, built-in says: {why}")
                }
                o => others.push(format!("{dir}/{problem}: {} {}", o.status(), o.message())),
            }
        }
    }
    eprintln!(
        "solved {}: {solved:?}\nnot solved: {others:#?}",
        solved.len()
    );
    for must in [
        "gripper/p01.pddl",
        "logistics/p01.pddl",
        "blocks-typed/p01.pddl",
        "tyreworld/p01.pddl",
        "miconic/p01.pddl",
    ] {
        if solved.iter().any(|s| s.starts_with(must)) {
            continue;
        }
        // A loaded machine may miss the short sweep limit; these must still be solved, with time.
        let (dir, problem) = must.split_once('/').unwrap();
        let m = load(dir, problem).unwrap();
        let r = solve(&m, &Limits::with_timeout(Duration::from_secs(60)));
        let plan = r
            .outcome
            .plan()
            .unwrap_or_else(|| panic!("{must} not solved: {:?}", r.outcome));
        assert!(validate(&m, plan).valid, "{must}");
    }
    assert!(solved.len() >= 20, "{solved:?}");
}

/// The landmark machinery, pinned by search effort (expansions are deterministic; time is not):
/// barman/p05 needs the rule that mutually interfering landmarks get no reasonable ordering (an
/// arbitrary order there: no plan after 700,000 expansions), blocks-typed/p05 the reasonable
/// orderings and no greedy-necessary "needed again" (21,549 expansions with it, 5,162 without).
#[test]
fn landmark_orderings_keep_search_effort_small() {
    for (dir, problem, bound) in [
        ("barman", "p05.pddl", 20_000),
        ("blocks-typed", "p05.pddl", 12_000),
    ] {
        let m = load(dir, problem).unwrap();
        let r = solve(&m, &Limits::with_timeout(Duration::from_secs(300)));
        let plan = r
            .outcome
            .plan()
            .unwrap_or_else(|| panic!("{dir}/{problem} not solved: {:?}", r.outcome));
        assert!(validate(&m, plan).valid, "{dir}/{problem}");
        assert!(
            r.expanded < bound,
            "{dir}/{problem}: {} expansions (bound {bound})",
            r.expanded
        );
    }
}

/// Problems plain GBFS with FF missed, which the LAMA-style search (lazy evaluation, landmark count)
/// solves quickly; the limit is only a safety net for a loaded machine, not a speed check.
#[test]
fn lama_style_search_solves_former_misses() {
    for (dir, problem) in [
        ("barman", "p02.pddl"),
        ("childsnack", "p02.pddl"),
        ("childsnack", "p03.pddl"),
        ("depots", "p02.pddl"),
        ("driverlog", "p02.pddl"),
        ("termes", "p01.pddl"),
    ] {
        let m = load(dir, problem).unwrap();
        let r = solve(&m, &Limits::with_timeout(Duration::from_secs(300)));
        let plan = r
            .outcome
            .plan()
            .unwrap_or_else(|| panic!("{dir}/{problem} not solved: {:?}", r.outcome));
        let v = validate(&m, plan);
        assert!(v.valid, "{dir}/{problem}: {}\n{plan}", v.summary());
        assert!(
            r.expanded > 0 && r.generated >= r.expanded - 1,
            "{dir}/{problem}"
        );
    }
}

#[test]
fn fast_downward_plans_validate_and_agree_with_the_builtin_planner() {
    let fd = util::fast_downward();
    for (dir, p) in [
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("blocks-typed", "p02.pddl"),
        ("satellite", "p01.pddl"),
    ] {
        let m = load(dir, p).unwrap();
        let r = fast_downward::run(
            &fd,
            &util::bench(&format!("{dir}/domain.pddl")),
            &util::bench(&format!("{dir}/{p}")),
            &Limits::with_timeout(Duration::from_secs(120)),
        );
        let Outcome::Solved(fd_plan) = &r.outcome else {
            panic!("{dir}: {:?}\n{}", r.outcome, r.log)
        };
        let v = validate(&m, fd_plan);
        assert!(
            v.valid,
            "{dir}/{p}: FD plan fails on the imported model: {}",
            v.summary()
        );
        let ours = solve(&m, &Limits::with_timeout(Duration::from_secs(10)));
        let Outcome::Solved(plan) = &ours.outcome else {
            panic!("{dir}: {:?}", ours.outcome)
        };
        assert!(validate(&m, plan).valid);
        let a = analyze(&m, Some(fd_plan));
        assert!(
            matches!(a.verdict, Verdict::Valid | Verdict::UnusedActions),
            "{dir}: {:?}",
            a.verdict
        );
    }
}

#[test]
fn unreachable_schemas_agree_with_the_translator() {
    let fd = util::fast_downward();
    for (dir, p) in [
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("satellite", "p02.pddl"),
        ("depots", "p01.pddl"),
        ("rovers", "p01.pddl"),
    ] {
        let m = load(dir, p).unwrap();
        let a = analyze(&m, None);
        let ours: Vec<String> = a
            .unreachable_actions
            .iter()
            .map(|u| u.action.to_lowercase())
            .collect();
        let t = fast_downward::unreachable_actions(
            &fd,
            &util::bench(&format!("{dir}/domain.pddl")),
            &util::bench(&format!("{dir}/{p}")),
            &Limits::with_timeout(Duration::from_secs(120)),
        )
        .unwrap();
        assert_eq!(ours, t.unreachable, "{dir}/{p}");
        assert_eq!(
            a.verdict,
            Verdict::RelaxedReachable,
            "{dir}: {:#?}",
            a.diagnostics
        );
    }
}

#[test]
fn analysis_of_paper_scenarios_grounds_actions() {
    // Speed is measured by `cargo bench --bench core` (reachability group), not here.
    for (dir, p) in [
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("tyreworld", "p01.pddl"),
    ] {
        let m = load(dir, p).unwrap();
        let a = analyze(&m, None);
        assert!(a.reachable_ground_actions > 0, "{dir}");
    }
}

#[test]
fn broken_fixture_unreachable_action_agrees_with_the_translator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/plan");
    let (d, p) = (
        dir.join("broken-domain.pddl"),
        dir.join("broken-problem.pddl"),
    );
    let m = import(
        &Source::new("broken-domain.pddl", util::read(&d)),
        Some(&Source::new("broken-problem.pddl", util::read(&p))),
    )
    .unwrap()
    .model;
    let a = analyze(&m, None);
    let ours: Vec<&str> = a
        .unreachable_actions
        .iter()
        .map(|u| u.action.as_str())
        .collect();
    assert_eq!(ours, vec!["polish"]);
    assert_eq!(a.unreachable_actions[0].reasons[0].kind, "never-produced");
    assert_eq!(
        a.unreachable_actions[0].reasons[0].predicate.as_deref(),
        Some("shiny")
    );
    let t = fast_downward::unreachable_actions(&util::fast_downward(), &d, &p, &Limits::default())
        .unwrap();
    assert_eq!(t.unreachable, vec!["polish"]);
}
