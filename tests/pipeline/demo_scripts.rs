//! The scripted replies of the offline `demo` provider (`src/pipeline/demo/<scenario>/`): each
//! scenario's step-1 plan reads as the four sections of the prompt, its model replies have the
//! recorded error counts (falling to zero), and its final model has a plan with the expected verdict.

use pddl_forge::check::check_text;
use pddl_forge::diagnostic::{Code, Diagnostic, Severity};
use pddl_forge::plan::{analyze, solve, validate, Limits, Verdict};
use std::path::PathBuf;

/// One scenario's script: the error count of every model reply in order (`2-model.md`, then
/// `3-correction-1.md`, ...; `None` = a reply the reader must reject as unreadable), the codes its
/// step-2 reply must show, whether a `4-feedback-1.md` follows, and the final verdict.
struct Script {
    name: &'static str,
    errors: &'static [Option<usize>],
    first_codes: &'static [Code],
    feedback: bool,
    clean_verdict: Verdict,
    final_verdict: Verdict,
}

const SCRIPTS: &[Script] = &[
    Script {
        name: "gripper",
        errors: &[Some(11), Some(2), Some(0)],
        first_codes: &[
            Code::WrongTypeForm,
            Code::DuplicatedPredicate,
            Code::UntypedParameter,
            Code::TypeNotInSignature,
            Code::WrongTypeUse,
            Code::MissingPredicate,
            Code::UndefinedObject,
        ],
        feedback: false,
        clean_verdict: Verdict::Valid,
        final_verdict: Verdict::Valid,
    },
    Script {
        name: "pizza",
        errors: &[Some(18), Some(5), Some(1), Some(0)],
        first_codes: &[
            Code::WrongTypeUse,
            Code::UndeclaredParameter,
            Code::TypeAsParameter,
            Code::TypeNotInSignature,
            Code::PredicateMismatch,
            Code::WrongObjectName,
            Code::UnreachableGoalPredicate,
            Code::UnusableInitPredicate,
        ],
        feedback: false,
        clean_verdict: Verdict::Valid,
        final_verdict: Verdict::Valid,
    },
    Script {
        name: "logistics",
        errors: &[Some(22), Some(4), Some(2), Some(0)],
        first_codes: &[
            Code::DuplicatedPredicate,
            Code::WrongTypeUse,
            Code::PredicateMismatch,
            Code::UndeclaredParameter,
            Code::TypeAsParameter,
            Code::ObjectMultipleTypes,
        ],
        feedback: false,
        clean_verdict: Verdict::Valid,
        final_verdict: Verdict::Valid,
    },
    Script {
        name: "household",
        errors: &[Some(20), Some(7), None, Some(3), Some(0)],
        first_codes: &[
            Code::UndefinedTypeInPredicate,
            Code::TypeNotInSignature,
            Code::UndeclaredParameter,
            Code::WrongTypeUse,
            Code::MissingPredicate,
            Code::UnusableInitPredicate,
        ],
        feedback: false,
        clean_verdict: Verdict::Valid,
        final_verdict: Verdict::Valid,
    },
    Script {
        name: "tyreworld",
        errors: &[Some(40), Some(23), Some(7), Some(3), Some(2), Some(0)],
        first_codes: &[
            Code::WrongTypeUse,
            Code::UndeclaredParameter,
            Code::TypeNotInSignature,
            Code::TypeAsParameter,
            Code::MissingPredicate,
            Code::UndefinedObject,
            Code::WrongObjectName,
            Code::UnreachableGoalPredicate,
        ],
        feedback: true,
        clean_verdict: Verdict::UnusedActions,
        final_verdict: Verdict::Valid,
    },
];

fn dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("src/pipeline/demo")
        .join(name)
}

