//! Anytime improvement (`plan --improve`): after the first plan, cheaper ones, each validated on
//! the model and cheaper than the one before, until the time limit or a proof that none is
//! cheaper. A proof is checked against the real Fast Downward's optimal planner (seq-opt-lmcut),
//! and no plan may ever cost less than its optimum.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use pddl_forge::plan::{plan_cost, solve_improving, validate, ImprovementEnd, Limits, Outcome};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn model(set: &str, problem: &str) -> Model {
    let src = |f: &Path| Source::new(f.display().to_string(), util::read(f));
    let d = util::bench(&format!("{set}/domain.pddl"));
    let p = util::bench(&format!("{set}/{problem}.pddl"));
    import(&src(&d), Some(&src(&p))).unwrap().model
}

/// The optimal cost Fast Downward proves (`--alias seq-opt-lmcut`).
fn fd_optimum(set: &str, problem: &str) -> u64 {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new("python3")
        .arg(util::fast_downward())
        .args(["--alias", "seq-opt-lmcut"])
        .arg(util::bench(&format!("{set}/domain.pddl")))
        .arg(util::bench(&format!("{set}/{problem}.pddl")))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let plan = std::fs::read_to_string(dir.path().join("sas_plan")).unwrap_or_else(|_| {
        panic!(
            "Fast Downward found no optimal plan: {}",
            String::from_utf8_lossy(&o.stdout)
        )
    });
    let line = plan.lines().last().unwrap();
    line.trim_start_matches("; cost = ")
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// Runs the improvement; checks every plan it reported as it went: validated again here, its
/// cost what `plan_cost` says, each cheaper than the one before.
fn improve(m: &Model, seconds: u64) -> pddl_forge::plan::Improvement {
    let mut seen = Vec::new();
    let (report, validation, improvement) = solve_improving(
        m,
        &Limits::standard(Duration::from_secs(seconds)),
        |plan, p| seen.push((plan.clone(), p.clone())),
    );
    let improvement = improvement.expect("a plan was found");
    assert!(validation.unwrap().unwrap().valid);
    assert_eq!(seen.len(), improvement.plans.len());
    for (i, (plan, p)) in seen.iter().enumerate() {
        assert_eq!(p.iteration, i);
        assert!(validate(m, plan).valid, "plan {i} does not validate");
        assert_eq!(plan_cost(m, plan).unwrap(), p.cost);
        assert_eq!(p.length, plan.steps.len());
        if i > 0 {
            assert!(
                p.cost.value < seen[i - 1].1.cost.value,
                "plan {i} is not cheaper"
            );
            assert!(p.weight.is_some());
        }
    }
    let Outcome::Solved(reported) = &report.outcome else {
        panic!("{:?}", report.outcome)
    };
    assert_eq!(improvement.chosen, improvement.plans.len() - 1);
    assert_eq!(
        reported,
        &seen.last().unwrap().0,
        "the cheapest plan is reported"
    );
    improvement
}

#[test]
fn blocksworld_improves_to_the_optimum_and_proves_it() {
    let m = model("blocksworld", "p10");
    let i = improve(&m, 120);
    assert_eq!(
        i.ended,
        ImprovementEnd::ProvedOptimal,
        "{}",
        i.ended_message
    );
    assert!(
        i.plans.len() > 1,
        "the first plan was already optimal: {:?}",
        i.plans
    );
    assert_eq!(
        i.plans.last().unwrap().cost.value,
        fd_optimum("blocksworld", "p10")
    );
}

#[test]
fn action_costs_are_what_is_improved_and_never_below_the_optimum() {
    // Elevators counts fuel, not steps: a cheaper plan may be longer.
    let m = model("elevators", "p01");
    let i = improve(&m, 5);
    let best = i.plans.last().unwrap().cost;
    assert_eq!(best.kind, pddl_forge::plan::CostKind::General);
    assert!(best.value >= fd_optimum("elevators", "p01"), "{i:?}");
    if i.ended == ImprovementEnd::ProvedOptimal {
        assert_eq!(best.value, fd_optimum("elevators", "p01"));
    } else {
        assert_eq!(i.ended, ImprovementEnd::Timeout, "{}", i.ended_message);
        assert!(i.ended_message.contains("not proved optimal"));
    }
}

#[test]
fn plan_improve_on_the_command_line() {
    let forge = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args(args)
            .output()
            .unwrap()
    };
    let d = util::bench("blocksworld/domain.pddl");
    let p = util::bench("blocksworld/p10.pddl");
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    let o = forge(&[
        "plan",
        d,
        p,
        "--improve",
        "--timeout",
        "120",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "solved");
    assert_eq!(v["improvement"]["ended"], "proved-optimal");
    let plans = v["improvement"]["plans"].as_array().unwrap();
    assert_eq!(v["cost"], plans.last().unwrap()["cost"]);
    assert_eq!(
        v["plan"].as_array().unwrap().len() as u64,
        v["cost"]["value"].as_u64().unwrap()
    );
    assert!(plans[0]["weight"].is_null() && plans[1]["weight"] == 5);

    // Without --improve the field is there, null; with Fast Downward it is refused.
    let o = forge(&["plan", d, p, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["improvement"].is_null());
    let o = forge(&["plan", d, p, "--improve", "--planner", "fast-downward"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--improve is the built-in planner's"));

    // Human output: each plan as it is found, then how the improvement ended.
    let o = forge(&["plan", d, p, "--improve", "--timeout", "120"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("plan 0: 42 steps, cost 42"), "{stderr}");
    assert!(stderr.contains("no cheaper plan exists"), "{stderr}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("; cost = 18 (unit cost)"));
}
