//! Every benchmark domain, imported with each of its problems, checks with zero errors (a clean
//! model of a real domain must produce none): ../shared/benchmarks (household and
//! pizza-overcooked included) and ../shared/benchmarks-adl (quantifiers, conditional effects,
//! disjunction, derived predicates, action costs).
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::check::{check, repair};
use pddl_forge::diagnostic::Severity;
use pddl_forge::pddl::{import, Source};
use std::path::{Path, PathBuf};

/// Files that are broken in the original collection (SOURCES.md): floortile's LLM+P example problem
/// uses objects it never declares. The checker must find exactly that.
const BROKEN: &[(&str, &str)] = &[("floortile/p_example.pddl", "undefined-object")];

/// The domain files (`domain*.pddl`) or the problem files (every other `.pddl`) of a folder.
fn files(dir: &Path, domains: bool) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            p.extension().is_some_and(|x| x == "pddl") && n.starts_with("domain") == domains
        })
        .collect();
    v.sort();
    v
}

#[test]
fn imported_benchmarks_check_without_errors() {
    assert!(check_folder(&util::benchmarks_dir()) > 150);
}

#[test]
fn imported_adl_benchmarks_check_without_errors() {
    let root = util::benchmarks_adl_dir();
    assert_eq!(check_folder(&root), 48);
}

/// Checks every domain/problem pair under `root`, failing with every error found; returns how
/// many pairs were checked.
fn check_folder(root: &Path) -> usize {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    let mut checked = 0;
    let mut failures = Vec::new();
    for dir in dirs {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        for domain in files(&dir, true) {
            let d = Source::new(domain.display().to_string(), util::read(&domain));
            for problem in files(&dir, false) {
                let rel = format!("{name}/{}", problem.file_name().unwrap().to_string_lossy());
                let p = Source::new(problem.display().to_string(), util::read(&problem));
                let model = import(&d, Some(&p))
                    .unwrap_or_else(|e| panic!("{rel}: import failed: {e}"))
                    .model;
                let diags = check(&model);
                let errors: Vec<_> = diags
                    .iter()
                    .filter(|d| d.severity == Severity::Error)
                    .collect();
                checked += 1;
                if let Some((_, code)) = BROKEN.iter().find(|(f, _)| *f == rel) {
                    assert!(
                        !errors.is_empty() && errors.iter().all(|e| e.code.as_str() == *code),
                        "{rel}: {errors:?}"
                    );
                    continue;
                }
                if !errors.is_empty() {
                    failures.push(format!(
                        "{rel} with {}: {}",
                        domain.display(),
                        errors
                            .iter()
                            .map(|e| e.to_string())
                            .collect::<Vec<_>>()
                            .join("\n")
                    ));
                }
                // A clean real domain needs no repair.
                assert!(
                    repair(&model).edits.is_empty(),
                    "{rel}: repair changed a clean model"
                );
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} pairs with errors:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    checked
}
