//! The PDDL importer and compiler on every benchmark under /work/shared/benchmarks: everything in the
//! supported subset imports and round-trips (import → compile → import gives the same `Model`),
//! including household and pizza-overcooked, which go beyond STRIPS (`or`, `forall`, `when`,
//! `exists` goals).
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::model::{Model, ObjectDecl, Param, TypeDecl, OBJECT};
use pddl_forge::pddl::{compile_domain, compile_problem, import, parse_problem, Imported, Source};
use std::path::{Path, PathBuf};

fn source(p: &Path) -> Source {
    let rel = p.strip_prefix(util::benchmarks_dir()).unwrap_or(p);
    Source::new(rel.display().to_string(), util::read(p))
}

struct Set {
    name: String,
    domains: Vec<PathBuf>,
    problems: Vec<PathBuf>,
}

/// Every benchmark folder with its domain files (`domain*.pddl`) and problem files, sorted.
fn benchmark_sets() -> Vec<Set> {
    let list = |d: &Path| {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", d.display()))
            .map(|e| e.unwrap().path())
            .collect();
        v.sort();
        v
    };
    let sets: Vec<Set> = list(&util::benchmarks_dir())
        .into_iter()
        .filter(|p| p.is_dir())
        .map(|d| {
            let (domains, problems) = list(&d)
                .into_iter()
                .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
                .partition(|p| {
                    p.file_name()
                        .unwrap()
                        .to_string_lossy()
                        .starts_with("domain")
                });
            Set {
                name: d.file_name().unwrap().to_string_lossy().into_owned(),
                domains,
                problems,
            }
        })
        .collect();
    assert!(
        sets.len() >= 30,
        "expected the 30 benchmark folders, found {}",
        sets.len()
    );
    sets
}

fn imported(d: &Source, p: Option<&Source>) -> Imported {
    import(d, p).unwrap_or_else(|e| panic!("import failed: {e}"))
}

fn bench_import(domain: &str, problem: Option<&str>) -> Imported {
    let d = source(&util::bench(domain));
    let p = problem.map(|p| source(&util::bench(p)));
    imported(&d, p.as_ref())
}

/// compile → import again gives the same model.
fn assert_round_trip(m: &Model, with_problem: bool, what: &str) {
    let d = Source::new(format!("compiled {what} domain"), compile_domain(m));
    let p = Source::new(format!("compiled {what} problem"), compile_problem(m));
    let again = import(&d, with_problem.then_some(&p))
        .unwrap_or_else(|e| panic!("{what}: compiled PDDL does not import: {e}\n{}", d.text));
    assert_eq!(&again.model, m, "{what}: round trip changed the model");
    assert!(
        again.warnings.is_empty(),
        "{what}: compiled PDDL imports with warnings: {:?}",
        again.warnings
    );
}

#[test]
fn every_supported_benchmark_imports_and_round_trips() {
    let mut problems = 0;
    for set in benchmark_sets() {
        assert!(!set.domains.is_empty(), "{}: no domain file", set.name);
        for d in &set.domains {
            let ds = source(d);
            let alone = imported(&ds, None);
            assert!(!alone.model.actions.is_empty(), "{}: no actions", ds.name);
            assert!(
                !alone.model.predicates.is_empty(),
                "{}: no predicates",
                ds.name
            );
            assert_round_trip(&alone.model, false, &ds.name);
            for p in &set.problems {
                let ps = source(p);
                let both = imported(&ds, Some(&ps));
                let what = format!("{} + {}", ds.name, ps.name);
                assert!(!both.model.problem.init.is_empty(), "{what}: empty init");
                let goal = &both.model;
                assert!(
                    !goal.problem.goal.is_empty() || !goal.problem.goal_formulas.is_empty(),
                    "{what}: empty goal"
                );
                assert_round_trip(&both.model, true, &what);
                problems += 1;
            }
        }
    }
    assert!(problems >= 150, "only {problems} problems checked");
}

#[test]
fn household_and_pizza_go_beyond_strips() {
    let household = bench_import("household/domain.pddl", None).model;
    assert!(!household.is_strips());
    assert!(pddl_forge::pddl::requirements(&household).contains(&":disjunctive-preconditions"));
    // The pizza problems' goals are existentially quantified: they land in the model's `adl` goal.
    for set in benchmark_sets()
        .into_iter()
        .filter(|s| s.name == "pizza-overcooked")
    {
        assert!(!set.problems.is_empty());
        let d = imported(&source(&set.domains[0]), None).model;
        let requirements = pddl_forge::pddl::requirements(&d);
        assert!(
            requirements.contains(&":conditional-effects"),
            "{requirements:?}"
        );
        for p in &set.problems {
            let m = parse_problem(&d, &source(p)).unwrap().model;
            assert!(
                m.problem
                    .goal_formulas
                    .iter()
                    .any(|g| matches!(g, pddl_forge::model::Formula::Exists(..))),
                "{}",
                p.display()
            );
        }
    }
}

