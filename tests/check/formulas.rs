//! The checks inside formulas, effects beyond STRIPS and derived predicates: quantified variables
//! are in scope (not undeclared parameters, not undefined objects), shadowing is reported, the
//! reachability checks see conditional effects and derived predicates; and the imported-domain
//! rule: legal PDDL such as an object named like its type is a warning when imported.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::check::{check, repair};
use pddl_forge::diagnostic::{Code, Severity};
use pddl_forge::model::{read_model, Model};
use pddl_forge::pddl::{import, Source};

fn model(actions: &str, derived: &str, goal: &str) -> Model {
    let text = format!(
        r#"{{"domain": "d", "types": ["ROOM", "BALL"], "constants": [],
          "predicates": ["at(b: BALL, r: ROOM)", "at_robby(r: ROOM)", "moved(b: BALL)", "clear(r: ROOM)"],
          "derived": [{derived}], "actions": [{actions}],
          "problem": {{"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL"],
                      "init": ["at(b1, rooma)", "at_robby(rooma)"], "goal": [{goal}]}}}}"#
    );
    let out = read_model(&text);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    out.model.unwrap()
}

const MOVE: &str = r#"{"signature": "move(from: ROOM, to: ROOM)",
  "preconditions": ["at_robby(from)", "forall(b: BALL): imply(at(b, from), not moved(b))"],
  "effects": ["not at_robby(from)", "at_robby(to)",
              "forall(b: BALL): when(at(b, from)): and(not at(b, from), at(b, to), moved(b))"]}"#;

fn codes(m: &Model) -> Vec<(Code, String, Severity)> {
    check(m)
        .into_iter()
        .map(|d| (d.code, d.path, d.severity))
        .collect()
}

fn errors(m: &Model) -> Vec<(Code, String)> {
    codes(m)
        .into_iter()
        .filter(|c| c.2 == Severity::Error)
        .map(|c| (c.0, c.1))
        .collect()
}

