//! Compiled PDDL goes through the real Fast Downward (`--alias lama-first`), which must find a plan;
//! the plan is then replayed on the model itself, so a wrong compilation cannot pass unnoticed.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::{read_model, Literal, Model};
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};
use std::collections::{BTreeSet, HashMap};

fn bench_model(domain: &str, problem: &str) -> Model {
    let d = Source::new(domain, util::read(&util::bench(domain)));
    let p = Source::new(problem, util::read(&util::bench(problem)));
    import(&d, Some(&p)).unwrap().model
}

/// Runs Fast Downward on the compiled model and returns the plan's steps, e.g. `["pick ball1 rooma left"]`.
fn plan_with_fast_downward(m: &Model) -> Vec<Vec<String>> {
    let run = util::run_fast_downward_on(&compile_domain(m), &compile_problem(m));
    let plan = run.plan.unwrap_or_else(|| {
        panic!(
            "{}: Fast Downward wrote no plan (exit {:?})\n{}\n--- domain\n{}",
            m.domain,
            run.exit,
            run.output,
            compile_domain(m)
        )
    });
    plan.lines()
        .filter(|l| !l.starts_with(';') && !l.trim().is_empty())
        .map(|l| {
            l.trim()
                .trim_start_matches('(')
                .trim_end_matches(')')
                .split_whitespace()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// Replays the plan on the model (STRIPS semantics: deletes, then adds) and checks the goal.
fn replay(m: &Model, plan: &[Vec<String>]) {
    let ground = |l: &Literal, b: &HashMap<&str, &str>| -> (String, Vec<String>) {
        let args = l
            .args
            .iter()
            .map(|a| b.get(a.as_str()).map_or(a.clone(), |v| v.to_string()));
        (l.predicate.clone(), args.collect())
    };
    let holds = |s: &BTreeSet<(String, Vec<String>)>, l: &Literal, b: &HashMap<&str, &str>| {
        let (p, args) = ground(l, b);
        let v = if l.is_equality() {
            args[0] == args[1]
        } else {
            s.contains(&(p, args))
        };
        v != l.negated
    };
    let mut state: BTreeSet<_> = m
        .problem
        .init
        .iter()
        .map(|l| ground(l, &HashMap::new()))
        .collect();
    assert!(!plan.is_empty(), "{}: empty plan", m.domain);
    for (i, step) in plan.iter().enumerate() {
        let a = m
            .action(&step[0])
            .unwrap_or_else(|| panic!("step {i}: unknown action {step:?}"));
        assert_eq!(
            a.params.len(),
            step.len() - 1,
            "step {i}: arity of {step:?}"
        );
        let b: HashMap<&str, &str> = a
            .params
            .iter()
            .map(|p| p.name.as_str())
            .zip(step[1..].iter().map(String::as_str))
            .collect();
        for l in &a.preconditions {
            assert!(
                holds(&state, l, &b),
                "{}: step {i} {step:?}: precondition {l} fails",
                m.domain
            );
        }
        for l in a.effects.iter().filter(|l| l.negated) {
            state.remove(&ground(l, &b));
        }
        for l in a.effects.iter().filter(|l| !l.negated) {
            state.insert(ground(l, &b));
        }
    }
    for g in &m.problem.goal {
        assert!(
            holds(&state, g, &HashMap::new()),
            "{}: goal {g} not reached",
            m.domain
        );
    }
}

fn solves(m: &Model) {
    let plan = plan_with_fast_downward(m);
    replay(m, &plan);
}

#[test]
fn gripper() {
    solves(&bench_model("gripper/domain.pddl", "gripper/p01.pddl"));
}

#[test]
fn logistics() {
    solves(&bench_model("logistics/domain.pddl", "logistics/p01.pddl"));
}

#[test]
fn blocks_typed() {
    solves(&bench_model(
        "blocks-typed/domain.pddl",
        "blocks-typed/p02.pddl",
    ));
}

#[test]
fn tyreworld_with_promoted_constants() {
    let m = bench_model("tyreworld/domain.pddl", "tyreworld/p01.pddl");
    assert!(!m.constants.is_empty());
    solves(&m);
}

#[test]
fn satellite_with_equality() {
    solves(&bench_model("satellite/domain.pddl", "satellite/p01.pddl"));
}

#[test]
fn json_model_with_negation_equality_constants_and_either() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pddl/delivery.json");
    let read = read_model(&util::read(&path));
    assert!(read.diagnostics.is_empty(), "{:?}", read.diagnostics);
    let m = read.model.unwrap();
    let d = compile_domain(&m);
    for needed in [
        ":negative-preconditions",
        ":equality",
        ":typing",
        "(either truck package)",
        "(:constants",
        "(not (= ?from ?to))",
    ] {
        assert!(d.contains(needed), "missing {needed}:\n{d}");
    }
    assert!(
        d.contains("; A truck that is not broken drives along a road to a different place.\n"),
        "{d}"
    );
    solves(&m);
    // And the compiled text imports back to the same model.
    let again = import(
        &Source::new("d", d),
        Some(&Source::new("p", compile_problem(&m))),
    )
    .unwrap();
    let mut expected = m.clone();
    for a in &mut expected.actions {
        a.description = None; // comments are not read back
    }
    assert_eq!(again.model, expected);
}