fn read(name: &str, file: &str) -> String {
    let p = dir(name).join(file);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn reply_file(i: usize) -> String {
    if i == 0 {
        "2-model.md".to_string()
    } else {
        format!("3-correction-{i}.md")
    }
}

fn errors(diags: &[Diagnostic]) -> Vec<&Diagnostic> {
    diags
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect()
}

/// Plans the clean model in `file`, validates the plan and returns the analysis verdict.
fn verdict_of(name: &str, file: &str) -> (Verdict, Vec<String>) {
    let (model, diags) = check_text(&read(name, file));
    let model = model.unwrap_or_else(|| panic!("{name}/{file}: unreadable"));
    assert!(errors(&diags).is_empty(), "{name}/{file}: {diags:#?}");
    let report = solve(&model, &Limits::default());
    let plan = report
        .outcome
        .plan()
        .unwrap_or_else(|| panic!("{name}/{file}: no plan: {}", report.outcome.message()));
    let v = validate(&model, plan);
    assert!(v.valid, "{name}/{file}: the plan does not validate: {v:?}");
    let a = analyze(&model, Some(plan));
    (a.verdict, a.unused_actions)
}

#[test]
fn every_scenario_has_a_four_section_plan() {
    for s in SCRIPTS {
        let text = read(s.name, "1-plan.md");
        let lines = text.lines().count();
        assert!((25..=60).contains(&lines), "{}: {lines} lines", s.name);
        for h in [
            "## 1. Initial state",
            "## 2. Goal state",
            "## 3. Actions",
            "## 4. Constraints",
        ] {
            assert!(text.contains(h), "{}: no '{h}'", s.name);
        }
    }
}

#[test]
fn model_replies_have_the_recorded_error_counts() {
    for s in SCRIPTS {
        // No stray reply beyond the recorded ones.
        assert!(
            !dir(s.name).join(reply_file(s.errors.len())).exists(),
            "{}: an unrecorded reply {}",
            s.name,
            reply_file(s.errors.len())
        );
        let mut last_readable: Option<usize> = None;
        for (i, expected) in s.errors.iter().enumerate() {
            let file = reply_file(i);
            let (model, diags) = check_text(&read(s.name, &file));
            let errs = errors(&diags);
            match expected {
                None => {
                    assert!(model.is_none(), "{}/{file}: should be unreadable", s.name);
                    assert!(
                        errs.iter().any(|d| d.code == Code::InvalidJson),
                        "{}/{file}: {diags:#?}",
                        s.name
                    );
                }
                Some(n) => {
                    assert!(model.is_some(), "{}/{file}: unreadable: {diags:#?}", s.name);
                    let listing: Vec<String> = errs
                        .iter()
                        .map(|d| format!("{} {}", d.code.as_str(), d.path))
                        .collect();
                    assert_eq!(errs.len(), *n, "{}/{file}: {listing:#?}", s.name);
                    if let Some(prev) = last_readable {
                        assert!(*n < prev, "{}/{file}: {n} errors after {prev}", s.name);
                    }
                    last_readable = Some(*n);
                }
            }
        }
        assert_eq!(
            last_readable,
            Some(0),
            "{}: the last reply is not clean",
            s.name
        );
        let (_, first) = check_text(&read(s.name, "2-model.md"));
        for c in s.first_codes {
            assert!(
                first.iter().any(|d| d.code == *c),
                "{}: the step-2 reply shows no {}",
                s.name,
                c.as_str()
            );
        }
    }
}

#[test]
fn final_models_have_a_plan_with_the_expected_verdict() {
    for s in SCRIPTS {
        let clean = reply_file(s.errors.len() - 1);
        let (v, unused) = verdict_of(s.name, &clean);
        assert_eq!(v, s.clean_verdict, "{}/{clean}: unused {unused:?}", s.name);
        let feedback = dir(s.name).join("4-feedback-1.md");
        assert_eq!(feedback.exists(), s.feedback, "{}: 4-feedback-1.md", s.name);
        if s.feedback {
            assert!(
                !unused.is_empty(),
                "{}: nothing for the feedback to fix",
                s.name
            );
            let (v, unused) = verdict_of(s.name, "4-feedback-1.md");
            assert_eq!(v, s.final_verdict, "{}/4-feedback-1.md: {unused:?}", s.name);
            assert!(unused.is_empty(), "{}: {unused:?}", s.name);
        }
    }
}
