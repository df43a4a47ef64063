//! The fuzz targets' properties on stable Rust (the same checks as `fuzz/fuzz_targets/pddl_import.rs`
//! and `plan_file.rs`, on generated inputs): the PDDL importer never panics on benchmark text cut,
//! spliced or byte-edited anywhere; the plan parser never panics and prints back what it read. Also:
//! the importer is linear in the number of types, constants, predicates and objects. Beyond STRIPS
//! (`fuzz/fuzz_targets/adl_formula.rs` on stable): the eight ADL benchmarks edited anywhere never
//! panic the importer, and whatever of them imports compiles to PDDL that imports again to a
//! model that compiles to the same text (import → compile → import is a fixed point).
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};
use pddl_forge::plan::parse_plan;
use proptest::prelude::*;

fn benchmark_texts() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for dir in [
        "gripper",
        "blocks-typed",
        "logistics",
        "tyreworld",
        "sokoban",
    ] {
        let d = util::benchmarks_dir().join(dir);
        if !d.join("domain.pddl").exists() {
            continue;
        }
        out.push((
            util::read(&d.join("domain.pddl")),
            util::read(&d.join("p01.pddl")),
        ));
    }
    assert!(out.len() >= 3, "benchmarks missing");
    out
}

fn adl_benchmark_texts() -> Vec<(String, String)> {
    let dir = util::benchmarks_adl_dir();
    let mut out = Vec::new();
    for set in [
        "briefcaseworld",
        "caldera-sat18",
        "data-network-sat18",
        "fridge",
        "miconic-simpleadl",
        "nurikabe-sat18",
        "psr-middle",
        "spider-sat18",
    ] {
        let d = dir.join(set);
        out.push((
            util::read(&d.join("domain.pddl")),
            util::read(&d.join("p01.pddl")),
        ));
    }
    out
}

/// Imports, then (when that worked) compiles, imports the compiled text — which must work — and
/// compiles again: the same PDDL both times.
fn round_trip_is_a_fixed_point(domain: &[u8], problem: &[u8]) -> Result<(), String> {
    let d = Source::from_bytes("domain.pddl", domain);
    let p = Source::from_bytes("problem.pddl", problem);
    let Ok(i) = import(&d, Some(&p)) else {
        return Ok(());
    };
    let (cd, cp) = (compile_domain(&i.model), compile_problem(&i.model));
    let again = import(
        &Source::new("domain.pddl", cd.clone()),
        Some(&Source::new("problem.pddl", cp.clone())),
    )
    .map_err(|e| format!("the compiled PDDL does not import: {e}\n{cd}\n{cp}"))?;
    let (cd2, cp2) = (compile_domain(&again.model), compile_problem(&again.model));
    if (cd2.as_str(), cp2.as_str()) != (cd.as_str(), cp.as_str()) {
        return Err(format!(
            "compile(import(compile)) differs:\n{cd}\n---\n{cd2}\n{cp}\n---\n{cp2}"
        ));
    }
    Ok(())
}

fn import_never_panics(domain: &[u8], problem: &[u8]) {
    let d = Source::from_bytes("domain.pddl", domain);
    let p = Source::from_bytes("problem.pddl", problem);
    if let Ok(i) = import(&d, Some(&p)) {
        let _ = compile_domain(&i.model);
        let _ = compile_problem(&i.model);
    }
}

