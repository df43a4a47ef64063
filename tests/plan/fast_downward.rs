//! The Fast Downward backend against the real planner: solved, unsolvable (translator and search),
//! timeout and cancel kill the process group, the translator's unreachable action schemas.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::plan::fast_downward::{self, exit_message};
use pddl_forge::plan::{Limits, Outcome};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/tests/fixtures/plan/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn limits() -> Limits {
    Limits::with_timeout(Duration::from_secs(120))
}

#[test]
fn solves_a_benchmark_and_reports_statistics() {
    let fd = util::fast_downward();
    let r = fast_downward::run(
        &fd,
        &util::bench("gripper/domain.pddl"),
        &util::bench("gripper/p01.pddl"),
        &limits(),
    );
    let Outcome::Solved(plan) = &r.outcome else {
        panic!("{:?}\n{}", r.outcome, r.log)
    };
    assert!(plan.steps.len() >= 11, "{plan}");
    assert!(plan
        .steps
        .iter()
        .all(|s| ["move", "pick", "drop"].contains(&s.action.as_str())));
    assert!(r.expanded > 0 && r.generated > 0, "{}", r.log);
    assert_eq!(r.planner, "fast-downward");
    assert_eq!(serde_json::to_value(&r).unwrap()["status"], "solved");
}

#[test]
fn unsolvable_tasks_are_reported_with_the_exit_code() {
    let fd = util::fast_downward();
    let d = fixture("broken-domain.pddl");
    let r = fast_downward::run(&fd, &d, &fixture("broken-unsolvable.pddl"), &limits());
    match &r.outcome {
        Outcome::Unsolvable(m) => assert!(m.contains("exit code 1"), "{m}"),
        o => panic!("{o:?}\n{}", r.log),
    }
    let r = fast_downward::run(
        &fd,
        &d,
        &fixture("broken-unsolvable-search.pddl"),
        &limits(),
    );
    match &r.outcome {
        Outcome::Unsolvable(m) => assert!(m.contains("exit code 1"), "{m}"),
        o => panic!("{o:?}\n{}", r.log),
    }
}

#[test]
fn translator_reports_the_unreachable_action_schema() {
    let fd = util::fast_downward();
    let t = fast_downward::unreachable_actions(
        &fd,
        &fixture("broken-domain.pddl"),
        &fixture("broken-problem.pddl"),
        &limits(),
    )
    .unwrap();
    assert_eq!(t.actions, vec!["move", "pick", "drop", "polish"]);
    assert_eq!(t.unreachable, vec!["polish"]);
    assert_eq!(t.reachable, vec!["move", "pick", "drop"]);
    assert!(t.operators > 0 && !t.goal_unreachable);
}

#[test]
fn invalid_pddl_and_missing_driver_are_errors() {
    let fd = util::fast_downward();
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.pddl");
    std::fs::write(&bad, "(define (domain x) (:action").unwrap();
    let r = fast_downward::run(&fd, &bad, &fixture("broken-problem.pddl"), &limits());
    assert!(
        matches!(&r.outcome, Outcome::Error(m) if m.contains("exit code")),
        "{:?}",
        r.outcome
    );
    let r = fast_downward::run(&dir.path().join("none.py"), &bad, &bad, &limits());
    assert!(
        matches!(&r.outcome, Outcome::Error(m) if m.contains("driver")),
        "{:?}",
        r.outcome
    );
    assert!(exit_message(23).contains("out of time"));
}

#[test]
fn timeout_and_cancel_kill_the_planner() {
    let fd = util::fast_downward();
    let domain = util::bench("visitall/domain.pddl");
    let problem = util::bench("visitall/p06.pddl");
    let t = Instant::now();
    let r = fast_downward::run(
        &fd,
        &domain,
        &problem,
        &Limits::with_timeout(Duration::from_millis(700)),
    );
    assert!(
        matches!(&r.outcome, Outcome::TimeLimit(m) if m.contains("time")),
        "{:?}",
        r.outcome
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());

    let cancel = Arc::new(AtomicBool::new(false));
    let c2 = cancel.clone();
    let stopper = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(500));
        c2.store(true, Ordering::Relaxed);
    });
    let t = Instant::now();
    let lim = Limits {
        cancel: Some(cancel),
        ..Limits::default()
    };
    let r = fast_downward::run(&fd, &domain, &problem, &lim);
    stopper.join().unwrap();
    assert_eq!(r.outcome, Outcome::Cancelled);
    assert!(t.elapsed() < Duration::from_secs(5));
}