#[test]
fn whole_benchmark_set_parses() {
    // Speed is measured by `cargo bench --bench core`, not here (the machine is shared and noisy).
    let texts: Vec<(Source, Vec<Source>)> = benchmark_sets()
        .iter()
        .flat_map(|s| {
            let ps: Vec<Source> = s.problems.iter().map(|p| source(p)).collect();
            s.domains.iter().map(move |d| (source(d), ps.clone()))
        })
        .collect();
    let mut ok = 0;
    for (d, ps) in &texts {
        for p in ps {
            ok += usize::from(import(d, Some(p)).is_ok());
        }
    }
    assert!(ok >= 150, "{ok}");
}

#[test]
fn typed_domains_map_types_either_and_merged_declarations() {
    let storage = bench_import("storage/domain.pddl", None);
    let m = &storage.model;
    assert_eq!(m.domain, "storage-propositional");
    let areas: Vec<&TypeDecl> = m.types.iter().filter(|t| t.name == "AREA").collect();
    assert_eq!(
        areas,
        [&TypeDecl {
            name: "AREA".into(),
            parent: Some("SURFACE".into())
        }]
    );
    assert!(m.types.contains(&TypeDecl {
        name: "HOIST".into(),
        parent: None
    }));
    let in_ = m.predicate("in").unwrap();
    assert_eq!(in_.params[0].types, ["STOREAREA", "CRATE"]);
    assert_eq!(in_.params[1], Param::new("p", "PLACE"));
    assert!(storage
        .warnings
        .iter()
        .any(|w| w.message.contains("`area` is declared twice")
            && w.location.to_string() == "storage/domain.pddl:9:2"));

    let zeno = bench_import("zenotravel/domain.pddl", None).model;
    assert_eq!(
        zeno.predicate("at").unwrap().params[0].types,
        ["PERSON", "AIRCRAFT"]
    );
    let fly = zeno.action("fly").unwrap();
    assert_eq!(fly.params[1], Param::new("c1", "CITY"));
    assert_eq!(fly.params[2], Param::new("c2", "CITY"));

    // `(:types room object robot gripper)`: `object` is the root, not a declared type.
    let grippers = bench_import("grippers/domain.pddl", None);
    assert!(!grippers
        .model
        .types
        .iter()
        .any(|t| t.name == OBJECT || t.name == "object"));
    assert_eq!(
        grippers.model.predicate("at").unwrap().params[0],
        Param::new("o", OBJECT)
    );
}

#[test]
fn untyped_domain_gets_object_everywhere() {
    let g = bench_import("gripper/domain.pddl", Some("gripper/p01.pddl")).model;
    assert!(g.types.is_empty());
    assert_eq!(
        g.predicate("at-robby").unwrap().params,
        [Param::new("r", OBJECT)]
    );
    let mv = g.action("move").unwrap();
    assert_eq!(
        mv.params,
        [Param::new("from", OBJECT), Param::new("to", OBJECT)]
    );
    assert!(g
        .problem
        .objects
        .iter()
        .all(|o| o.ty.as_deref() == Some(OBJECT)));
    assert!(!g.problem.name.is_empty());
    assert!(compile_domain(&g).contains("(:requirements :strips)"));
}

#[test]
fn equality_constants_costs_and_crlf() {
    let sat = bench_import("satellite/domain.pddl", None).model;
    let turn = sat.action("turn_to").unwrap();
    assert!(turn
        .preconditions
        .iter()
        .any(|l| l.negated && l.is_equality() && l.args == ["d_new", "d_prev"]));

    let snack = bench_import("childsnack/domain.pddl", None).model;
    assert_eq!(snack.constants, [ObjectDecl::new("kitchen", "PLACE")]);

    // Action costs are modelled: each action's `(increase (total-cost) N)`, the `:metric` and the
    // numeric initial values, with no warning.
    let barman = bench_import("barman/domain.pddl", Some("barman/p01.pddl"));
    assert!(barman.warnings.is_empty(), "{:?}", barman.warnings);
    let m = &barman.model;
    let costed = (0..m.actions.len())
        .filter(|&i| m.actions[i].cost.is_some())
        .count();
    assert_eq!(costed, 12);
    assert!(m.problem.minimize_total_cost);
    assert!(m
        .problem
        .numeric_init
        .iter()
        .any(|f| f.function == "total-cost"));
    assert!(!m
        .problem
        .init
        .iter()
        .any(|l| l.predicate == "=" || l.predicate == "total-cost"));
    assert!(compile_domain(m).contains(":action-costs"));
    assert!(compile_problem(m).contains("(:metric minimize (total-cost))"));

    let miconic = bench_import("miconic/domain.pddl", Some("miconic/p01.pddl")).model;
    assert_eq!(miconic.domain, "miconic");
    assert!(miconic.types.iter().any(|t| t.name == "PASSENGER"));
}

