//! The fixes measured on single injected faults of every code (`tests/util/faults.rs`) across the
//! benchmark domains, each imported with its smallest problem: how often applying the first fix of a
//! finding gives back the clean model or one without errors and without a new kind of finding, that
//! every code whose cause is in the model gets a fix, and that `check --fix` (the machine fixes,
//! applied one at a time) never loses an entry or adds a kind of error.
#![allow(clippy::unwrap_used)]

use crate::{faults, util};
use pddl_forge::check::{check_text, check_value, fixes::apply_machine_fixes, recheck};
use pddl_forge::diagnostic::{Code, Diagnostic, Severity};
use pddl_forge::model::Model;
use pddl_forge::patch::{self, Op};
use pddl_forge::pddl::{import, Source};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// Codes without a fix by design (docs/checks.md says why): text that is not JSON, an entry the
/// reader cannot read, and the two warnings about legal PDDL no edit can be derived for.
const NO_FIX: &[&str] = &[
    "invalid-json",
    "syntax-error",
    "predicate-without-parameters",
    "action-without-parameters",
];

/// Each benchmark domain with its smallest problem, imported.
fn domains() -> Vec<(String, Model)> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(util::benchmarks_dir())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for dir in dirs {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
            .collect();
        files.sort();
        let is_domain = |p: &PathBuf| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("domain")
        };
        let Some(domain) = files.iter().find(|p| is_domain(p)) else {
            continue;
        };
        let Some(problem) = files
            .iter()
            .filter(|p| !is_domain(p))
            .min_by_key(|p| (std::fs::metadata(p).unwrap().len(), (*p).clone()))
        else {
            continue;
        };
        let d = Source::new(domain.display().to_string(), util::read(domain));
        let p = Source::new(problem.display().to_string(), util::read(problem));
        if let Ok(i) = import(&d, Some(&p)) {
            out.push((
                dir.file_name().unwrap().to_string_lossy().to_string(),
                i.model,
            ));
        }
    }
    out
}

fn codes(diags: &[Diagnostic], errors_only: bool) -> BTreeSet<Code> {
    diags
        .iter()
        .filter(|d| !errors_only || d.severity == Severity::Error)
        .map(|d| d.code)
        .collect()
}

/// The number of values (strings, numbers, ...) in the document.
fn leaves(v: &Value) -> usize {
    match v {
        Value::Array(a) => a.iter().map(leaves).sum(),
        Value::Object(o) => o.values().map(leaves).sum(),
        _ => 1,
    }
}

#[derive(Default)]
struct Row {
    faults: usize,
    raised: usize,
    findings: usize,
    with_fix: usize,
    good: usize,
    /// The first fix gave back the clean model exactly.
    clean: usize,
}

