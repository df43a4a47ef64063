//! Fuzz target: the syntax beyond STRIPS, one entry at a time. Each reader (formula, effect, cost,
//! numeric value) prints back what it read as text it reads the same; and the text put in every
//! place of a small model (precondition, effect, cost, derived body, init, goal) never panics the
//! reader, the checks, the compiler or the importer reading back what was compiled.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pddl_forge::model::formula_syntax::{
    parse_cost, parse_effect, parse_formula, parse_numeric_fact,
};
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(f) = parse_formula(text) {
        let again = parse_formula(&f.to_string());
        assert_eq!(again.as_ref().ok(), Some(&f), "formula {f}");
    }
    if let Ok(e) = parse_effect(text) {
        let again = parse_effect(&e.to_string());
        assert_eq!(again.as_ref().ok(), Some(&e), "effect {e}");
    }
    if let Ok(c) = parse_cost(text) {
        let again = parse_cost(&c.to_string());
        assert_eq!(again.as_ref().ok(), Some(&c), "cost {c}");
    }
    if let Ok(n) = parse_numeric_fact(text) {
        let again = parse_numeric_fact(&n.to_string());
        assert_eq!(again.as_ref().ok(), Some(&n), "numeric value {n}");
    }
    let Ok(s) = serde_json::to_string(text) else {
        return;
    };
    let json = format!(
        r#"{{"domain": "d", "types": ["ROOM", "BALL"], "constants": ["hall: ROOM"],
        "predicates": ["at(b: BALL, r: ROOM)", "in(b: BALL)", "at_robby(r: ROOM)", "empty(r: ROOM)"],
        "functions": ["distance(from: ROOM, to: ROOM)"],
        "derived": [{{"signature": "empty(r: ROOM)", "formula": {s}}}],
        "actions": [{{"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)", {s}],
                      "effects": ["at_robby(to)", {s}], "cost": {s}}}],
        "problem": {{"name": "p", "objects": ["rooma: ROOM", "b1: BALL"],
                     "init": ["at_robby(rooma)", {s}], "goal": [{s}], "metric": "minimize(total-cost())"}}}}"#
    );
    let out = pddl_forge::model::read_model(&json);
    if let Some(m) = out.model {
        let _ = pddl_forge::check::check(&m);
        let d = Source::new("domain.pddl", compile_domain(&m));
        let p = Source::new("problem.pddl", compile_problem(&m));
        let _ = import(&d, Some(&p));
    }
});
