//! Malformed and out-of-subset PDDL: each gives a `PddlError` with the right `file:line:col`, and no
//! input, however broken, makes the importer panic.
#![allow(clippy::unwrap_used)]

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
    assert_eq!(m.adl.derived[0].formula.to_string(), "not p()");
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