#[test]
fn quantified_variables_are_in_scope_and_conditional_effects_reach_goals() {
    // `moved` is only produced inside a `when`; the goal `moved(b1)` is still reachable.
    let m = model(MOVE, "", r#""moved(b1)", "exists(r: ROOM): at(b1, r)""#);
    assert_eq!(errors(&m), vec![]);
}

#[test]
fn literals_inside_formulas_get_the_action_checks() {
    let bad = MOVE.replace(
        "imply(at(b, from), not moved(b))",
        "imply(at(x, from), not moved(from))",
    );
    let m = model(&bad, "", r#""moved(b1)""#);
    let e = errors(&m);
    assert!(
        e.contains(&(
            Code::UndeclaredParameter,
            "/actions/0/preconditions/1".into()
        )),
        "{e:?}"
    );
    assert!(
        e.contains(&(Code::WrongTypeUse, "/actions/0/preconditions/1".into())),
        "{e:?}"
    );
    let bad = MOVE.replace(
        "and(not at(b, from), at(b, to), moved(b))",
        "and(not at(b, from), at(b, to), gone(b))",
    );
    let e = errors(&model(&bad, "", r#""at(b1, roomb)""#));
    assert!(
        e.contains(&(Code::MissingPredicate, "/actions/0/effects/2".into())),
        "{e:?}"
    );
}

#[test]
fn a_quantified_variable_that_shadows_a_parameter_is_reported() {
    let bad = MOVE.replace("forall(b: BALL): imply", "forall(from: ROOM): imply");
    let e = errors(&model(&bad, "", r#""at(b1, roomb)""#));
    assert!(
        e.contains(&(
            Code::DuplicatedParameter,
            "/actions/0/preconditions/1".into()
        )),
        "{e:?}"
    );
    let bad = MOVE.replace("forall(b: BALL): imply", "forall(b: BALLS): imply");
    let e = errors(&model(&bad, "", r#""at(b1, roomb)""#));
    assert!(
        e.contains(&(Code::UndefinedType, "/actions/0/preconditions/1".into())),
        "{e:?}"
    );
}

#[test]
fn goal_formulas_know_their_variables_and_the_objects() {
    let m = model(MOVE, "", r#""forall(b: BALL): at(b, roomb)""#);
    assert_eq!(errors(&m), vec![]);
    // No empty-goal warning for a goal that is only a formula.
    assert!(!codes(&m).iter().any(|c| c.0 == Code::EmptyGoal));
    let m = model(MOVE, "", r#""forall(b: BALL): at(b, roomz)""#);
    assert_eq!(
        errors(&m),
        vec![(Code::UndefinedObject, "/problem/goal/0".into())]
    );
}

#[test]
fn derived_predicates_are_checked_and_count_as_produced() {
    let derived = r#"{"signature": "clear(r: ROOM)", "formula": "not exists(b: BALL): at(b, r)"}"#;
    let m = model(MOVE, derived, r#""clear(rooma)""#);
    assert_eq!(errors(&m), vec![]);
    let derived = r#"{"signature": "empty(r: ROOM)", "formula": "not exists(b: BALL): at(b, q)"}"#;
    let e = errors(&model(MOVE, derived, r#""at(b1, roomb)""#));
    assert!(
        e.contains(&(Code::MissingPredicate, "/derived/0/signature".into())),
        "{e:?}"
    );
    assert!(
        e.contains(&(Code::UndeclaredParameter, "/derived/0/formula".into())),
        "{e:?}"
    );
}

#[test]
fn an_object_named_like_its_type_is_a_warning_in_an_imported_domain_only() {
    let d = Source::new(
        "d.pddl",
        "(define (domain d) (:requirements :typing) (:types cart)
           (:predicates (ready ?c - cart)) (:action go :parameters (?c - cart) :precondition () :effect (ready ?c)))",
    );
    let p = Source::new(
        "p.pddl",
        "(define (problem p) (:domain d) (:objects cart - cart) (:init) (:goal (ready cart)))",
    );
    let imported = import(&d, Some(&p)).unwrap().model;
    let c = codes(&imported);
    assert!(
        c.contains(&(
            Code::WrongObjectName,
            "/problem/objects/0".into(),
            Severity::Warning
        )),
        "{c:?}"
    );
    assert!(!c.iter().any(|c| c.2 == Severity::Error), "{c:?}");
    // Not renamed by the repairs either: it is legal PDDL.
    assert!(repair(&imported).edits.is_empty());
    // Saved as JSON and read back (`import --out`, then `compile`), it is still the imported domain.
    let json = pddl_forge::model::to_json_string(&imported);
    assert!(json.contains(r#""origin": "pddl""#), "{json}");
    let saved = read_model(&json).model.unwrap();
    assert!(!codes(&saved).iter().any(|c| c.2 == Severity::Error));
    // The same model written as JSON by the LLM (no origin) keeps the paper's error.
    let json = json.replace(",\n  \"origin\": \"pddl\"", "");
    assert!(!json.contains("origin"), "{json}");
    let written = read_model(&json).model.unwrap();
    assert!(codes(&written).contains(&(
        Code::WrongObjectName,
        "/problem/objects/0".into(),
        Severity::Error
    )));
    // Its repair renames the object inside goal formulas too.
    let mut with_formula = written.clone();
    with_formula.problem.goal_formulas.push(
        pddl_forge::model::formula_syntax::parse_formula("or(ready(cart), not ready(cart))")
            .unwrap(),
    );
    let r = repair(&with_formula);
    assert_eq!(r.edits.len(), 1, "{:?}", r.edits);
    let goal = r.model.problem.goal_formulas[0].to_string();
    assert!(!goal.contains("(cart)"), "{goal}");
    assert!(check(&r.model)
        .iter()
        .all(|d| d.severity != Severity::Error));
}

/// A road map with a `road-length` cost: `drive` needs a value only where a road is.
fn roads(cost: &str, values: &str, extra_init: &str) -> Model {
    let text = format!(
        r#"{{"domain": "roads", "types": ["PLACE", "TRUCK"], "constants": ["depot: PLACE"],
          "predicates": ["at(t: TRUCK, p: PLACE)", "road(a: PLACE, b: PLACE)"],
          "functions": ["road-length(a: PLACE, b: PLACE)"],
          "actions": [{{"signature": "drive(t: TRUCK, from: PLACE, to: PLACE)",
             "preconditions": ["at(t, from)", "road(from, to)", "from != to"],
             "effects": ["not at(t, from)", "at(t, to)"], "cost": "{cost}"}}],
          "problem": {{"name": "p", "objects": ["a: PLACE", "b: PLACE", "c: PLACE", "t1: TRUCK"],
             "init": ["at(t1, a)", "road(a, b)", "road(b, c)", "road(c, c)"{extra_init}{values}],
             "goal": ["at(t1, c)"], "metric": "minimize(total-cost())"}}}}"#
    );
    let out = read_model(&text);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    out.model.unwrap()
}

const LENGTHS: &str = r#", "road-length(a, b) = 3", "road-length(b, c) = 4""#;

#[test]
fn a_cost_term_with_values_where_the_static_preconditions_allow_is_clean() {
    // road(c, c) is ruled out by `from != to`; pairs without a road need no value.
    let m = roads("road-length(from, to)", LENGTHS, "");
    assert_eq!(codes(&m), vec![]);
    // A constant is a valid argument too.
    let m = roads("road-length(from, depot)", "", "");
    let c = codes(&m);
    assert_eq!(
        c,
        vec![(
            Code::MissingFunctionValue,
            "/actions/0/cost".into(),
            Severity::Error
        )],
        "{c:?}"
    );
}

#[test]
fn cost_term_arguments_get_the_action_checks() {
    let e = errors(&roads("road-length(from, there)", LENGTHS, ""));
    assert_eq!(
        e,
        vec![(Code::UndeclaredParameter, "/actions/0/cost".into())]
    );
    let e = errors(&roads("road-length(from, a)", LENGTHS, ""));
    assert_eq!(
        e,
        vec![(Code::UndeclaredParameter, "/actions/0/cost".into())]
    );
    let d = check(&roads("road-length(t, to)", LENGTHS, ""));
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].code, Code::WrongTypeUse);
    assert!(
        d[0].message
            .contains("'t' of type 'TRUCK' is argument 1 where 'PLACE' is expected"),
        "{}",
        d[0].message
    );
    let e = errors(&roads("road-len(from, to)", LENGTHS, ""));
    assert_eq!(e, vec![(Code::UndefinedFunction, "/actions/0/cost".into())]);
    let e = errors(&roads("road-length(from, to, t)", LENGTHS, ""));
    assert_eq!(e, vec![(Code::FunctionMismatch, "/actions/0/cost".into())]);
}

#[test]
fn numeric_values_of_the_initial_state_are_checked() {
    // init holds 4 literals and the 2 good lengths, so the bad values are entries 6 to 9.
    let bad = format!(
        r#"{LENGTHS}, "road-length(a, z) = 3", "road-len(b, c) = 4", "road-length(a, t1) = 1", "road-length(a) = 2""#
    );
    let e = errors(&roads("road-length(from, to)", &bad, ""));
    assert_eq!(
        e,
        vec![
            (Code::UndefinedObject, "/problem/init/6".into()),
            (Code::UndefinedFunction, "/problem/init/7".into()),
            (Code::FunctionMismatch, "/problem/init/8".into()),
            (Code::FunctionMismatch, "/problem/init/9".into()),
        ]
    );
    // `total-cost` is implicit.
    let m = roads(
        "road-length(from, to)",
        &format!("{LENGTHS}, \"total-cost() = 0\""),
        "",
    );
    assert_eq!(codes(&m), vec![]);
}

#[test]
fn a_partly_missing_value_is_a_warning_naming_the_instance() {
    // A new road b -> a without a length: the other roads have one, so a warning.
    let m = roads("road-length(from, to)", LENGTHS, r#", "road(b, a)""#);
    let d = check(&m);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(
        (d[0].code, d[0].severity, d[0].path.as_str()),
        (
            Code::MissingFunctionValue,
            Severity::Warning,
            "/actions/0/cost"
        )
    );
    assert!(
        d[0].message.contains("'road-length(b, a)'") && d[0].message.contains("from = b, to = a"),
        "{}",
        d[0].message
    );
    // No value at all: an error for a model the LLM writes, a warning once imported.
    let mut m = roads("road-length(from, to)", "", "");
    assert_eq!(
        errors(&m),
        vec![(Code::MissingFunctionValue, "/actions/0/cost".into())]
    );
    m.origin.imported = true;
    assert_eq!(errors(&m), vec![]);
}

#[test]
fn cost_benchmarks_raise_no_cost_errors() {
    // Real domains with cost terms: elevators has values only within each lift's block (warnings
    // at most), barman, sokoban, data-network and spider numbers.
    for (dir, set) in [
        (util::benchmarks_dir(), "elevators"),
        (util::benchmarks_dir(), "barman"),
        (util::benchmarks_dir(), "sokoban"),
        (util::benchmarks_adl_dir(), "data-network-sat18"),
        (util::benchmarks_adl_dir(), "spider-sat18"),
    ] {
        let d = dir.join(set);
        let src = |f: &std::path::Path| Source::new(f.display().to_string(), util::read(f));
        let m = import(
            &src(&d.join("domain.pddl")),
            Some(&src(&d.join("p01.pddl"))),
        )
        .unwrap()
        .model;
        let mut json = pddl_forge::model::to_json_string(&m);
        json = json.replace(",\n  \"origin\": \"pddl\"", "");
        let written = read_model(&json).model.unwrap();
        let e = errors(&written);
        assert!(
            !e.iter().any(|(c, _)| matches!(
                c,
                Code::UndefinedFunction | Code::FunctionMismatch | Code::MissingFunctionValue
            )),
            "{set}: {e:?}"
        );
    }
}

/// `lost` is never produced, `sealed(rooma)` holds in init and is never deleted, no object is a BOX.
fn goal_model(goal: &str) -> Model {
    let text = format!(
        r#"{{"domain": "d", "types": ["ROOM", "BALL", "BOX"],
          "predicates": ["at(b: BALL, r: ROOM)", "at_robby(r: ROOM)", "moved(b: BALL)", "clear(r: ROOM)",
                         "lost(b: BALL)", "sealed(r: ROOM)", "packed(x: BOX)"],
          "derived": [{{"signature": "clear(r: ROOM)", "formula": "not exists(b: BALL): at(b, r)"}}],
          "actions": [{MOVE}, {{"signature": "check(r: ROOM, b: BALL)",
             "preconditions": ["sealed(r)", "lost(b)", "packed_or_not(r)"], "effects": ["moved(b)"]}}],
          "problem": {{"name": "p", "objects": ["rooma: ROOM", "roomb: ROOM", "b1: BALL"],
                      "init": ["at(b1, rooma)", "at_robby(rooma)", "sealed(rooma)"], "goal": [{goal}]}}}}"#
    )
    .replace(r#", "packed_or_not(r)""#, "");
    let out = read_model(&text);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    out.model.unwrap()
}

fn unreachable(goal: &str) -> Vec<String> {
    check(&goal_model(goal))
        .into_iter()
        .filter(|d| d.code == Code::UnreachableGoalPredicate)
        .map(|d| format!("{} {}", d.path, d.message))
        .collect()
}

#[test]
fn an_unreachable_goal_predicate_inside_a_formula_is_found_when_the_formula_needs_it() {
    for (goal, culprit) in [
        (r#""forall(b: BALL): lost(b)""#, "'lost'"),
        (r#""exists(b: BALL): and(at(b, roomb), lost(b))""#, "'lost'"),
        (r#""or(lost(b1), exists(b: BALL): lost(b))""#, "'lost'"),
        (r#""and(at(b1, roomb), not sealed(rooma))""#, "'not sealed'"),
        (r#""not(or(at(b1, roomb), not lost(b1)))""#, "'lost'"),
        // not(imply(a, b)) is and(a, not b).
        (r#""not(imply(at(b1, roomb), not lost(b1)))""#, "'lost'"),
        (r#""or(lost(b1), rooma == roomb)""#, "'lost'"),
    ] {
        let u = unreachable(goal);
        assert_eq!(u.len(), 1, "{goal}: {u:?}");
        assert!(u[0].starts_with("/problem/goal/0 "), "{goal}: {u:?}");
        assert!(u[0].contains(culprit), "{goal}: {u:?}");
    }
    // Entries are reported where they are: after a plain literal the formula is entry 1.
    let u = unreachable(r#""at(b1, roomb)", "forall(b: BALL): lost(b)""#);
    assert_eq!(u.len(), 1, "{u:?}");
    assert!(u[0].starts_with("/problem/goal/1 "), "{u:?}");
}

#[test]
fn a_goal_formula_that_can_hold_another_way_is_not_reported() {
    for goal in [
        // Another disjunct can hold.
        r#""or(lost(b1), at(b1, roomb))""#,
        // imply(a, b) holds when a is false: `at` can be deleted.
        r#""imply(at(b1, rooma), lost(b1))""#,
        // Produced by a conditional effect inside forall; by a derived rule.
        r#""forall(b: BALL): moved(b)""#,
        r#""and(clear(rooma), not clear(roomb))""#,
        // Never produced, but an initial fact matches.
        r#""exists(r: ROOM): sealed(r)""#,
        r#""forall(r: ROOM): or(sealed(r), at_robby(r))""#,
        // Never deleted, but the variable can take a room where it is false.
        r#""exists(r: ROOM): not sealed(r)""#,
        // No BOX exists: forall holds vacuously; an empty exists is not a predicate's fault.
        r#""forall(x: BOX): packed(x)""#,
        r#""exists(x: BOX): packed(x)""#,
        // A negated impossible literal is trivially true.
        r#""not lost(b1)""#,
        r#""not(and(lost(b1), at(b1, roomb)))""#,
    ] {
        assert_eq!(unreachable(goal), Vec::<String>::new(), "{goal}");
    }
}
