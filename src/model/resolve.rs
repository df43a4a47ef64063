//! Names as PDDL compares them: ASCII case-insensitively. As a model is read, every reference
//! written in another case than the one declaration it matches is rewritten to the declared
//! spelling ([`resolve_names`]), so the checks, the planner, the validator and the export — which
//! all compare names exactly — read `At(x)` as the declared `at(x)`. A reference is rewritten
//! only when exactly one declaration matches it; two declarations of one namespace that differ
//! only in case are left as written, for the checks to report (case-clash).
//!
//! The namespaces are PDDL's: predicates (derived ones included), functions (with the implicit
//! `total-cost`), objects and constants (one namespace), and per action, derived rule or goal
//! formula its variables (parameters and quantified variables). An argument of an action or rule
//! is, in this order: a variable in scope or a constant written exactly; left as written when it
//! names a type ignoring case (Table I reads `at(Ball, r)` with the type `BALL` as a type used as
//! a parameter); the variable (innermost first) matching it ignoring case; the constant or object
//! matching it ignoring case. Types are not resolved: the model writes them in upper case (Table
//! I's Wrong Type Form), and a type written in another case is an undefined type whose message
//! names the declared one.

use super::formula::{Cost, Effect, Formula};
use super::{Literal, Model, EQUALITY};
use std::collections::hash_map::Entry;
use std::collections::{HashMap, HashSet};

/// The declarations of one namespace by lower-case spelling; `None` when two spellings share one.
struct Names(HashMap<String, Option<String>>);

impl Names {
    fn new<'a>(names: impl Iterator<Item = &'a str>) -> Names {
        let mut map: HashMap<String, Option<String>> = HashMap::new();
        for n in names {
            match map.entry(n.to_ascii_lowercase()) {
                Entry::Vacant(v) => {
                    v.insert(Some(n.to_string()));
                }
                Entry::Occupied(mut o) => {
                    if o.get().as_deref() != Some(n) {
                        o.insert(None);
                    }
                }
            }
        }
        Names(map)
    }

    /// The declared spelling matching `name` ignoring case, when exactly one does.
    fn get(&self, name: &str) -> Option<&str> {
        self.0
            .get(&name.to_ascii_lowercase())
            .and_then(|d| d.as_deref())
    }

    fn is_exact(&self, name: &str) -> bool {
        self.get(name) == Some(name)
    }

    fn resolve(&self, name: &mut String) {
        if let Some(d) = self.get(name) {
            if d != name {
                *name = d.to_string();
            }
        }
    }
}

struct Resolver {
    predicates: Names,
    functions: Names,
    objects: Names,
    /// Declared types, lower case.
    types: HashSet<String>,
}

/// Rewrites every reference of the model to the spelling of the one declaration it matches
/// ignoring case (see the module doc for the order inside actions).
pub fn resolve_names(m: &mut Model) {
    let r = Resolver {
        predicates: Names::new(m.predicates.iter().map(|p| p.name.as_str())),
        functions: Names::new(
            m.functions
                .iter()
                .map(|f| f.name.as_str())
                .chain(["total-cost"]),
        ),
        objects: Names::new(
            m.constants
                .iter()
                .chain(&m.problem.objects)
                .map(|o| o.name.as_str()),
        ),
        types: m
            .types
            .iter()
            .map(|t| t.name.to_ascii_lowercase())
            .collect(),
    };
    let mut scope: Vec<String> = Vec::new();
    for a in &mut m.actions {
        scope.clear();
        scope.extend(a.params.iter().map(|p| p.name.clone()));
        for l in a.preconditions.iter_mut().chain(&mut a.effects) {
            r.lifted(l, &scope);
        }
        for f in &mut a.precondition_formulas {
            r.formula(f, &mut scope, true);
        }
        for e in &mut a.compound_effects {
            r.effect(e, &mut scope);
        }
        if let Some(Cost::Term { function, args }) = &mut a.cost {
            r.functions.resolve(function);
            for arg in args {
                r.lifted_arg(arg, &scope);
            }
        }
    }
    for d in &mut m.derived {
        r.predicates.resolve(&mut d.name);
        scope.clear();
        scope.extend(d.params.iter().map(|p| p.name.clone()));
        r.formula(&mut d.formula, &mut scope, true);
    }
    for l in m.problem.init.iter_mut().chain(&mut m.problem.goal) {
        r.ground(l);
    }
    for f in &mut m.problem.goal_formulas {
        scope.clear();
        r.formula(f, &mut scope, false);
    }
    for n in &mut m.problem.numeric_init {
        r.functions.resolve(&mut n.function);
        for arg in &mut n.args {
            r.objects.resolve(arg);
        }
    }
}

impl Resolver {
    fn predicate(&self, l: &mut Literal) {
        if l.predicate != EQUALITY {
            self.predicates.resolve(&mut l.predicate);
        }
    }

    /// A literal of the initial state or the goal: objects and constants.
    fn ground(&self, l: &mut Literal) {
        self.predicate(l);
        for a in &mut l.args {
            self.objects.resolve(a);
        }
    }

    /// A literal of an action or rule, `scope` its variables (innermost last).
    fn lifted(&self, l: &mut Literal, scope: &[String]) {
        self.predicate(l);
        for a in &mut l.args {
            self.lifted_arg(a, scope);
        }
    }

