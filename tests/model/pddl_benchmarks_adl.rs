//! The PDDL importer and compiler on every domain and problem of /work/shared/benchmarks-adl
//! (quantifiers, conditional effects, disjunction, derived predicates, action costs): each imports,
//! round-trips exactly (import → compile → import gives the same `Model`, without warnings), and
//! the real Fast Downward's translator accepts the compiled PDDL.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::Model;
use pddl_forge::pddl::{compile_domain, compile_problem, import, requirements, Source};
use std::path::PathBuf;
use std::process::Command;

/// `../shared/benchmarks-adl`, or `$PDDL_FORGE_BENCHMARKS_ADL`.
fn adl_dir() -> PathBuf {
    util::benchmarks_adl_dir()
}

/// The eight folders of SOURCES.md with the requirement each must be compiled with.
const SETS: &[(&str, &str)] = &[
    ("briefcaseworld", ":conditional-effects"),
    ("caldera-sat18", ":conditional-effects"),
    ("data-network-sat18", ":action-costs"),
    ("fridge", ":disjunctive-preconditions"),
    ("miconic-simpleadl", ":conditional-effects"),
    ("nurikabe-sat18", ":conditional-effects"),
    ("psr-middle", ":derived-predicates"),
    ("spider-sat18", ":action-costs"),
];

fn source(set: &str, file: &str) -> Source {
    let p = adl_dir().join(set).join(file);
    assert!(p.exists(), "benchmark file {} is missing", p.display());
    Source::new(format!("{set}/{file}"), util::read(&p))
}

fn problems(set: &str) -> Vec<String> {
    (1..=6)
        .map(|i| format!("p{i:02}.pddl"))
        .collect::<Vec<_>>()
        .into_iter()
        .filter(|f| adl_dir().join(set).join(f).exists())
        .collect()
}

fn assert_round_trip(m: &Model, what: &str) {
    let d = Source::new(format!("compiled {what} domain"), compile_domain(m));
    let p = Source::new(format!("compiled {what} problem"), compile_problem(m));
    let again = import(&d, Some(&p))
        .unwrap_or_else(|e| panic!("{what}: compiled PDDL does not import: {e}\n{}", d.text));
    assert_eq!(&again.model, m, "{what}: round trip changed the model");
    assert!(
        again.warnings.is_empty(),
        "{what}: compiled PDDL imports with warnings: {:?}",
        again.warnings
    );
}

#[test]
fn every_adl_benchmark_imports_and_round_trips() {
    let mut n = 0;
    for (set, requirement) in SETS {
        let d = source(set, "domain.pddl");
        let ps = problems(set);
        assert_eq!(ps.len(), 6, "{set}: expected six problems");
        for p in ps {
            let i = import(&d, Some(&source(set, &p)))
                .unwrap_or_else(|e| panic!("{set}/{p}: import failed: {e}"));
            let m = &i.model;
            assert!(!m.is_strips(), "{set}: nothing beyond STRIPS was read");
            assert!(
                requirements(m).contains(requirement),
                "{set}: {:?}",
                requirements(m)
            );
            assert_round_trip(m, &format!("{set}/{p}"));
            n += 1;
        }
    }
    assert_eq!(n, 48);
}

#[test]
fn model_json_of_adl_benchmarks_round_trips() {
    for (set, _) in SETS {
        let d = source(set, "domain.pddl");
        let m = import(&d, Some(&source(set, "p01.pddl"))).unwrap().model;
        let text = pddl_forge::model::to_json_string(&m);
        let out = pddl_forge::model::read_model(&text);
        assert!(out.diagnostics.is_empty(), "{set}: {:?}", out.diagnostics);
        assert_eq!(
            out.model.unwrap(),
            m,
            "{set}: JSON round trip changed the model"
        );
    }
}

#[test]
fn fast_downward_translates_the_compiled_adl_benchmarks() {
    for (set, _) in SETS {
        let m = import(&source(set, "domain.pddl"), Some(&source(set, "p01.pddl")))
            .unwrap()
            .model;
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("domain.pddl"), compile_domain(&m)).unwrap();
        std::fs::write(dir.path().join("problem.pddl"), compile_problem(&m)).unwrap();
        let out = Command::new("python3")
            .arg(util::fast_downward())
            .args(["--translate", "domain.pddl", "problem.pddl"])
            .current_dir(dir.path())
            .output()
            .expect("cannot run python3");
        let sas = dir.path().join("output.sas");
        assert!(
            out.status.success() && sas.exists(),
            "{set}: Fast Downward's translator refused the compiled PDDL (exit {:?})\n{}\n{}\n--- domain\n{}",
            out.status.code(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
            compile_domain(&m)
        );
        let sas = std::fs::read_to_string(sas).unwrap();
        // With a cost metric the task keeps its action costs (`begin_metric 1`).
        let metric = if m.problem.minimize_total_cost {
            "1"
        } else {
            "0"
        };
        assert!(
            sas.contains(&format!("begin_metric\n{metric}\nend_metric")),
            "{set}: metric"
        );
    }
}
