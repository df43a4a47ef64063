//! Property tests for the model's syntax beyond STRIPS: formulas, effects, derived predicates,
//! costs and numeric facts survive write-then-read, and the readers never panic on any text.
#![allow(clippy::unwrap_used)]

use pddl_forge::model::formula::{Cost, Derived, Effect, Formula, FunctionDecl, NumericFact};
use pddl_forge::model::{read_model, to_json_string, Action, Literal, Model, Param, Problem};
use proptest::prelude::*;

const KEYWORDS: &[&str] = &[
    "not", "and", "or", "imply", "exists", "forall", "when", "minimize",
];

fn ident() -> impl Strategy<Value = String> {
    "[a-z][a-z0-9_-]{0,6}".prop_filter("not a keyword", |s| !KEYWORDS.contains(&s.as_str()))
}
fn type_name() -> impl Strategy<Value = String> {
    "[A-Z][A-Z0-9_]{0,5}"
}
fn param() -> impl Strategy<Value = Param> {
    (ident(), prop::collection::vec(type_name(), 0..3))
        .prop_map(|(name, types)| Param { name, types })
}
fn params1() -> impl Strategy<Value = Vec<Param>> {
    prop::collection::vec(param(), 1..3)
}
fn literal() -> impl Strategy<Value = Literal> {
    prop_oneof![
        (any::<bool>(), ident(), prop::collection::vec(ident(), 0..3)).prop_map(
            |(negated, predicate, args)| Literal {
                negated,
                predicate,
                args
            }
        ),
        (any::<bool>(), ident(), ident()).prop_map(|(negated, a, b)| Literal {
            negated,
            predicate: "=".into(),
            args: vec![a, b]
        }),
    ]
}

/// Formulas in canonical form: `Not` never wraps a literal or another `Not`.
fn formula() -> impl Strategy<Value = Formula> {
    let leaf = literal().prop_map(Formula::Lit);
    leaf.prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..3).prop_map(Formula::And),
            prop::collection::vec(inner.clone(), 0..3).prop_map(Formula::Or),
            // `negate` keeps the canonical form (a literal flips, `not(not(f))` is `f`).
            inner.clone().prop_map(Formula::negate),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::Imply(Box::new(a), Box::new(b))),
            (params1(), inner.clone()).prop_map(|(p, f)| Formula::Exists(p, Box::new(f))),
            (params1(), inner).prop_map(|(p, f)| Formula::Forall(p, Box::new(f))),
        ]
    })
}

fn effect() -> impl Strategy<Value = Effect> {
    let leaf = literal().prop_map(Effect::Lit);
    leaf.prop_recursive(3, 16, 3, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..3).prop_map(Effect::And),
            (params1(), inner.clone()).prop_map(|(p, e)| Effect::Forall(p, Box::new(e))),
            (formula(), inner).prop_map(|(c, e)| Effect::When(c, Box::new(e))),
        ]
    })
}

/// A non-literal entry (what `Model::adl` holds: plain literals live in the STRIPS lists).
fn compound_formula() -> impl Strategy<Value = Formula> {
    formula().prop_filter("compound", |f| !matches!(f, Formula::Lit(_)))
}
fn compound_effect() -> impl Strategy<Value = Effect> {
    effect().prop_filter("compound", |e| !matches!(e, Effect::Lit(_)))
}
fn cost() -> impl Strategy<Value = Cost> {
    prop_oneof![
        any::<u64>().prop_map(Cost::Number),
        (ident(), prop::collection::vec(ident(), 0..3))
            .prop_map(|(function, args)| Cost::Term { function, args }),
    ]
}

fn model() -> impl Strategy<Value = Model> {
    let action = (
        ident(),
        prop::collection::vec(param(), 0..3),
        prop::collection::vec(literal(), 0..3),
        prop::collection::vec(literal(), 0..3),
        prop::collection::vec(compound_formula(), 0..2),
        prop::collection::vec(compound_effect(), 0..2),
        prop::option::of(cost()),
    );
    let derived = (ident(), prop::collection::vec(param(), 0..3), formula()).prop_map(
        |(name, params, formula)| Derived {
            name,
            params,
            formula,
        },
    );
    let function = (ident(), prop::collection::vec(param(), 0..3))
        .prop_map(|(name, params)| FunctionDecl { name, params });
    let numeric = (ident(), prop::collection::vec(ident(), 0..3), any::<u64>()).prop_map(
        |(function, args, value)| NumericFact {
            function,
            args,
            value,
        },
    );
    (
        prop::collection::vec(action, 0..3),
        prop::collection::vec(derived, 0..2),
        prop::collection::vec(function, 0..2),
        prop::collection::vec(numeric, 0..3),
        prop::collection::vec(literal(), 0..3),
        prop::collection::vec(compound_formula(), 0..2),
        any::<bool>(),
    )
        .prop_map(
            |(actions, derived, functions, numeric_init, goal, adl_goal, metric)| {
                let mut m = Model {
                    domain: "d".into(),
                    ..Model::default()
                };
                for (name, params, pre, eff, adl_pre, adl_eff, cost) in actions {
                    m.actions.push(Action {
                        name,
                        params,
                        description: None,
                        preconditions: pre,
                        effects: eff,
                        precondition_formulas: adl_pre,
                        compound_effects: adl_eff,
                        cost,
                    });
                }
                m.derived = derived;
                m.functions = functions;
                m.problem = Problem {
                    name: "p".into(),
                    objects: Vec::new(),
                    init: Vec::new(),
                    goal,
                    goal_formulas: adl_goal,
                    numeric_init,
                    minimize_total_cost: metric,
                };
                m
            },
        )
}

