//! Malformed and out-of-subset PDDL: each gives a `PddlError` with the right `file:line:col`, and no
//! input, however broken, makes the importer panic. Faults the importer repairs stay diagnostics of
//! the model (`Origin::findings`), through its JSON and `check`.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::check::{check, check_text};
use pddl_forge::diagnostic::{Code, Severity};
use pddl_forge::model::to_json_string;
use pddl_forge::pddl::{import, parse_domain, PddlError, Source};
use proptest::prelude::*;

const DOMAIN: &str = "(define (domain d) (:requirements :strips)
  (:predicates (p ?x) (q))
  (:action a :parameters (?x) :precondition (p ?x) :effect (q)))";

fn domain_err(text: &str) -> String {
    match parse_domain(&Source::new("d.pddl", text)) {
        Err(e) => e.to_string(),
        Ok(i) => panic!("expected an error, imported {:?}", i.model),
    }
}

fn problem_err(text: &str) -> String {
    let d = Source::new("d.pddl", DOMAIN);
    match import(&d, Some(&Source::new("p.pddl", text))) {
        Err(e) => e.to_string(),
        Ok(i) => panic!("expected an error, imported {:?}", i.model.problem),
    }
}

#[test]
fn syntax_errors_point_at_the_token() {
    assert_eq!(
        domain_err("(define (domain d)\n  (:predicates (p ?x))\n"),
        "d.pddl:3:1: expected `)` closing the `(` at 1:1, found end of file"
    );
    assert_eq!(
        domain_err("(define (domain d))\n)"),
        "d.pddl:2:1: expected `(` or end of file, found `)` with no matching `(`"
    );
    assert_eq!(
        domain_err(""),
        "d.pddl:1:1: expected `(define ...)`, found end of file"
    );
    assert_eq!(
        domain_err("(define (problem d))"),
        "d.pddl:1:10: expected `domain`, found `problem`"
    );
    assert_eq!(
        domain_err("(define (domain d) (:predicate (p)))"),
        "d.pddl:1:21: expected a domain section (`:requirements`, `:types`, `:constants`, `:predicates`, `:functions`, `:action` or `:derived`), found `:predicate`"
    );
    // A parameter without `?`, on the third line, CRLF line endings.
    assert_eq!(
        domain_err("(define (domain d)\r\n (:predicates (p ?x))\r\n (:action a :parameters (x) :effect (p ?x)))"),
        "d.pddl:3:26: expected a variable `?name`, found `x`"
    );
    assert_eq!(
        domain_err("(define (domain d) (:types a - ))"),
        "d.pddl:1:32: expected a type after `-`, found `)`"
    );
    assert_eq!(
        domain_err("(define (domain d) (:action a :parameters (?x) :effect (not (p ?x) (q))))"),
        "d.pddl:1:56: expected `(not ATOM)` with exactly one atom, found `(not ...)`"
    );
    assert_eq!(
        domain_err("(define (domain d) (:action a :parameters (?x) :effect (p ?x) :effect (q)))"),
        "d.pddl:1:63: expected each of `:parameters`, `:precondition`, `:effect` once, found `:effect`"
    );
    assert_eq!(
        domain_err("(define (domain d))  (define (domain e))"),
        "d.pddl:1:22: expected end of file after the `(define ...)`, found `(define ...)`"
    );
    assert_eq!(
        problem_err(
            "(define (problem p) (:domain d)\n  (:objects a - )\n  (:init (p a)) (:goal (q)))"
        ),
        "p.pddl:2:17: expected a type after `-`, found `)`"
    );
    assert_eq!(
        problem_err("(define (problem p) (:domain d) (:init (p a)) (:goal (p ?x)))"),
        "p.pddl:1:57: expected an object name, found `?x`"
    );
    assert_eq!(
        problem_err("(define (problem p) (:domain d) (:init (= a b)) (:goal (q)))"),
        "p.pddl:1:40: expected an atom or `(= (FUNCTION ...) NUMBER)`, found `(= ...)`"
    );
}

fn unsupported(text: &str) -> (String, String) {
    match parse_domain(&Source::new("u.pddl", text)) {
        Err(e @ PddlError::Unsupported { .. }) => (
            e.unsupported_feature().unwrap().to_string(),
            e.location().to_string(),
        ),
        other => panic!("expected Unsupported, got {other:?}"),
    }
}

fn in_action(pre: &str, eff: &str) -> String {
    format!("(define (domain u)\n(:predicates (p ?x) (q))\n(:action a :parameters (?x)\n :precondition {pre}\n :effect {eff}))")
}

