//! The validator's derived-predicate evaluation (`derive`) on small hand models, and
//! cross-checked against the straightforward enumeration it replaced (`World::close_naive`) on
//! random rules and states.

use super::{Fact, World};
use crate::model::formula::{Derived, Formula};
use crate::model::{Literal, Model, Param};
use crate::pddl::{import, Source};
use crate::plan::guard::Guard;
use crate::plan::limits::Limits;
use rustc_hash::FxHashSet as HashSet;
use std::collections::BTreeSet;
use std::time::Instant;

fn model(domain: &str, problem: &str) -> Model {
    let d = Source::new("domain.pddl", domain);
    let p = Source::new("problem.pddl", problem);
    match import(&d, Some(&p)) {
        Ok(i) => i.model,
        Err(e) => panic!("the test model does not parse: {e}"),
    }
}

fn initial(m: &Model) -> HashSet<Fact<'_>> {
    m.problem
        .init
        .iter()
        .filter(|l| !l.negated)
        .map(|l| {
            (
                l.predicate.as_str(),
                l.args.iter().map(String::as_str).collect(),
            )
        })
        .collect()
}

fn text(s: &HashSet<Fact>) -> BTreeSet<String> {
    s.iter()
        .map(|(p, a)| format!("{p}({})", a.join(",")))
        .collect()
}

/// The facts of `state` closed under the rules, by the new evaluation and by the old one.
fn both(m: &Model, state: &HashSet<Fact>) -> (BTreeSet<String>, BTreeSet<String>) {
    let w = match World::new(m) {
        Ok(w) => w,
        Err(e) => panic!("not stratified: {e}"),
    };
    let limits = Limits::default();
    let guard = Guard::new(&limits, Instant::now());
    let new = w.close(state, &guard).map(|s| text(&s));
    let old = w.close_naive(state, &guard).map(|s| text(&s));
    match (new, old) {
        (Ok(n), Ok(o)) => (n, o),
        _ => panic!("no limit was set, yet the evaluation stopped"),
    }
}

/// The derived facts of the problem's initial state (checked against the old evaluation).
fn derived(domain: &str, problem: &str) -> Vec<String> {
    let m = model(domain, problem);
    let state = initial(&m);
    let (new, old) = both(&m, &state);
    assert_eq!(new, old, "the new evaluation disagrees with the old one");
    let basic = text(&state);
    new.difference(&basic).cloned().collect()
}

const BLOCKS: &str = "(define (domain b) (:requirements :adl :derived-predicates)
  (:types block room)
  (:predicates (on ?x ?y - block) (above ?x ?y - block) (covered ?x - block) (clear ?x - block)
     (blocked ?r - room) (free ?r - room) (link ?r ?s - room) (reach ?r - room) (start ?r - room)
     (two-up ?x ?z - block) (loose ?x - block) (same ?x ?y - block) (settled ?x - block))
  DERIVED)";

fn blocks(derived_rules: &str) -> String {
    BLOCKS.replace("DERIVED", derived_rules)
}

const TOWER: &str = "(define (problem t) (:domain b)
  (:objects a b c d e - block r1 r2 r3 r4 - room)
  (:init (on a b) (on b c) (on c d) (on d e)
         (link r1 r2) (link r2 r3) (link r3 r4) (start r1) (blocked r3))
  (:goal (and)))";

#[test]
fn a_recursive_rule_reaches_its_transitive_closure() {
    let rules = "(:derived (above ?x ?y - block)
        (or (on ?x ?y) (exists (?z - block) (and (on ?x ?z) (above ?z ?y)))))";
    let got = derived(&blocks(rules), TOWER);
    assert_eq!(got.len(), 10, "{got:?}");
    assert!(got.contains(&"above(a,e)".to_string()));
    assert!(!got.contains(&"above(e,a)".to_string()));
}

#[test]
fn negation_reads_a_lower_stratum_once_it_is_complete() {
    // `free` (not `blocked`) is a lower stratum of `reach`, which recurses through it.
    let rules = "(:derived (free ?r - room) (not (blocked ?r)))
      (:derived (reach ?r - room)
        (and (free ?r) (or (start ?r) (exists (?s - room) (and (reach ?s) (link ?s ?r))))))";
    let got = derived(&blocks(rules), TOWER);
    let reach: Vec<&String> = got.iter().filter(|f| f.starts_with("reach")).collect();
    assert_eq!(reach, ["reach(r1)", "reach(r2)"]);
    assert_eq!(got.iter().filter(|f| f.starts_with("free")).count(), 3);
}

