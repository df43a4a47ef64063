//! The state space on small hand models: derived atoms recomputed in every state it builds (and
//! read by preconditions, the goal test and the true atoms), and an action whose precondition is a
//! disjunction one action of the space.

use super::Space;
use crate::pddl::{import, Source};
use crate::plan::limits::Limits;

const DOMAIN: &str = "(define (domain d)
  (:requirements :strips :derived-predicates :negative-preconditions :disjunctive-preconditions)
  (:predicates (p ?x) (q ?x) (ready ?x) (above ?x) (done ?x) (seen ?x))
  (:derived (ready ?x) (and (p ?x) (not (q ?x))))
  (:derived (above ?x) (ready ?x))
  (:action make-p :parameters (?x) :precondition (not (p ?x)) :effect (p ?x))
  (:action make-q :parameters (?x) :precondition (not (q ?x)) :effect (q ?x))
  (:action use :parameters (?x) :precondition (ready ?x) :effect (done ?x))
  (:action look :parameters (?x) :precondition (or (p ?x) (q ?x)) :effect (seen ?x)))";

const PROBLEM: &str = "(define (problem p) (:domain d) (:objects a b)
  (:init) (:goal (and (done a) (not (ready b)))))";

/// The space of [`DOMAIN`] on [`PROBLEM`].
fn space() -> Space {
    let d = Source::new("domain.pddl", DOMAIN);
    let p = Source::new("problem.pddl", PROBLEM);
    let m = match import(&d, Some(&p)) {
        Ok(i) => i.model,
        Err(e) => panic!("the test model does not parse: {e}"),
    };
    match Space::new(&m, &Limits::default()) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn true_atoms(sp: &Space, s: &[u64]) -> Vec<String> {
    let mut out = Vec::new();
    sp.for_true_fluents(s, |f| {
        let (p, args) = sp.fact_name(f);
        out.push(format!("{p}({})", args.join(", ")));
    });
    out.sort();
    out
}

fn step(sp: &Space, s: &[u64], action: &str, arg: &str) -> Box<[u64]> {
    let op = sp.find_op(action, &[arg]).expect("the action exists");
    assert!(sp.applies(s, op), "{action}({arg}) applies");
    sp.apply(s, op)
}

#[test]
fn every_state_holds_its_derived_atoms() {
    let sp = space();
    let s0 = sp.initial();
    assert!(true_atoms(&sp, &s0).is_empty());
    let use_a = sp.find_op("use", &["a"]).expect("use(a)");
    assert!(!sp.applies(&s0, use_a));
    // p(a) makes ready(a) and, a stratum up the chain, above(a) true.
    let s1 = step(&sp, &s0, "make-p", "a");
    assert_eq!(true_atoms(&sp, &s1), ["above(a)", "p(a)", "ready(a)"]);
    assert!(sp.applies(&s1, use_a));
    let s2 = step(&sp, &s1, "use", "a");
    assert!(sp.goal_holds(&s2));
    // q(a) takes them away again (negation as failure).
    let s3 = step(&sp, &s1, "make-q", "a");
    assert_eq!(true_atoms(&sp, &s3), ["p(a)", "q(a)"]);
    assert!(!sp.applies(&s3, use_a));
    // A derived atom in the goal, negated: ready(b) makes it false.
    let s4 = step(&sp, &step(&sp, &s2, "make-p", "b"), "look", "b");
    assert!(!sp.goal_holds(&s4));
}

#[test]
fn an_action_with_a_disjunctive_precondition_is_one_action() {
    let sp = space();
    let look_b = sp.find_op("look", &["b"]).expect("look(b)");
    let mut app = Vec::new();
    // Either case of the disjunction: the one action applies, listed once.
    for first in ["make-p", "make-q"] {
        let s = step(&sp, &sp.initial(), first, "b");
        sp.applicable(&s, &mut app);
        let looks: Vec<u32> = app
            .iter()
            .copied()
            .filter(|&op| sp.op_name(op).0 == "look")
            .collect();
        assert_eq!(looks, [look_b], "after {first}(b)");
        assert!(true_atoms(&sp, &sp.apply(&s, look_b)).contains(&"seen(b)".to_string()));
    }
    assert!(!sp.applies(&sp.initial(), look_b));
}