proptest! {
    #[test]
    fn formula_display_parses_back(f in formula()) {
        let text = f.to_string();
        let json = format!(r#"{{"domain": "d", "types": [], "predicates": [], "actions": [],
            "problem": {{"name": "p", "objects": [], "init": [], "goal": [{}]}}}}"#,
            serde_json::to_string(&text).unwrap());
        let m = read_model(&json).model.unwrap();
        let back = match (&m.problem.goal[..], &m.problem.goal_formulas[..]) {
            ([l], []) => Formula::Lit(l.clone()),
            ([], [g]) => g.clone(),
            other => panic!("{other:?}"),
        };
        prop_assert_eq!(back, f);
    }

    #[test]
    fn model_beyond_strips_write_read_round_trip(m in model()) {
        let text = to_json_string(&m);
        let out = read_model(&text);
        prop_assert!(out.diagnostics.is_empty(), "{:?}\n{}", out.diagnostics, text);
        let back = out.model.unwrap();
        prop_assert_eq!(&back, &m);
        prop_assert_eq!(to_json_string(&back), text);
    }

    #[test]
    fn readers_never_panic(s in "[a-z()!=,: |0-9]{0,60}") {
        let json = format!(r#"{{"domain": "d", "types": [], "predicates": [],
            "actions": [{{"signature": "a", "preconditions": [{0}], "effects": [{0}], "cost": {0}}}],
            "derived": [{{"signature": "q", "formula": {0}}}],
            "problem": {{"name": "p", "objects": [], "init": [{0}], "goal": [{0}], "metric": {0}}}}}"#,
            serde_json::to_string(&s).unwrap());
        let _ = read_model(&json);
    }
}

/// Formula-like text: well-formed formulas and effects over the test model's names (quantified
/// variables `b`, `r` in scope or not), or a soup of the syntax's own tokens (so that generated text
/// reaches deep into the parsers, which random characters rarely do).
fn formula_text() -> impl Strategy<Value = String> {
    let leaf = prop::sample::select(vec![
        "at(b, r)",
        "at(b1, rooma)",
        "in(b)",
        "in(b1)",
        "at_robby(from)",
        "at_robby(r)",
        "empty(r)",
        "empty(to)",
        "from == to",
        "b != b1",
        "r = hall",
        "not in(b)",
        "!empty(r)",
    ])
    .prop_map(str::to_string);
    let structured = leaf.prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("and({a}, {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("or({a}, {b})")),
            inner.clone().prop_map(|a| format!("not({a})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("imply({a}, {b})")),
            inner.clone().prop_map(|a| format!("exists(b: BALL): {a}")),
            inner.clone().prop_map(|a| format!("forall(r: ROOM): {a}")),
            inner
                .clone()
                .prop_map(|a| format!("forall(b: BALL, r: ROOM): {a}")),
            (inner.clone(), inner).prop_map(|(c, e)| format!("when({c}): {e}")),
        ]
    });
    let token = prop::sample::select(vec![
        "and(",
        "or(",
        "not ",
        "not(",
        "!",
        "imply(",
        "exists(",
        "forall(",
        "when(",
        ")",
        ", ",
        ": ",
        "): ",
        "b: BALL",
        "r: ROOM",
        "x: BALL | ROOM",
        "at(b, r)",
        "at(b1, rooma)",
        "in(b)",
        "at_robby(from)",
        "empty(r)",
        "distance(from, to)",
        "from",
        "to",
        "b",
        "==",
        "!=",
        " = ",
        "7",
        "total-cost()",
        "minimize(total-cost())",
        "?b",
        "(",
        "AND(",
        " ",
    ]);
    let soup = prop::collection::vec(token, 0..24).prop_map(|t| t.concat());
    prop_oneof![3 => structured, 1 => soup]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    /// Whatever such text is, in one place of a model (precondition, effect, cost, derived body,
    /// init or goal; the other places hold valid entries): the reader, the checks, the compiler
    /// and the importer of the compiled PDDL never panic; a model without errors compiles to PDDL
    /// the importer reads; and each reader of the syntax prints back what it read as text it reads
    /// the same.
    #[test]
    fn formula_text_anywhere_never_panics_and_prints_back(text in formula_text(), place in 0usize..6) {
        use pddl_forge::model::formula_syntax::{parse_cost, parse_effect, parse_formula, parse_numeric_fact};
        use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};
        if let Ok(f) = parse_formula(&text) {
            prop_assert_eq!(parse_formula(&f.to_string()).ok(), Some(f));
        }
        if let Ok(e) = parse_effect(&text) {
            prop_assert_eq!(parse_effect(&e.to_string()).ok(), Some(e));
        }
        if let Ok(c) = parse_cost(&text) {
            prop_assert_eq!(parse_cost(&c.to_string()).ok(), Some(c));
        }
        if let Ok(n) = parse_numeric_fact(&text) {
            prop_assert_eq!(parse_numeric_fact(&n.to_string()).ok(), Some(n));
        }
        let s = serde_json::to_string(&text).unwrap();
        let mut v = [
            r#""forall(b: BALL): imply(at(b, from), in(b))""#.to_string(),
            r#""forall(b: BALL): when(in(b)): and(not at(b, from), at(b, to))""#.to_string(),
            r#""distance(from, to)""#.to_string(),
            r#""not exists(b: BALL): at(b, r)""#.to_string(),
            r#""distance(rooma, hall) = 3""#.to_string(),
            r#""exists(r: ROOM): and(empty(r), at_robby(r))""#.to_string(),
        ];
        v[place] = s;
        let [pre, eff, cost, derived, init, goal] = v;
        let json = format!(
            r#"{{"domain": "d", "types": ["ROOM", "BALL"], "constants": ["hall: ROOM"],
            "predicates": ["at(b: BALL, r: ROOM)", "in(b: BALL)", "at_robby(r: ROOM)", "empty(r: ROOM)"],
            "functions": ["distance(from: ROOM, to: ROOM)"],
            "derived": [{{"signature": "empty(r: ROOM)", "formula": {derived}}}],
            "actions": [{{"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)", {pre}],
                          "effects": ["at_robby(to)", "not at_robby(from)", {eff}], "cost": {cost}}}],
            "problem": {{"name": "p", "objects": ["rooma: ROOM", "b1: BALL"],
                         "init": ["at_robby(rooma)", "at(b1, rooma)", "in(b1)", {init}], "goal": [{goal}],
                         "metric": "minimize(total-cost())"}}}}"#
        );
        let out = read_model(&json);
        if let Some(m) = out.model {
            let diags = pddl_forge::check::check(&m);
            let d = compile_domain(&m);
            let p = compile_problem(&m);
            let back = import(&Source::new("d.pddl", d.clone()), Some(&Source::new("p.pddl", p.clone())));
            // A model without errors compiles to PDDL the importer reads.
            let clean = out.diagnostics.is_empty() && !pddl_forge::diagnostic::has_errors(&diags);
            prop_assert!(!clean || back.is_ok(), "{:?}\n{}\n{}\n{}", back.err(), text, d, p);
        }
    }
}