#[test]
fn first_fixes_restore_injected_faults_and_fix_never_loses_anything() {
    let mut rows: BTreeMap<&str, Row> = BTreeMap::new();
    let mut problems = Vec::new();
    let mut models = 0;
    // check --fix: copies run, copies it changed, copies it left without an error.
    let (mut runs, mut changed, mut no_error) = (0, 0, 0);
    for (name, model) in domains() {
        let clean = faults::file(&model);
        let clean_diags = recheck(&clean);
        if clean_diags.iter().any(Diagnostic::is_error) {
            continue; // legal PDDL the paper's rules reject (an object named like its type)
        }
        models += 1;
        for f in faults::inject(&model) {
            let row = rows.entry(f.code).or_default();
            row.faults += 1;
            if f.code == "invalid-json" {
                // No document to patch: the finding, without a fix (counted as such).
                let diags = check_text(f.doc.as_str().unwrap()).1;
                let found = diags.iter().filter(|d| d.code.as_str() == f.code).count();
                row.raised += usize::from(found > 0);
                row.findings += found;
                continue;
            }
            let (_, diags) = check_value(&f.doc);
            let found: Vec<&Diagnostic> =
                diags.iter().filter(|d| d.code.as_str() == f.code).collect();
            if !found.is_empty() {
                row.raised += 1;
            }
            let known = codes(&clean_diags, false)
                .union(&codes(&diags, false))
                .copied()
                .collect::<BTreeSet<_>>();
            for d in found {
                row.findings += 1;
                let Some(first) = d.fixes.first() else {
                    continue;
                };
                row.with_fix += 1;
                let mut doc = f.doc.clone();
                patch::apply(&mut doc, &first.patch).unwrap();
                let after = recheck(&doc);
                let good = doc == clean
                    || (!after.iter().any(Diagnostic::is_error)
                        && codes(&after, false).is_subset(&known));
                row.good += usize::from(good);
                if !good && std::env::var("FIXES_DEBUG").is_ok() {
                    let left: Vec<String> = after
                        .iter()
                        .filter(|d| d.is_error())
                        .map(|d| d.to_string())
                        .collect();
                    eprintln!(
                        "{name} {} ({}): {} -> {left:?}",
                        f.code, f.what, first.title
                    );
                }
                row.clean += usize::from(doc == clean);
            }
            // The engine's deterministic repairs: no new kind of error either.
            if let Some(m) = pddl_forge::model::read_model_value(&f.doc).model {
                let r = pddl_forge::check::repair(&m);
                let new: Vec<Code> = codes(&pddl_forge::check::check(&r.model), true)
                    .difference(&codes(&diags, true))
                    .copied()
                    .collect();
                if !new.is_empty() {
                    problems.push(format!(
                        "{name} {} ({}): repair added {new:?}",
                        f.code, f.what
                    ));
                }
            }
            // check --fix: no new kind of error, no entry lost, nothing touched when nothing applies.
            let run = apply_machine_fixes(&f.doc);
            runs += 1;
            changed += usize::from(!run.applied.is_empty());
            no_error += usize::from(!run.diagnostics.iter().any(Diagnostic::is_error));
            let new_errors: Vec<Code> = codes(&run.diagnostics, true)
                .difference(&codes(&diags, true))
                .copied()
                .collect();
            if !new_errors.is_empty() {
                problems.push(format!(
                    "{name} {} ({}): --fix added {new_errors:?}",
                    f.code, f.what
                ));
            }
            if run.applied.is_empty() && run.document != f.doc {
                problems.push(format!(
                    "{name} {}: --fix changed a model it applied nothing to",
                    f.code
                ));
            }
            // Replayed: every value the fixes removed, counted; nothing else may go.
            let mut replay = f.doc.clone();
            let mut removed = 0;
            for op in run.applied.iter().flat_map(|a| &a.patch) {
                if let Op::Remove { path } = op {
                    removed += replay.pointer(path).map_or(0, leaves);
                }
                patch::apply(&mut replay, std::slice::from_ref(op)).unwrap();
            }
            assert_eq!(
                replay, run.document,
                "{name} {}: the applied patches replay",
                f.code
            );
            let (before, after) = (leaves(&f.doc), leaves(&run.document));
            if after + removed < before {
                problems.push(format!(
                    "{name} {} ({}): --fix lost {} values",
                    f.code,
                    f.what,
                    before - after - removed
                ));
            }
            for u in diags.iter().filter(|d| d.code == Code::SyntaxError) {
                let entry = f.doc.pointer(&u.path).unwrap();
                if run.document.pointer(&u.path) != Some(entry) {
                    problems.push(format!(
                        "{name}: --fix did not keep the unreadable {}",
                        u.path
                    ));
                }
            }
        }
    }
    let total: usize = rows.values().map(|r| r.findings).sum();
    let good: usize = rows.values().map(|r| r.good).sum();
    let with_fix: usize = rows.values().map(|r| r.with_fix).sum();
    let faults: usize = rows.values().map(|r| r.faults).sum();
    println!(
        "{models} benchmark models, {faults} faulty copies, {total} findings of the injected codes"
    );
    println!(
        "{:<30} {:>6} {:>6} {:>8} {:>6} {:>6} {:>6}",
        "code", "faults", "raised", "findings", "fixed", "good", "clean"
    );
    for (code, r) in &rows {
        println!(
            "{code:<30} {:>6} {:>6} {:>8} {:>6} {:>6} {:>6}",
            r.faults, r.raised, r.findings, r.with_fix, r.good, r.clean
        );
    }
    println!(
        "check --fix on {runs} faulty copies: changed {changed}, left {no_error} without an error; no entry lost, no kind of error added"
    );
    let exact: usize = rows.values().map(|r| r.clean).sum();
    println!("first fix gives back the clean model exactly: {exact}/{total}");
    println!(
        "first fix gives the clean model or one without errors and new kinds: {good}/{total} ({:.1}%); findings with a fix: {with_fix}/{total}",
        100.0 * good as f64 / total.max(1) as f64
    );
    assert!(models >= 25, "{models} benchmark models");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    for (code, r) in &rows {
        assert!(r.raised > 0, "{code}: no injected fault raised it");
        if !NO_FIX.contains(code) {
            assert!(r.with_fix > 0, "{code}: no finding got a fix");
        }
    }
    assert!(
        good * 100 >= total * 80,
        "first fixes good for {good}/{total}"
    );
}

/// Trying a fix on a model's canonical JSON writes out only the actions its patch touches and
/// takes the others from the model: on every injected fault that gives the same findings, fixes,
/// applicabilities and suggestions as trying each fix on the whole document.
#[test]
fn fixes_tried_on_the_model_match_fixes_tried_on_the_whole_document() {
    let (mut compared, mut with_machine) = (0, 0);
    for (name, model) in domains() {
        for f in faults::inject(&model) {
            let Some(m) = pddl_forge::model::read_model_value(&f.doc).model else {
                continue;
            };
            let text = pddl_forge::model::to_json_string(&m);
            let Some(canon) = pddl_forge::model::read_model(&text).model else {
                continue;
            };
            let on_model = pddl_forge::check::check(&canon);
            let doc = pddl_forge::model::to_json_value(&canon);
            let (_, on_document) = check_value(&doc);
            assert_eq!(
                on_model, on_document,
                "{name} {} ({}): check of the model and of its canonical JSON differ",
                f.code, f.what
            );
            compared += 1;
            with_machine += usize::from(on_model.iter().any(|d| {
                d.fixes
                    .iter()
                    .any(|x| x.applicability == pddl_forge::diagnostic::Applicability::Machine)
            }));
        }
    }
    assert!(compared > 200, "only {compared} faulty models compared");
    assert!(with_machine > 100, "only {with_machine} with a machine fix");
}