/// Applies an edit to a text: cut at `at`, delete a byte, insert a byte, or repeat a slice.
fn edit(text: &[u8], kind: u8, at: usize, byte: u8) -> Vec<u8> {
    if text.is_empty() {
        return vec![byte];
    }
    let at = at % text.len();
    let mut v = text.to_vec();
    match kind % 4 {
        0 => v.truncate(at),
        1 => {
            v.remove(at);
        }
        2 => v.insert(at, byte),
        _ => {
            let end = (at + 1 + byte as usize).min(v.len());
            let slice = v[at..end].to_vec();
            v.splice(at..at, slice);
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn the_importer_never_panics_on_edited_benchmarks(
        which in 0usize..5,
        edits in proptest::collection::vec((any::<u8>(), any::<usize>(), prop::sample::select(b"()?- :;\n\"\xff\x00abc".to_vec())), 1..6),
        in_problem in any::<bool>(),
    ) {
        let texts = benchmark_texts();
        let (d, p) = &texts[which % texts.len()];
        let (mut d, mut p) = (d.as_bytes().to_vec(), p.as_bytes().to_vec());
        for (kind, at, byte) in edits {
            if in_problem { p = edit(&p, kind, at, byte) } else { d = edit(&d, kind, at, byte) }
        }
        import_never_panics(&d, &p);
    }

    #[test]
    fn edited_adl_benchmarks_never_panic_and_round_trip(
        which in 0usize..8,
        edits in proptest::collection::vec((any::<u8>(), any::<usize>(), prop::sample::select(b"()?- :;\n\xff\x00=0when forall exists or not imply".to_vec())), 1..6),
        in_problem in any::<bool>(),
    ) {
        let texts = adl_benchmark_texts();
        let (d, p) = &texts[which % texts.len()];
        let (mut d, mut p) = (d.as_bytes().to_vec(), p.as_bytes().to_vec());
        for (kind, at, byte) in edits {
            if in_problem { p = edit(&p, kind, at, byte) } else { d = edit(&d, kind, at, byte) }
        }
        import_never_panics(&d, &p);
        let r = round_trip_is_a_fixed_point(&d, &p);
        prop_assert!(r.is_ok(), "{}", r.err().unwrap_or_default());
    }

    #[test]
    fn the_importer_never_panics_on_arbitrary_bytes(d in proptest::collection::vec(any::<u8>(), 0..400), p in proptest::collection::vec(any::<u8>(), 0..400)) {
        import_never_panics(&d, &p);
    }

    #[test]
    fn a_parsed_plan_prints_back_to_itself(text in "([0-9]{0,2}:? ?\\(?[a-z0-9 ;:\\-\\[\\]\\t\\r]{0,20}\\)?( \\[[0-9]\\])?\n){0,6}") {
        if let Ok(plan) = parse_plan(&text) {
            prop_assert_eq!(parse_plan(&plan.to_string()).ok(), Some(plan));
        }
    }

    #[test]
    fn the_plan_parser_never_panics(text in "\\PC{0,200}") {
        let _ = parse_plan(&text);
    }
}

#[test]
fn the_importer_is_linear_in_the_number_of_declarations() {
    // 100,000 each of types (a binary tree), constants, predicates and objects, and two objects the
    // actions use as constants. Quadratic scans took over a minute on this; the check is the result.
    let n = 100_000;
    let types: Vec<String> = (0..n)
        .map(|i| {
            if i == 0 {
                "t0".into()
            } else {
                format!("t{i} - t{}", i / 2)
            }
        })
        .collect();
    let constants: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
    let predicates: Vec<String> = (0..n).map(|i| format!("(p{i} ?x - t0)")).collect();
    let domain = format!(
        "(define (domain big) (:requirements :strips :typing) (:types {})
          (:constants {} - t0) (:predicates {})
          (:action a :parameters (?x - t0) :precondition (p0 ?x) :effect (and (p1 ?x) (p1 k1) (p1 k2))))",
        types.join(" "),
        constants.join(" "),
        predicates.join(" ")
    );
    let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem p) (:domain big) (:objects {} k1 k2 - t0) (:init (p0 o1)) (:goal (p1 o1)))",
        objects.join(" ")
    );
    let i = import(
        &Source::new("domain.pddl", domain),
        Some(&Source::new("problem.pddl", problem)),
    )
    .unwrap();
    assert_eq!(i.model.types.len(), n);
    assert_eq!(
        i.model.types[n - 1].parent.as_deref(),
        Some(format!("T{}", (n - 1) / 2).as_str())
    );
    assert_eq!(i.model.constants.len(), n + 2, "k1 and k2 promoted");
    assert_eq!(i.model.predicates.len(), n);
    assert_eq!(i.model.problem.objects.len(), n);
}

#[test]
fn the_adl_benchmarks_themselves_round_trip() {
    for (d, p) in adl_benchmark_texts() {
        round_trip_is_a_fixed_point(d.as_bytes(), p.as_bytes()).unwrap();
    }
}
