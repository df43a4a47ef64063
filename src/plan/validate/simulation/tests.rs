//! The simulation's two semantics cross-checked: on STRIPS models, the formulas read as the
//! simulation beyond STRIPS reads them give what the fast path over the ground task gives, along
//! random walks and at the step that breaks them.

use super::super::formulas::Formulas;
use super::super::ground_task::GroundTask;
use super::simulate;
use crate::model::{read_model, Features, Model, Param, TypeTable};
use crate::plan::compile::{compile, Purpose};
use crate::plan::guard::Guard;
use crate::plan::limits::Limits;
use crate::plan::plan_text::{Plan, PlanStep};
use crate::plan::task::Task;
use crate::plan::validation::Validation;
use std::time::Instant;

fn fixture(name: &str) -> Model {
    let path = format!(
        "{}/tests/fixtures/plan/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    match read_model(&text).model {
        Some(m) => m,
        None => panic!("{path} does not read"),
    }
}

fn task(m: &Model) -> Task {
    let limits = Limits::default();
    let guard = Guard::new(&limits, Instant::now());
    match compile(m, &Features::of(m), Purpose::Validation, &guard) {
        Ok(t) => t,
        Err(_) => panic!("the fixture does not compile"),
    }
}

/// The plan simulated by both semantics, with the trace.
fn both(m: &Model, t: &Task, plan: &Plan) -> (Validation, Validation) {
    let limits = Limits::default();
    let mut guard = Guard::new(&limits, Instant::now());
    let ground = simulate(m, &mut GroundTask::new(m, t), plan, &mut guard, true);
    let mut formulas = match Formulas::new(m, &guard) {
        Ok(f) => f,
        Err(e) => panic!("{e}"),
    };
    let lifted = simulate(m, &mut formulas, plan, &mut guard, true);
    match (ground, lifted) {
        (Ok(g), Ok(l)) => (g, l),
        _ => panic!("no limit was set, yet the simulation stopped"),
    }
}

/// What both semantics must agree on. Which precondition a failing step names may differ when
/// several are false (the fast path tests equalities first), so the failure is compared by step
/// and kind.
fn verdict(v: &Validation) -> impl PartialEq + std::fmt::Debug + '_ {
    let states: Vec<Option<Vec<String>>> = (0..v.trace.len()).map(|i| v.trace.state(i)).collect();
    (
        (v.valid, v.steps_applied, v.cost),
        v.failure.as_ref().map(|f| (f.step, f.kind, &f.text)),
        &v.unsatisfied_goals,
        states,
    )
}

/// A random step of `m`: any action, its arguments objects of its parameters' types (now and then
/// of any type).
fn random_step(m: &Model, rng: &mut fastrand::Rng) -> PlanStep {
    let types = TypeTable::new(&m.types);
    let objects: Vec<(&str, &str)> = (m.constants.iter().chain(&m.problem.objects))
        .map(|o| (o.name.as_str(), o.ty_or_object()))
        .collect();
    let a = &m.actions[rng.usize(..m.actions.len())];
    let arg = |p: &Param, rng: &mut fastrand::Rng| {
        let fits: Vec<&str> = (objects.iter())
            .filter(|(_, ty)| p.types.iter().any(|t| types.is_subtype(ty, t)))
            .map(|(n, _)| *n)
            .collect();
        if fits.is_empty() || rng.u8(..10) == 0 {
            objects[rng.usize(..objects.len())].0.to_string()
        } else {
            fits[rng.usize(..fits.len())].to_string()
        }
    };
    PlanStep {
        action: a.name.clone(),
        args: a.params.iter().map(|p| arg(p, rng)).collect(),
    }
}

#[test]
fn the_formulas_agree_with_the_strips_fast_path_along_random_walks() {
    let mut rng = fastrand::Rng::with_seed(0x51a7e);
    let mut failures = 0;
    for name in ["gripper", "blocksworld", "logistics"] {
        let m = fixture(name);
        assert!(m.is_strips(), "{name}");
        let t = task(&m);
        let mut applied = 0;
        for walk in 0..20 {
            let mut plan = Plan::default();
            for _ in 0..15 {
                // The first of some random steps that applies, or the last one tried.
                for _ in 0..200 {
                    plan.steps.push(random_step(&m, &mut rng));
                    let (g, l) = both(&m, &t, &plan);
                    assert_eq!(verdict(&g), verdict(&l), "{name} walk {walk}: {plan}");
                    if g.steps_applied == plan.steps.len() {
                        break;
                    }
                    failures += 1;
                    plan.steps.pop();
                }
            }
            applied += plan.steps.len();
        }
        assert!(
            applied > 100,
            "{name}: the walks are too short ({applied} steps)"
        );
    }
    assert!(
        failures > 100,
        "too few failing steps compared ({failures})"
    );
}
