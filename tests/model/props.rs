//! Property tests: signature and literal strings, and the whole model, survive write-then-read.
#![allow(clippy::unwrap_used)]

use pddl_forge::model::syntax::{parse_literal, parse_signature};
use pddl_forge::model::{
    read_model, to_json_string, Action, Literal, Model, ObjectDecl, Param, PredicateDecl, Problem,
    TypeDecl,
};
use proptest::prelude::*;

fn ident() -> impl Strategy<Value = String> {
    // The formula keywords are reserved: `and(p, q)` is a conjunction, not a predicate named `and`.
    "[a-z][a-z0-9_-]{0,8}".prop_filter("not a formula keyword", |s| {
        !matches!(
            s.as_str(),
            "not" | "and" | "or" | "imply" | "exists" | "forall" | "when"
        )
    })
}
fn type_name() -> impl Strategy<Value = String> {
    "[A-Z][A-Z0-9_]{0,6}"
}
fn param() -> impl Strategy<Value = Param> {
    (ident(), prop::collection::vec(type_name(), 0..3))
        .prop_map(|(name, types)| Param { name, types })
}
fn literal() -> impl Strategy<Value = Literal> {
    prop_oneof![
        (any::<bool>(), ident(), prop::collection::vec(ident(), 0..4)).prop_map(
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
fn object() -> impl Strategy<Value = ObjectDecl> {
    (ident(), prop::option::of(type_name())).prop_map(|(name, ty)| ObjectDecl { name, ty })
}

fn model() -> impl Strategy<Value = Model> {
    let types = prop::collection::vec(
        (type_name(), prop::option::of(type_name()))
            .prop_map(|(name, parent)| TypeDecl { name, parent }),
        0..4,
    );
    let preds = prop::collection::vec(
        (ident(), prop::collection::vec(param(), 0..3))
            .prop_map(|(name, params)| PredicateDecl { name, params }),
        0..4,
    );
    let actions = prop::collection::vec(
        (
            ident(),
            prop::collection::vec(param(), 0..3),
            prop::option::of("[ -~]{0,20}"),
            prop::collection::vec(literal(), 0..4),
            prop::collection::vec(literal(), 0..4),
        )
            .prop_map(
                |(name, params, description, preconditions, effects)| Action {
                    name,
                    params,
                    description,
                    preconditions,
                    effects,
                    ..Action::default()
                },
            ),
        0..3,
    );
    let problem = (
        ident(),
        prop::collection::vec(object(), 0..4),
        prop::collection::vec(literal(), 0..4),
        prop::collection::vec(literal(), 0..3),
    )
        .prop_map(|(name, objects, init, goal)| Problem {
            name,
            objects,
            init,
            goal,
            ..Problem::default()
        });
    (
        ident(),
        types,
        prop::collection::vec(object(), 0..3),
        preds,
        actions,
        problem,
    )
        .prop_map(
            |(domain, types, constants, predicates, actions, problem)| Model {
                domain,
                types,
                constants,
                predicates,
                actions,
                problem,
                ..Model::default()
            },
        )
}

fn spaced(s: &str, pad: &str) -> String {
    // Insert whitespace around punctuation, as a sloppy writer would.
    s.replace(',', &format!("{pad},{pad}"))
        .replace('(', &format!("{pad}({pad}"))
        .replace(')', &format!("{pad}){pad}"))
}

proptest! {
    #[test]
    fn signature_display_parses_back(name in ident(), params in prop::collection::vec(param(), 0..5)) {
        let decl = PredicateDecl { name, params };
        let text = decl.to_string();
        let sig = parse_signature(&text).unwrap();
        prop_assert_eq!(&sig.name, &decl.name);
        prop_assert_eq!(&sig.params, &decl.params);
        // Extra whitespace changes nothing.
        let sig2 = parse_signature(&spaced(&text, "  ")).unwrap();
        prop_assert_eq!(sig2.params, decl.params);
    }

    #[test]
    fn literal_display_parses_back(lit in literal()) {
        let text = lit.to_string();
        prop_assert_eq!(parse_literal(&text).unwrap(), lit.clone());
        prop_assert_eq!(parse_literal(&format!("  {text}  ")).unwrap(), lit);
    }

    #[test]
    fn parsers_never_panic(s in "\\PC{0,40}") {
        let _ = parse_signature(&s);
        let _ = parse_literal(&s);
        let _ = read_model(&s);
    }

    #[test]
    fn model_write_read_round_trip(m in model()) {
        let text = to_json_string(&m);
        let out = read_model(&text);
        prop_assert!(out.diagnostics.is_empty(), "{:?}\n{}", out.diagnostics, text);
        let back = out.model.unwrap();
        prop_assert_eq!(&back, &m);
        prop_assert_eq!(to_json_string(&back), text);
    }
}