/// Found by `formula_text_anywhere_never_panics_and_prints_back`: an equality among the effects
/// (inside `forall` here) passed the checks, and compiled to an effect `(= ?from ?to)` that no PDDL
/// reader takes. Now it is an error, plain or nested.
#[test]
fn an_equality_effect_is_an_error() {
    use pddl_forge::diagnostic::Code;
    for effect in [
        "forall(b: BALL, r: ROOM): from == to",
        "from != to",
        "when(in(b1)): hall == to",
    ] {
        let json = format!(
            r#"{{"domain": "d", "types": ["ROOM", "BALL"], "constants": ["hall: ROOM"],
            "predicates": ["in(b: BALL)", "at_robby(r: ROOM)"],
            "actions": [{{"signature": "move(from: ROOM, to: ROOM)", "preconditions": ["at_robby(from)"],
                          "effects": ["at_robby(to)", "{effect}"]}}],
            "problem": {{"name": "p", "objects": ["rooma: ROOM", "b1: BALL"],
                         "init": ["at_robby(rooma)", "in(b1)"], "goal": ["at_robby(hall)"]}}}}"#
        );
        let m = read_model(&json).model.unwrap();
        let d = pddl_forge::check::check(&m);
        assert!(
            d.iter()
                .any(|d| d.code == Code::EqualityEffect && d.path == "/actions/0/effects/1"),
            "{effect}: {d:#?}"
        );
    }
}

/// Found by the fuzz target `adl_formula`: the effect `or` read as a literal named `or`, which
/// printed as `or()`, which no longer read (the keyword). A keyword cannot name a literal now, in
/// effects and formulas alike; the error says where.
#[test]
fn a_keyword_is_not_a_literal() {
    use pddl_forge::model::formula_syntax::{parse_effect, parse_formula};
    for text in [
        "or", "imply", "exists", "when", "and", "forall", "NOT", "not or",
    ] {
        let e = parse_effect(text);
        assert!(e.is_err(), "{text}: {e:?}");
        let f = parse_formula(text);
        assert!(f.is_err(), "{text}: {f:?}");
    }
    // Names that only start like a keyword are predicates.
    for text in ["order", "ordered(x)", "whenever", "notable(x)", "andy()"] {
        let e = parse_effect(text).unwrap();
        assert_eq!(parse_effect(&e.to_string()).unwrap(), e, "{text}");
        let f = parse_formula(text).unwrap();
        assert_eq!(parse_formula(&f.to_string()).unwrap(), f, "{text}");
    }
}