#[test]
fn tyreworld_objects_used_as_constants_are_promoted_with_a_problem_only() {
    let alone = bench_import("tyreworld/domain.pddl", None);
    assert!(alone.model.constants.is_empty());
    let fetch_uses_wrench = alone.model.actions.iter().any(|a| {
        a.preconditions
            .iter()
            .any(|l| l.predicate == "have" && l.args == ["wrench"])
    });
    assert!(fetch_uses_wrench);

    let both = bench_import("tyreworld/domain.pddl", Some("tyreworld/p01.pddl"));
    let names: Vec<&str> = both
        .model
        .constants
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["wrench", "jack", "pump"]);
    assert!(both
        .model
        .constants
        .iter()
        .all(|c| c.ty.as_deref() == Some("TOOL")));
    assert!(!both
        .model
        .problem
        .objects
        .iter()
        .any(|o| names.contains(&o.name.as_str())));
    let promoted = both
        .warnings
        .iter()
        .filter(|w| w.message.contains("moved to the domain's constants"));
    assert_eq!(promoted.count(), 3);
}

#[test]
fn problem_for_another_domain_warns() {
    let d = source(&util::bench("gripper/domain.pddl"));
    let p = Source::new(
        "p.pddl",
        "(define (problem x) (:domain other) (:objects a) (:init (room a)) (:goal (room a)))",
    );
    let i = imported(&d, Some(&p));
    assert_eq!(i.model.problem.name, "x");
    let w = &i.warnings[0];
    assert_eq!(
        w.to_string(),
        format!(
            "p.pddl:1:30: warning: the problem is for domain `other`, but the domain is `{}`",
            i.model.domain
        )
    );
}

/// Static cost functions (IPC-2008 `:action-costs`: elevators' `travel-slow`, manipulation's
/// `distance`) are the amount of `(increase (total-cost) ...)`: declared among the model's
/// functions, used as the action's cost, their values among the numeric initial facts. Any other
/// numeric use fails (see `pddl_errors.rs`).
#[test]
fn static_cost_functions_are_modelled_as_costs() {
    use pddl_forge::model::formula::Cost;
    for (d, p, f) in [
        ("elevators/domain.pddl", "elevators/p01.pddl", "travel-slow"),
        (
            "manipulation/domain.pddl",
            "manipulation/p01.pddl",
            "distance",
        ),
    ] {
        let i = bench_import(d, Some(p));
        assert!(
            !i.warnings.iter().any(|w| w.message.contains("cost")),
            "{:?}",
            i.warnings
        );
        let m = &i.model;
        assert!(m.functions.iter().any(|x| x.name == f), "{d}");
        assert!(m
            .actions
            .iter()
            .any(|a| matches!(&a.cost, Some(Cost::Term { function, .. }) if function == f)));
        assert!(
            m.problem.numeric_init.iter().any(|x| x.function == f),
            "{p}"
        );
        assert!(!m
            .problem
            .init
            .iter()
            .any(|l| l.predicate == f || l.predicate == "="));
        assert!(!m
            .actions
            .iter()
            .flat_map(|a| &a.effects)
            .any(|l| l.predicate == "increase"));
    }
}

/// floortile's p_example uses objects it never declares: the importer keeps them for the checker.
#[test]
fn undeclared_problem_objects_are_kept_for_the_checker() {
    let m = bench_import("floortile/domain.pddl", Some("floortile/p_example.pddl")).model;
    let declared = |n: &str| m.problem.objects.iter().any(|o| o.name == n);
    let used: Vec<&String> = m.problem.init.iter().flat_map(|l| &l.args).collect();
    assert!(used.iter().any(|a| a.as_str() == "robot2") && !declared("robot2"));
}