#[test]
fn an_existential_rule_and_a_rule_whose_body_needs_a_join() {
    let rules = "(:derived (covered ?x - block) (exists (?y - block) (on ?y ?x)))
      (:derived (two-up ?x ?z - block) (exists (?y - block) (and (on ?y ?z) (on ?x ?y))))";
    let got = derived(&blocks(rules), TOWER);
    let covered = ["covered(b)", "covered(c)", "covered(d)", "covered(e)"];
    let two = ["two-up(a,c)", "two-up(b,d)", "two-up(c,e)"];
    let want: Vec<String> = covered.iter().chain(&two).map(|s| s.to_string()).collect();
    assert_eq!(got, want);
}

#[test]
fn a_branch_of_an_or_that_leaves_a_parameter_free_holds_for_all_its_objects() {
    // `loose(x)` holds for every block once block `e` is clear, whatever x is; and `same` binds
    // its second parameter through the equality.
    let rules = "(:derived (clear ?x - block) (not (exists (?y - block) (on ?y ?x))))
      (:derived (loose ?x - block) (or (on ?x a) (clear a)))
      (:derived (same ?x ?y - block) (and (on ?x b) (= ?y ?x)))";
    let got = derived(&blocks(rules), TOWER);
    assert_eq!(got.iter().filter(|f| f.starts_with("loose")).count(), 5);
    assert!(got.contains(&"same(a,a)".to_string()));
    assert_eq!(got.iter().filter(|f| f.starts_with("same")).count(), 1);
}

#[test]
fn recursion_through_forall_takes_the_least_fixpoint() {
    // `settled(x)`: everything x stands on is settled. Below the tower it holds at once and climbs;
    // the cycle p <-> q never settles (least fixpoint), though assuming it would be consistent.
    let rules = "(:derived (settled ?x - block)
        (forall (?y - block) (imply (on ?x ?y) (settled ?y))))";
    let problem = TOWER
        .replace("e - block", "e p q - block")
        .replace("(start r1)", "(start r1) (on p q) (on q p)");
    let got = derived(&blocks(rules), &problem);
    let want = [
        "settled(a)",
        "settled(b)",
        "settled(c)",
        "settled(d)",
        "settled(e)",
    ];
    assert_eq!(got, want);
}

#[test]
fn an_exists_over_a_type_without_objects_is_false() {
    let domain = "(define (domain e) (:requirements :adl :derived-predicates)
      (:types thing ghost)
      (:predicates (p ?x - thing) (q ?x - thing))
      (:derived (q ?x - thing) (or (p ?x) (exists (?g - ghost) (or (p ?x) (not (p ?x)))))))";
    let problem =
        "(define (problem e) (:domain e) (:objects a b - thing) (:init (p a)) (:goal (and)))";
    assert_eq!(derived(domain, problem), ["q(a)"]);
}

// ---- the cross-check on random rules and states ----

/// Base predicates `p/1`, `q/2`, `s/0`; derived `d0/1`, `d1/2`, `d2/0`, `d3/1` in two pairs (a
/// rule reads a derived predicate of its own pair or a lower one, negated only of a lower one, so
/// every set of rules is stratified).
const DERIVED: [(&str, usize); 4] = [("d0", 1), ("d1", 2), ("d2", 0), ("d3", 1)];
const BASE: [(&str, usize); 3] = [("p", 1), ("q", 2), ("s", 0)];
const VARS: [&str; 4] = ["x", "y", "z", "w"];
/// As the importer names them.
const TYPES: [&str; 4] = ["T", "U", "OBJECT", "OBJECT"];

struct Gen {
    rng: fastrand::Rng,
}