    fn lifted_arg(&self, a: &mut String, scope: &[String]) {
        if scope.iter().any(|v| v == a) || self.objects.is_exact(a) {
            return;
        }
        if self.types.contains(&a.to_ascii_lowercase()) {
            return;
        }
        match scope.iter().rev().find(|v| v.eq_ignore_ascii_case(a)) {
            Some(v) => *a = v.clone(),
            None => self.objects.resolve(a),
        }
    }

    /// A goal formula's argument: its variables, then objects and constants.
    fn goal_arg(&self, a: &mut String, scope: &[String]) {
        if scope.iter().any(|v| v == a) || self.objects.is_exact(a) {
            return;
        }
        match scope.iter().rev().find(|v| v.eq_ignore_ascii_case(a)) {
            Some(v) => *a = v.clone(),
            None => self.objects.resolve(a),
        }
    }

    /// `lifted`: inside an action or rule (else the goal).
    fn formula(&self, f: &mut Formula, scope: &mut Vec<String>, lifted: bool) {
        match f {
            Formula::Lit(l) => {
                self.predicate(l);
                for a in &mut l.args {
                    if lifted {
                        self.lifted_arg(a, scope);
                    } else {
                        self.goal_arg(a, scope);
                    }
                }
            }
            Formula::And(v) | Formula::Or(v) => {
                v.iter_mut().for_each(|g| self.formula(g, scope, lifted))
            }
            Formula::Not(g) => self.formula(g, scope, lifted),
            Formula::Imply(a, b) => {
                self.formula(a, scope, lifted);
                self.formula(b, scope, lifted);
            }
            Formula::Exists(ps, g) | Formula::Forall(ps, g) => {
                let n = scope.len();
                scope.extend(ps.iter().map(|p| p.name.clone()));
                self.formula(g, scope, lifted);
                scope.truncate(n);
            }
        }
    }

    fn effect(&self, e: &mut Effect, scope: &mut Vec<String>) {
        match e {
            Effect::Lit(l) => self.lifted(l, scope),
            Effect::And(v) => v.iter_mut().for_each(|x| self.effect(x, scope)),
            Effect::Forall(ps, x) => {
                let n = scope.len();
                scope.extend(ps.iter().map(|p| p.name.clone()));
                self.effect(x, scope);
                scope.truncate(n);
            }
            Effect::When(c, x) => {
                self.formula(c, scope, true);
                self.effect(x, scope);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::{read_model, to_json_string};

    fn resolved(text: &str) -> String {
        let out = read_model(text);
        assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
        to_json_string(&out.model.unwrap())
    }

    #[test]
    fn references_take_the_declared_spelling() {
        let json = resolved(
            r#"{"domain": "d", "types": ["ROOM", "BALL"], "constants": ["Home: ROOM"],
            "predicates": ["at(b: BALL, r: ROOM)", "atRobby(r: ROOM)", "safe(r: ROOM)"],
            "functions": ["dist(a: ROOM, b: ROOM)"],
            "derived": [{"signature": "Safe(r: ROOM)", "formula": "forall(b: BALL): not AT(b, R)"}],
            "actions": [{"signature": "move(from: ROOM, to: ROOM)",
              "preconditions": ["ATROBBY(From)", "exists(x: BALL): At(X, To)", "Safe(home)"],
              "effects": ["not atrobby(FROM)", "atRobby(to)"], "cost": "Dist(FROM, To)"}],
            "problem": {"name": "p", "objects": ["Rooma: ROOM", "b1: BALL"],
              "init": ["atrobby(rooma)", "AT(B1, ROOMA)", "DIST(rooma, HOME) = 2"],
              "goal": ["at(b1, home)", "exists(y: ROOM): AT(b1, Y)"]}}"#,
        );
        for want in [
            r#""formula": "forall(b: BALL): not at(b, r)""#,
            r#""signature": "safe(r: ROOM)""#,
            r#""atRobby(from)""#,
            r#""exists(x: BALL): at(x, to)""#,
            r#""safe(Home)""#,
            r#""not atRobby(from)""#,
            r#""cost": "dist(from, to)""#,
            r#""atRobby(Rooma)""#,
            r#""at(b1, Rooma)""#,
            r#""dist(Rooma, Home) = 2""#,
            r#""at(b1, Home)""#,
            r#""exists(y: ROOM): at(b1, y)""#,
        ] {
            assert!(json.contains(want), "{want} not in {json}");
        }
    }

    #[test]
    fn a_type_name_or_an_ambiguous_name_stays_as_written() {
        let json = resolved(
            r#"{"domain": "d", "types": ["ROOM"],
            "predicates": ["ab(r: ROOM)", "AB(r: ROOM)", "q(r: ROOM)"],
            "actions": [{"signature": "go(room: ROOM, X: ROOM, x: ROOM)",
              "preconditions": ["q(Room)", "Ab(room)", "q(X)"], "effects": ["not q(room)"]}],
            "problem": {"name": "p", "objects": ["a: ROOM"], "init": [], "goal": ["q(a)"]}}"#,
        );
        for want in [r#""q(Room)""#, r#""Ab(room)""#, r#""q(X)""#] {
            assert!(json.contains(want), "{want} not in {json}");
        }
    }
}