/// A driver that writes `plan` as its `sas_plan` and exits 0 (as Fast Downward does on success).
fn forged_driver(dir: &std::path::Path, plan: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let driver = dir.join("forged-fast-downward");
    std::fs::write(
        &driver,
        format!("#!/bin/sh\ncat > sas_plan <<'PLAN'\n{plan}PLAN\necho 'Plan cost: 1'\n"),
    )
    .unwrap();
    std::fs::set_permissions(&driver, std::fs::Permissions::from_mode(0o755)).unwrap();
    driver
}

#[test]
fn step_4_rejects_a_plan_file_whose_cost_line_lies() {
    use pddl_forge::pddl::{import, Source};
    use pddl_forge::plan::{plan_cost, plan_text, solve, step4, PlanCost, Planner};
    let src = |f: &str| Source::new(f, util::read(&util::bench(f)));
    let m = import(
        &src("elevators/domain.pddl"),
        Some(&src("elevators/p01.pddl")),
    )
    .unwrap()
    .model;
    // A valid plan (the built-in planner's), then its true and a false cost line.
    let plan = match solve(&m, &limits()).outcome {
        Outcome::Solved(p) => p,
        o => panic!("{o:?}"),
    };
    let cost = plan_cost(&m, &plan).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |text: String| {
        let work = tempfile::tempdir().unwrap();
        let driver = forged_driver(dir.path(), &text);
        step4(&m, &Planner::FastDownward(driver), &limits(), work.path())
    };
    let honest = run(plan_text(&plan.steps, cost));
    assert!(
        matches!(honest.outcome, Outcome::Solved(_)),
        "{:?}",
        honest.outcome
    );
    let lie = PlanCost {
        value: cost.value + 5,
        ..cost
    };
    let lying = run(plan_text(&plan.steps, lie));
    match &lying.outcome {
        Outcome::Error(e) => {
            assert!(
                e.contains(&format!("states cost {}", lie.value))
                    && e.contains(&format!("costs {cost} on the model")),
                "{e}"
            );
            assert!(e.contains("does not count as solved"), "{e}");
        }
        o => panic!("a lying cost line must not count as solved: {o:?}"),
    }
}

#[test]
fn plan_on_the_command_line_rejects_a_lying_cost_line_too() {
    use pddl_forge::pddl::{import, Source};
    use pddl_forge::plan::{plan_cost, plan_text, solve, PlanCost};
    let (d, p) = (
        util::bench("elevators/domain.pddl"),
        util::bench("elevators/p01.pddl"),
    );
    let src = |f: &std::path::Path| Source::new(f.display().to_string(), util::read(f));
    let m = import(&src(&d), Some(&src(&p))).unwrap().model;
    let plan = match solve(&m, &limits()).outcome {
        Outcome::Solved(p) => p,
        o => panic!("{o:?}"),
    };
    let cost = plan_cost(&m, &plan).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |c: PlanCost| {
        let driver = forged_driver(dir.path(), &plan_text(&plan.steps, c));
        std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args(["plan", "--planner", "fast-downward"])
            .arg(&d)
            .arg(&p)
            .env("FAST_DOWNWARD", &driver)
            .output()
            .unwrap()
    };
    let honest = run(cost);
    assert_eq!(honest.status.code(), Some(0), "{honest:?}");
    assert!(String::from_utf8_lossy(&honest.stdout).contains(&format!("; cost = {cost}")));
    let lying = run(PlanCost {
        value: cost.value + 5,
        ..cost
    });
    let stderr = String::from_utf8_lossy(&lying.stderr);
    assert_eq!(lying.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("states cost {}", cost.value + 5))
            && stderr.contains("does not count as solved"),
        "{stderr}"
    );
    assert!(lying.stdout.is_empty(), "no plan is printed as solved");
}