#[test]
fn features_outside_the_subset_are_named_with_their_location() {
    let cases = [
        (in_action("(> (f ?x) 1)", "(q)"), ">", "u.pddl:4:16"),
        (in_action("(q)", "(when (p ?x) (increase (total-cost) 1))"), "conditional action costs", "u.pddl:5:23"),
        (in_action("(q)", "(increase (total-cost) 1.5)"), "non-integer action costs", "u.pddl:5:33"),
        (in_action("(q)", "(and (increase (total-cost) 1) (increase (total-cost) 2))"), "several cost effects", "u.pddl:5:41"),
        (in_action("(q)", "(and (q) (assign (f) 3))"), "assign", "u.pddl:5:19"),
        (in_action("(q)", "(increase (fuel) 3)"), "numeric fluents", "u.pddl:5:20"),
        (in_action("(q)", "(increase (total-cost) (undeclared ?x))"), "numeric fluents", "u.pddl:5:33"),
        (in_action("(p (f ?x))", "(q)"), "function terms", "u.pddl:4:19"),
        (in_action("(p x)", "(q)"), "constant named like a parameter", "u.pddl:4:19"),
        (
            "(define (domain u)\n  (:durative-action a :parameters () :duration (= ?duration 1) :condition () :effect ()))".to_string(),
            ":durative-action",
            "u.pddl:2:3",
        ),
        (
            "(define (domain u) (:constants c - (either a b)))".to_string(),
            "either",
            "u.pddl:1:36",
        ),
    ];
    for (text, feature, loc) in cases {
        assert_eq!(
            unsupported(&text),
            (feature.to_string(), loc.to_string()),
            "{text}"
        );
    }
    let msg = parse_domain(&Source::new("u.pddl", in_action("(> (f ?x) 1)", "(q)")))
        .unwrap_err()
        .to_string();
    assert_eq!(
        msg,
        "u.pddl:4:16: unsupported PDDL feature `>`: numeric comparisons (numeric fluents) are not supported"
    );
}

/// What used to be refused is read now: formulas, `forall`/`when` effects, derived predicates.
#[test]
fn formulas_effects_and_derived_predicates_import() {
    for (pre, eff) in [
        ("(or (p ?x) (q))", "(q)"),
        ("(and (q) (imply (p ?x) (q)))", "(q)"),
        ("(exists (?y) (p ?y))", "(q)"),
        ("(forall (?y) (p ?y))", "(q)"),
        ("(not (and (p ?x) (q)))", "(q)"),
        ("(q)", "(when (p ?x) (q))"),
        ("(q)", "(forall (?y) (when (p ?y) (not (p ?y))))"),
    ] {
        let m = parse_domain(&Source::new("u.pddl", in_action(pre, eff)))
            .unwrap_or_else(|e| panic!("{pre} / {eff}: {e}"))
            .model;
        assert!(!m.is_strips(), "{pre} / {eff}");
    }
    let m = parse_domain(&Source::new(
        "u.pddl",
        "(define (domain u) (:predicates (p) (q)) (:derived (q) (not (p))))",
    ))
    .unwrap()
    .model;
    assert_eq!(m.derived[0].formula.to_string(), "not p()");
    assert_eq!(
        problem_err("(define (problem p) (:domain d) (:init) (:goal (q)) (:metric maximize (total-cost)))"),
        "p.pddl:1:53: unsupported PDDL feature `:metric`: only `(:metric minimize (total-cost))` is supported"
    );
}

#[test]
fn declared_but_unused_requirements_are_fine() {
    let text = "(define (domain d) (:requirements :strips :conditional-effects :adl :fluents)
      (:predicates (p)) (:action a :parameters () :precondition () :effect (p)))";
    let m = parse_domain(&Source::new("d.pddl", text)).unwrap().model;
    assert!(m.actions[0].preconditions.is_empty());
    // No `:precondition` at all is an empty precondition too.
    let text = "(define (domain d) (:predicates (p)) (:action a :parameters () :effect (and (p))))";
    assert!(parse_domain(&Source::new("d.pddl", text)).is_ok());
}