impl Gen {
    fn pick<'a>(&mut self, v: &[&'a str]) -> &'a str {
        v[self.rng.usize(..v.len())]
    }
    /// One type, now and then two (`either`).
    fn param(&mut self, name: &str) -> Param {
        let mut p = Param::new(name, self.pick(&TYPES));
        if self.rng.u8(..8) == 0 {
            p.types.push(self.pick(&TYPES).to_string());
        }
        p
    }
    fn literal(&mut self, scope: &[String], rule: usize, positive: bool) -> Formula {
        let mut names: Vec<&str> = scope.iter().map(String::as_str).collect();
        // `zz` names no object but is in states; `v` is a variable no quantifier binds.
        names.extend(["k", "a", "zz", "v"][..self.rng.usize(2..5)].iter());
        let negated = self.rng.u8(..4) == 0;
        let (pred, arity) = match self.rng.u8(..10) {
            0 => ("=", if self.rng.u8(..8) == 0 { 1 } else { 2 }),
            1..=4 => BASE[self.rng.usize(..BASE.len())],
            // A derived predicate of its own pair (mutual recursion) or lower when read
            // positively, of a lower pair when negated.
            _ => {
                let pair = rule / 2 * 2;
                let top = if positive == negated { pair } else { pair + 2 };
                if top == 0 {
                    BASE[0]
                } else {
                    DERIVED[self.rng.usize(..top)]
                }
            }
        };
        let args = (0..arity).map(|_| self.pick(&names).to_string()).collect();
        Formula::Lit(Literal {
            negated,
            predicate: pred.to_string(),
            args,
        })
    }
    /// A formula over the variables in scope; `positive`: under an even number of negations.
    fn formula(
        &mut self,
        scope: &mut Vec<String>,
        rule: usize,
        positive: bool,
        depth: u32,
    ) -> Formula {
        if depth == 0 {
            return self.literal(scope, rule, positive);
        }
        let sub = |g: &mut Gen, scope: &mut Vec<String>, pos: bool| {
            g.formula(scope, rule, pos, depth - 1)
        };
        match self.rng.u8(..9) {
            0 | 1 => self.literal(scope, rule, positive),
            2 | 3 => {
                let n = self.rng.usize(1..4);
                Formula::And((0..n).map(|_| sub(self, scope, positive)).collect())
            }
            4 => {
                let n = self.rng.usize(1..4);
                Formula::Or((0..n).map(|_| sub(self, scope, positive)).collect())
            }
            5 => Formula::Not(Box::new(sub(self, scope, !positive))),
            6 => {
                let a = sub(self, scope, !positive);
                Formula::Imply(Box::new(a), Box::new(sub(self, scope, positive)))
            }
            q => {
                let v = self.pick(&VARS);
                scope.push(v.to_string());
                let body = Box::new(sub(self, scope, positive));
                scope.pop();
                let ps = vec![self.param(v)];
                if q == 7 {
                    Formula::Exists(ps, body)
                } else {
                    Formula::Forall(ps, body)
                }
            }
        }
    }
    /// Half of the rules recurse through a chain (`q(x, z)` and a derived atom of the rule's own
    /// pair read at `z`), so that the fixpoint takes several rounds.
    fn rules(&mut self) -> Vec<Derived> {
        let mut rules = Vec::new();
        for (i, &(name, arity)) in DERIVED.iter().enumerate() {
            for _ in 0..self.rng.usize(1..3) {
                // Now and then a head that names a variable twice (the later one is read).
                let mut names = VARS[..arity].to_vec();
                if arity == 2 && self.rng.u8(..8) == 0 {
                    names[0] = names[1];
                }
                let params: Vec<Param> = names.iter().map(|v| self.param(v)).collect();
                let mut scope: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
                let depth = self.rng.u32(1..5);
                let mut formula = self.formula(&mut scope, i, true, depth);
                if arity > 0 && self.rng.bool() {
                    formula = self.chain(formula, &mut scope, i);
                }
                rules.push(Derived {
                    name: name.to_string(),
                    params,
                    formula,
                });
            }
        }
        rules
    }
    fn chain(&mut self, base: Formula, scope: &mut Vec<String>, rule: usize) -> Formula {
        let lit = |p: &str, args: Vec<String>| {
            Formula::Lit(Literal {
                negated: false,
                predicate: p.to_string(),
                args,
            })
        };
        let from = scope.first().cloned().unwrap_or_else(|| "k".to_string());
        let base = match self.rng.u8(..3) {
            0 => lit("p", vec![from.clone()]),
            1 => lit(
                "q",
                vec![from.clone(), self.pick(&["x", "y", "k"]).to_string()],
            ),
            _ => base,
        };
        scope.push("z".to_string());
        let pair: Vec<(&str, usize)> = DERIVED[rule / 2 * 2..rule / 2 * 2 + 2]
            .iter()
            .copied()
            .filter(|(_, arity)| *arity > 0)
            .collect();
        let (pred, arity) = pair[self.rng.usize(..pair.len())];
        let mut args = vec!["z".to_string()];
        args.extend((1..arity).map(|_| self.pick(&["x", "y", "z", "k"]).to_string()));
        let mut step = vec![lit("q", vec![from, "z".to_string()]), lit(pred, args)];
        if self.rng.bool() {
            step.push(self.formula(scope, rule, true, 1));
        }
        scope.pop();
        self.rng.shuffle(&mut step);
        let z = Param::new("z", "OBJECT");
        let mut or = vec![base, Formula::Exists(vec![z], Box::new(Formula::And(step)))];
        self.rng.shuffle(&mut or);
        Formula::Or(or)
    }
    fn state<'m>(&mut self, objects: &[&'m str]) -> HashSet<Fact<'m>> {
        let mut s = HashSet::default();
        let preds = BASE.iter().chain(&DERIVED[..1]);
        for &(pred, arity) in preds {
            for _ in 0..self.rng.usize(..10) {
                let args: Vec<&str> = (0..arity).map(|_| self.pick(objects)).collect();
                s.insert((pred, args));
            }
        }
        s
    }
}

