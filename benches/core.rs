//! Benchmark: check + compile of generated models (1,000 to 10,000 actions, 100 to 1,000 predicates).
//! Issue 2 target: the 10,000-action / 1,000-predicate model in under 50 ms, growing linearly.
//! Also: step-4 reachability analysis on paper-sized scenarios (target under 10 ms) and PDDL import.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use pddl_forge::model::{
    Action, Literal, Model, ObjectDecl, Param, PredicateDecl, Problem, TypeDecl,
};

const TYPES: usize = 50;

/// A clean model: `actions` actions over `predicates` binary predicates and 50 types.
fn generate(actions: usize, predicates: usize) -> Model {
    let ty = |k: usize| format!("T{}", k % TYPES);
    let types = (0..TYPES)
        .map(|k| TypeDecl {
            name: ty(k),
            parent: None,
        })
        .collect();
    let preds = (0..predicates)
        .map(|j| PredicateDecl {
            name: format!("p{j}"),
            params: vec![Param::new("a", ty(j)), Param::new("b", ty(j + 1))],
        })
        .collect();
    let lit = |neg: bool, j: usize| Literal {
        negated: neg,
        predicate: format!("p{}", j % predicates),
        args: vec!["a".into(), "b".into()],
    };
    let acts = (0..actions)
        .map(|i| {
            let j = (i * 7) % predicates;
            let step = TYPES.min(predicates);
            Action {
                name: format!("act{i}"),
                params: vec![Param::new("a", ty(j)), Param::new("b", ty(j + 1))],
                description: None,
                preconditions: vec![lit(false, j), lit(true, j + step), lit(false, j + 2 * step)],
                effects: vec![lit(false, j + 3 * step), lit(true, j)],
                ..Action::default()
            }
        })
        .collect();
    let objects = (0..2 * TYPES)
        .map(|k| ObjectDecl::new(format!("o{k}"), ty(k)))
        .collect();
    let init = (0..predicates)
        .map(|j| {
            Literal::pos(
                format!("p{j}"),
                &[&format!("o{}", j % TYPES), &format!("o{}", (j + 1) % TYPES)],
            )
        })
        .collect();
    let goal = vec![Literal::pos("p0", &["o0", "o1"])];
    Model {
        domain: "generated".into(),
        types,
        predicates: preds,
        actions: acts,
        problem: Problem {
            name: "generated-1".into(),
            objects,
            init,
            goal,
            ..Problem::default()
        },
        ..Model::default()
    }
}

fn check_and_compile(c: &mut Criterion) {
    let mut group = c.benchmark_group("check+compile");
    group.sample_size(20);
    for &(actions, predicates) in &[(1_000, 100), (2_500, 250), (5_000, 500), (10_000, 1_000)] {
        let model = generate(actions, predicates);
        let errors = pddl_forge::check::check(&model)
            .iter()
            .filter(|d| d.is_error())
            .count();
        assert_eq!(errors, 0, "the generated model must be clean");
        group.throughput(Throughput::Elements(actions as u64));
        group.bench_with_input(BenchmarkId::from_parameter(actions), &model, |b, m| {
            b.iter(|| {
                let diags = pddl_forge::check::check(m);
                let domain = pddl_forge::pddl::compile_domain(m);
                let problem = pddl_forge::pddl::compile_problem(m);
                (diags.len(), domain.len(), problem.len())
            })
        });
    }
    group.finish();
    // The two halves separately, on the largest model.
    let model = generate(10_000, 1_000);
    let mut group = c.benchmark_group("10000-actions");
    group.sample_size(20);
    group.bench_function("check", |b| {
        b.iter(|| pddl_forge::check::check(&model).len())
    });
    group.bench_function("compile", |b| {
        b.iter(|| {
            pddl_forge::pddl::compile_domain(&model).len()
                + pddl_forge::pddl::compile_problem(&model).len()
        })
    });
    group.finish();
}

fn benchmarks_root() -> std::path::PathBuf {
    std::env::var("PDDL_FORGE_BENCHMARKS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks")
        })
}

fn load(dom: &str, prob: &str) -> Option<pddl_forge::model::Model> {
    let root = benchmarks_root();
    let d = std::fs::read_to_string(root.join(dom).join("domain.pddl")).ok()?;
    let p = std::fs::read_to_string(root.join(dom).join(format!("{prob}.pddl"))).ok()?;
    let d = pddl_forge::pddl::Source::new("domain.pddl", d);
    let p = pddl_forge::pddl::Source::new(format!("{prob}.pddl"), p);
    pddl_forge::pddl::import(&d, Some(&p)).ok().map(|i| i.model)
}

/// The paper's step 4 on paper-sized scenarios (issue 3 target: under 10 ms each).
fn reachability(c: &mut Criterion) {
    let mut group = c.benchmark_group("reachability");
    group.sample_size(30);
    for (dom, prob) in [
        ("gripper", "p01"),
        ("logistics", "p01"),
        ("tyreworld", "p01"),
        ("tyreworld", "p05"),
    ] {
        let Some(m) = load(dom, prob) else {
            eprintln!(
                "benchmarks not found under {}; skipping",
                benchmarks_root().display()
            );
            return;
        };
        group.bench_function(format!("{dom}/{prob}"), |b| {
            b.iter(|| pddl_forge::plan::analyze(&m, None).reachable_facts)
        });
    }
    group.finish();
}

/// Importing real PDDL: the largest benchmark problem (visitall p06, 452 KB) and a typical one.
fn import_pddl(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks");
    let root = std::env::var("PDDL_FORGE_BENCHMARKS")
        .map(std::path::PathBuf::from)
        .unwrap_or(root);
    let mut group = c.benchmark_group("import");
    group.sample_size(20);
    for (dom, prob) in [("logistics", "p06"), ("visitall", "p06")] {
        let read = |f: String| std::fs::read_to_string(root.join(dom).join(&f)).ok();
        let (Some(d), Some(p)) = (read("domain.pddl".into()), read(format!("{prob}.pddl"))) else {
            eprintln!(
                "benchmarks not found under {}; skipping import bench",
                root.display()
            );
            return;
        };
        let d = pddl_forge::pddl::Source::new("domain.pddl", d);
        let p = pddl_forge::pddl::Source::new(format!("{prob}.pddl"), p);
        group.bench_function(format!("{dom}/{prob}"), |b| {
            b.iter(|| pddl_forge::pddl::import(&d, Some(&p)).map(|i| i.model.actions.len()))
        });
    }
    group.finish();
}

criterion_group!(benches, check_and_compile, reachability, import_pddl);
criterion_main!(benches);