#[test]
fn deep_nesting_and_binary_garbage_are_errors_not_crashes() {
    let deep = format!("(define (domain d) {}", "(".repeat(1_000_000));
    let e = domain_err(&deep);
    assert!(
        e.contains("expected at most 64 levels of nested parentheses"),
        "{e}"
    );
    let bytes: Vec<u8> = (0..=255u8).cycle().take(4096).collect();
    let e = parse_domain(&Source::from_bytes("bin.pddl", &bytes)).unwrap_err();
    assert!(e.to_string().starts_with("bin.pddl:"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Arbitrary bytes never panic.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = import(&Source::from_bytes("d", &bytes), Some(&Source::from_bytes("p", &bytes)));
    }

    /// Arbitrary token soups built from PDDL's own vocabulary never panic either.
    #[test]
    fn pddl_token_soup_never_panics(toks in proptest::collection::vec(prop_oneof![
        Just("("), Just(")"), Just("define"), Just("domain"), Just("problem"), Just(":action"),
        Just(":parameters"), Just(":precondition"), Just(":effect"), Just("and"), Just("not"),
        Just("="), Just("?x"), Just("-"), Just("either"), Just(":types"), Just(":predicates"),
        Just(":objects"), Just(":init"), Just(":goal"), Just("increase"), Just("(total-cost)"),
        Just("p"), Just("1"), Just(";c\n"), Just("\r\n"), Just(":constants"), Just(":functions"),
        Just("or"), Just("imply"), Just("exists"), Just("forall"), Just("when"), Just(":derived"),
        Just("(?y)"), Just(":metric"), Just("minimize"), Just("(= (f) 2)"), Just("-t"),
    ], 0..80)) {
        let text = toks.join(" ");
        let d = Source::new("d", format!("(define (domain d) {text})"));
        let _ = import(&d, Some(&Source::new("p", format!("(define (problem p) {text})"))));
        let _ = import(&Source::new("d", text.clone()), None);
    }
}

fn source(rel: &str) -> Source {
    let p = util::llm_output(rel);
    Source::new(rel, util::read(&p))
}

/// GPT-3.5's freecell action reads `?card2`, which it never declares; the problem has an object
/// `card2`. Fast Downward refuses the domain ("Undefined variable"): so does the import.
#[test]
fn an_undeclared_variable_is_an_error_never_a_constant() {
    let d = source("tyrel2024/gpt-3.5/freecell/with_context/domain.pddl");
    let p = source("tyrel2024/gpt-3.5/freecell/with_context/problem.pddl");
    let e = import(&d, Some(&p)).unwrap_err().to_string();
    assert_eq!(
        e,
        "tyrel2024/gpt-3.5/freecell/with_context/domain.pddl:35:64: expected a variable declared in \
         the action's `:parameters` or by a quantifier, found the undeclared variable `?card2`"
    );
    assert_eq!(parse_domain(&d).unwrap_err().to_string(), e);
    // A quantified variable is declared inside its quantifier only.
    let text = DOMAIN.replace("(q)))", "(and (q) (forall (?y) (p ?y)) (p ?y))))");
    assert!(domain_err(&text).contains("the undeclared variable `?y`"));
}

/// The IPC blocks domain (`blocks`) with GPT-3.5's problem for `blocks-world`: Fast Downward
/// refuses the pair; the model keeps the fault as an error, through its JSON.
#[test]
fn a_problem_for_another_domain_stays_an_error_of_the_model() {
    let d = source("tyrel2024/golden/blocks.pddl");
    let p = source("tyrel2024/gpt-3.5/blocks/with_context/problem.pddl");
    let i = import(&d, Some(&p)).unwrap();
    let mismatch = |diags: &[pddl_forge::diagnostic::Diagnostic]| {
        diags
            .iter()
            .filter(|x| x.code == Code::DomainMismatch)
            .map(|x| (x.severity, x.path.clone(), x.message.clone()))
            .collect::<Vec<_>>()
    };
    let want = vec![(
        Severity::Error,
        "/problem".to_string(),
        "The problem file names the domain 'blocks-world' (tyrel2024/gpt-3.5/blocks/with_context/problem.pddl:2:14), but the domain file defines 'blocks': Fast Downward refuses such a pair.".to_string(),
    )];
    assert_eq!(mismatch(&check(&i.model)), want);
    let json = to_json_string(&i.model);
    let (m, diags) = check_text(&json);
    assert_eq!(mismatch(&diags), want);
    assert_eq!(to_json_string(&m.unwrap()), json);
}

/// IPC tyreworld's actions use `wrench`, `jack` and `pump`, which only its problems declare: the
/// import moves them to the constants (Fast Downward refuses the files as they are) and says so
/// in the model, as warnings that survive its JSON.
#[test]
fn objects_moved_to_the_constants_stay_warnings_of_the_model() {
    let read = |rel: &str| Source::new(rel, util::read(&util::bench(rel)));
    let i = import(
        &read("tyreworld/domain.pddl"),
        Some(&read("tyreworld/p01.pddl")),
    )
    .unwrap();
    let moved = |diags: &[pddl_forge::diagnostic::Diagnostic]| {
        diags
            .iter()
            .filter(|x| x.code == Code::UndeclaredConstant)
            .map(|x| (x.severity, x.path.clone()))
            .collect::<Vec<_>>()
    };
    let (_, diags) = check_text(&to_json_string(&i.model));
    let got = moved(&diags);
    assert_eq!(got, moved(&check(&i.model)));
    assert_eq!(got.len(), i.model.constants.len(), "{diags:#?}");
    assert!(got.iter().all(|(s, _)| *s == Severity::Warning));
    assert_eq!(got[0].1, "/constants/0");
    assert!(!diags.iter().any(|x| x.is_error()), "{diags:#?}");
    let w = diags
        .iter()
        .find(|x| x.code == Code::UndeclaredConstant)
        .unwrap();
    assert!(w.message.contains("'wrench'"), "{}", w.message);
}

/// `import` then `check`: the fault is listed by the `check` command, from the JSON alone.
#[test]
fn check_lists_the_faults_of_the_imported_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m.json");
    let run = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
            .args(args)
            .output()
            .unwrap()
    };
    let d = util::llm_output("tyrel2024/golden/blocks.pddl");
    let p = util::llm_output("tyrel2024/gpt-3.5/blocks/with_context/problem.pddl");
    let r = run(&[
        "import".as_ref(),
        d.as_os_str(),
        p.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = run(&[
        "check".as_ref(),
        out.as_os_str(),
        "--format".as_ref(),
        "json".as_ref(),
    ]);
    assert_eq!(
        r.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["counts"]["by_code"]["domain-mismatch"], 1, "{v}");
}