const RANDOM_DOMAIN: &str = "(define (domain r) (:requirements :adl :derived-predicates)
  (:types t u) (:constants k - t)
  (:predicates (p ?a) (q ?a ?b) (s) (d0 ?a) (d1 ?a ?b) (d2) (d3 ?a)))";
const RANDOM_PROBLEM: &str =
    "(define (problem r) (:domain r) (:objects a b - t c - u e) (:init) (:goal (and)))";

#[test]
fn the_new_evaluation_agrees_with_the_old_enumeration_on_random_rules_and_states() {
    let base = model(RANDOM_DOMAIN, RANDOM_PROBLEM);
    // `zz` is no object: a fact with it is in the state but no variable takes it.
    let objects = ["a", "b", "c", "e", "k", "zz"];
    let mut g = Gen {
        rng: fastrand::Rng::with_seed(0x5eed),
    };
    let mut derived_any = 0;
    for case in 0..1000 {
        let mut m = base.clone();
        m.derived = g.rules();
        let state = g.state(&objects);
        let (new, old) = both(&m, &state);
        let rules: Vec<String> = m
            .derived
            .iter()
            .map(|d| format!("{}{:?} := {}", d.name, d.params, d.formula))
            .collect();
        assert_eq!(
            new,
            old,
            "case {case}: rules {rules:#?}\nstate {:?}",
            text(&state)
        );
        derived_any += usize::from(new.len() > state.len());
    }
    assert!(
        derived_any > 100,
        "too few cases derive anything ({derived_any})"
    );
}

/// A step naming no object or an object of the wrong type fails the same way on both paths: the
/// STRIPS fast path and the formulas share the simulation's step prologue.
#[test]
fn both_simulations_fail_a_step_with_a_bad_argument_alike() {
    let domain = |pre: &str| {
        format!(
            "(define (domain d) (:requirements :typing :disjunctive-preconditions) (:types a b)
               (:predicates (p ?x - a) (q ?x - a))
               (:action go :parameters (?x - a) :precondition {pre} :effect (q ?x)))"
        )
    };
    let problem =
        "(define (problem t) (:domain d) (:objects x - a y - b) (:init (p x)) (:goal (q x)))";
    let strips = model(&domain("(p ?x)"), problem);
    let beyond = model(&domain("(or (p ?x) (q ?x))"), problem);
    assert!(strips.is_strips() && !beyond.is_strips());
    for (step, kind, message) in [
        (
            "(go z)",
            "unknown-object",
            "'z' is not an object of the problem nor a constant",
        ),
        (
            "(go y)",
            "wrong-type",
            "'y' is of type B, but parameter 'x' expects A",
        ),
    ] {
        let plan = crate::plan::parse_plan(step).unwrap();
        for m in [&strips, &beyond] {
            let v = crate::plan::validate(m, &plan);
            let f = v.failure.expect("the step fails");
            assert_eq!((f.step, f.kind.as_str()), (1, kind), "{step}");
            assert_eq!(f.message, message, "{step}");
            assert_eq!(f.path.as_deref(), Some("/actions/0/signature"));
        }
    }
}

#[test]
fn rules_through_their_own_negation_are_refused_naming_the_predicate() {
    let domain = "(define (domain n) (:requirements :derived-predicates)
      (:predicates (p ?x) (q ?x))
      (:derived (q ?x) (and (p ?x) (not (q ?x)))))";
    let problem = "(define (problem n) (:domain n) (:objects a) (:init (p a)) (:goal (q a)))";
    let m = model(domain, problem);
    let Err(e) = World::new(&m) else {
        panic!("the rules are not stratified")
    };
    assert_eq!(
        e.to_string(),
        "the derived predicate 'q' depends on its own negation (not stratified)"
    );
}
