//! A run with a behaviour test suite (`--tests`): the suite runs on every consistent model after
//! step 4, bound to that model's step-4 result; failing cases are fed back to the LLM (step
//! `behaviour`) within the iteration limit; the report, report.md and the exit code say whether
//! behaviour passed; a resume keeps the suite.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::behaviour::CaseStatus;
use pddl_forge::pipeline::{Backend, Demo, Engine, EngineOptions, Event, RunConfig, Script, Step};
use std::path::{Path, PathBuf};
use std::time::Duration;
use util::journal_events as events;

use util::behaviour::{drops_anything, GRIPPER as CLEAN};

/// A suite on the model under test: the balls can be delivered, and a ball nobody carries
/// cannot be dropped.
fn suite(dir: &Path) -> PathBuf {
    util::behaviour::write_gripper_suite(dir, "", &[])
}

fn engine(dir: &Path, model: String, feedback: Vec<String>, tests: PathBuf, max: usize) -> Engine {
    let opts = EngineOptions {
        config: RunConfig {
            max_iterations: max,
            tests: Some(tests),
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    };
    Engine::start(dir, demo(model, feedback), opts, "carry balls", None).unwrap()
}

/// The demo provider answering step 2 with `model` and each feedback round with `feedback`.
fn demo(model: String, feedback: Vec<String>) -> Backend {
    let script = Script {
        plan: "Initial state: ...\nGoal: ...\nActions: move, pick, drop".into(),
        model,
        corrections: vec![],
        feedback,
    };
    Backend::Demo(Demo {
        script,
        chunk_delay: Duration::ZERO,
    })
}

/// The first behaviour-feedback prompt journaled in `dir`.
fn behaviour_prompt(dir: &Path) -> String {
    events(dir)
        .into_iter()
        .find_map(|e| match e {
            Event::PromptSent {
                step: Step::Behaviour,
                prompt,
                ..
            } => Some(prompt),
            _ => None,
        })
        .expect("a behaviour-feedback prompt")
}

fn planned(dir: &Path) -> Vec<pddl_forge::pipeline::PlanSummary> {
    events(dir)
        .into_iter()
        .filter_map(|e| match e {
            Event::Planned { summary, .. } => Some(summary),
            _ => None,
        })
        .collect()
}

#[tokio::test]
async fn a_failing_case_is_fed_back_and_the_corrected_model_passes() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    let mut e = engine(
        &dir,
        drops_anything(),
        vec![CLEAN.into()],
        tests.clone(),
        15,
    );
    let r = e.run().await.unwrap();

    // The first model fails the `invalid` case, with the step that should have failed.
    let plans = planned(&dir);
    assert_eq!(plans.len(), 2, "{plans:?}");
    let first = plans[0]
        .behaviour
        .as_ref()
        .expect("the suite ran on the first model");
    assert_eq!((first.passed, first.failed, first.unknown), (1, 1, 0));
    let failing = &first.cases[1];
    assert_eq!(failing.status, CaseStatus::Fail);
    assert_eq!(failing.expect, "invalid");
    assert_eq!(first.suite, tests.display().to_string());

    // Fed back as its own step, with the failing case and its evidence in the prompt.
    let prompt = behaviour_prompt(&dir);
    assert!(
        prompt.contains("a ball nobody carries is not dropped (expects invalid)"),
        "{prompt}"
    );
    assert!(!prompt.contains("the balls can be delivered"), "{prompt}");
    assert!(prompt.contains(&tests.display().to_string()), "{prompt}");

    // The corrected model passes; the report binds the verdict to the final model.
    let last = plans[1].behaviour.as_ref().unwrap();
    assert!(last.all_pass(), "{last:?}");
    assert_eq!(
        plans[1].fingerprint,
        e.state().current.as_ref().map(|c| c.fingerprint.clone())
    );
    assert_eq!(r.correction_iterations, 1);
    let b = r.behaviour.as_ref().unwrap();
    assert_eq!((b.passed, b.failed, b.unknown), (2, 0, 0));
    assert!(
        r.reason.contains("behaviour: 2 of 2 cases pass"),
        "{}",
        r.reason
    );

    let report: serde_json::Value =
        serde_json::from_str(&util::read(&dir.join("report.json"))).unwrap();
    assert_eq!(report["behaviour"]["passed"], 2);
    assert_eq!(report["behaviour"]["cases"][1]["status"], "pass");
    let md = util::read(&dir.join("report.md"));
    assert!(md.contains("- behaviour: 2 of 2 cases pass"), "{md}");
    assert!(
        md.contains("pass a ball nobody carries is not dropped (expect invalid)"),
        "{md}"
    );
}

/// The corrected model's step 4 says what the correction changed: the model compared with the
/// previous accepted one (the faulty model, as the reference), bound to both fingerprints.
#[tokio::test]
async fn the_corrected_models_step4_compares_it_with_the_previous_accepted_model() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    let mut e = engine(&dir, drops_anything(), vec![CLEAN.into()], tests, 15);
    e.run().await.unwrap();
    let plans = planned(&dir);
    assert_eq!(plans.len(), 2, "{plans:?}");
    assert!(plans[0].previous.is_none(), "nothing accepted before it");
    let p = plans[1]
        .previous
        .as_ref()
        .expect("compared with the first model");
    assert_eq!(Some(p.at), plans[0].model_at);
    assert_eq!(Some(&p.fingerprint), plans[0].fingerprint.as_ref());
    assert_ne!(plans[1].fingerprint.as_ref(), Some(&p.fingerprint));
    assert_eq!(p.check.domain, format!("iteration {}", p.at));
    assert_eq!(
        p.check.verdict,
        pddl_forge::behaviour::Verdict::Differs,
        "{p:?}"
    );
    // The earlier model dropped balls nobody carried: every witness is one it accepts and the
    // corrected model refuses; every walk of the corrected model runs on the earlier one.
    assert!(!p.check.witnesses.is_empty());
    assert!(
        p.check
            .witnesses
            .iter()
            .all(|w| w.accepted_by == "reference"),
        "{p:?}"
    );
    let (mine, theirs) = p.check.agreement.unwrap();
    assert_eq!(mine, 1.0);
    assert!(theirs < 1.0, "{theirs}");
}

/// An answer to the behaviour feedback that gives back the same model ends the rounds: asking
/// again would repeat the same prompt up to the iteration limit.
#[tokio::test]
async fn the_same_model_given_back_ends_the_behaviour_rounds() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    let mut e = engine(&dir, drops_anything(), vec![drops_anything()], tests, 15);
    let r = e.run().await.unwrap();
    assert_eq!(r.correction_iterations, 1, "{}", r.reason);
    let b = r.behaviour.as_ref().unwrap();
    assert_eq!((b.passed, b.failed), (1, 1));
    assert!(
        r.reason.contains(
            "behaviour: 1 of 2 cases pass, 1 fails (the LLM's answer to the behaviour feedback \
             left the model unchanged; a human must decide)"
        ),
        "{}",
        r.reason
    );
}

#[tokio::test]
async fn failing_behaviour_at_the_iteration_limit_is_said_and_kept() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    // The LLM answers the feedback with the same faulty model.
    let mut e = engine(&dir, drops_anything(), vec![drops_anything()], tests, 1);
    let r = e.run().await.unwrap();
    assert_eq!(r.correction_iterations, 1);
    let b = r.behaviour.as_ref().unwrap();
    assert_eq!((b.passed, b.failed), (1, 1));
    assert!(!b.all_pass());
    assert!(
        r.reason
            .contains("behaviour: 1 of 2 cases pass, 1 fails (iteration limit of 1 reached)"),
        "{}",
        r.reason
    );
    // The final check lists the failing case for a human.
    let todo = pddl_forge::pipeline::outputs::findings(e.state());
    assert!(
        todo.iter().any(|t| t.starts_with(
            "behaviour: case 'a ball nobody carries is not dropped' fails (expects invalid)"
        )),
        "{todo:?}"
    );
    assert!(!todo
        .iter()
        .any(|t| t.contains("the balls can be delivered")));
    let md = util::read(&dir.join("report.md"));
    assert!(
        md.contains("- behaviour: case 'a ball nobody carries is not dropped' fails"),
        "{md}"
    );
}

#[tokio::test]
async fn a_suite_that_cannot_be_run_is_no_finding_about_the_model() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    std::fs::remove_file(t.path().join("drop-first.plan")).unwrap();
    let dir = t.path().join("session");
    let mut e = engine(&dir, CLEAN.into(), vec![], tests, 15);
    let r = e.run().await.unwrap();
    let b = r.behaviour.as_ref().unwrap();
    assert!(
        b.error.as_deref().unwrap().contains("drop-first.plan"),
        "{b:?}"
    );
    assert!(b.cases.is_empty() && !b.all_pass());
    // Nothing is fed back: the LLM cannot fix a missing file.
    assert!(!events(&dir).iter().any(|e| matches!(
        e,
        Event::PromptSent {
            step: Step::Behaviour,
            ..
        }
    )));
}

#[test]
fn run_tests_journals_the_suite_and_exits_on_behaviour() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let out = t.path().join("run");
    let o = util::forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        out.to_str().unwrap(),
        "--tests",
        tests.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("behaviour: 2 of 2 cases pass"), "{stderr}");
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(matches!(
        &events(&out)[0],
        Event::RunStarted { tests: Some(s), .. } if *s == tests.display().to_string()
    ));

    // A case the gripper model cannot pass: the run says so and exits 1.
    let bad = t.path().join("bad.ptest.json");
    std::fs::write(
        &bad,
        r#"{"cases": [{"label": "no plan exists", "expect": "unsolvable"}]}"#,
    )
    .unwrap();
    let out2 = t.path().join("run2");
    let o = util::forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        out2.to_str().unwrap(),
        "--tests",
        bad.to_str().unwrap(),
        "--max-iterations",
        "3",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("behaviour: 0 of 1 case pass, 1 fails"),
        "{stderr}"
    );

    // An unusable manifest is refused before anything runs.
    let o = util::forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        t.path().join("run3").to_str().unwrap(),
        "--tests",
        t.path().join("missing.ptest.json").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--tests") && stderr.contains("missing.ptest.json"),
        "{stderr}"
    );
    assert!(!t.path().join("run3").exists());
}

#[tokio::test]
async fn a_resume_runs_the_journaled_suite() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    // The process stops right after the run started.
    drop(engine(
        &dir,
        drops_anything(),
        vec![CLEAN.into()],
        tests,
        15,
    ));
    let backend = demo(drops_anything(), vec![CLEAN.into()]);
    // Resumed without --tests: the journal's suite is the run's.
    let mut e = Engine::resume(&dir, backend, EngineOptions::default()).unwrap();
    let r = e.run().await.unwrap();
    assert!(r.behaviour.as_ref().unwrap().all_pass(), "{r:?}");
    assert_eq!(r.correction_iterations, 1);
}

/// The clean gripper model written as PDDL: the reference the faulty model is compared with.
fn reference(dir: &Path) -> (PathBuf, PathBuf) {
    util::behaviour::write_pddl(dir, "ref-", CLEAN)
}

#[tokio::test]
async fn a_difference_from_the_reference_is_fed_back_with_its_witnesses() {
    let t = tempfile::tempdir().unwrap();
    let (d, p) = reference(t.path());
    let dir = t.path().join("session");
    let opts = EngineOptions {
        config: RunConfig {
            reference: vec![d.clone(), p.clone()],
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    };
    let backend = demo(drops_anything(), vec![CLEAN.into()]);
    let mut e = Engine::start(&dir, backend, opts, "carry balls", None).unwrap();
    let r = e.run().await.unwrap();

    let plans = planned(&dir);
    assert_eq!(plans.len(), 2, "{plans:?}");
    let first = plans[0]
        .reference
        .as_ref()
        .expect("compared with the reference");
    assert_eq!(
        first.verdict,
        pddl_forge::behaviour::Verdict::Differs,
        "{first:?}"
    );
    assert!(!first.witnesses.is_empty());
    // A witness the model accepts and the reference refuses: a drop of a ball nobody carries.
    assert!(
        first.witnesses.iter().any(|w| w.accepted_by == "candidate"
            && w.candidate_plan.iter().any(|s| s.starts_with("(drop"))),
        "{first:?}"
    );
    let prompt = behaviour_prompt(&dir);
    assert!(
        prompt.contains("The model behaves differently from the reference domain"),
        "{prompt}"
    );
    assert!(prompt.contains("your model accepts these steps and the reference does not"));

    let last = r.reference.as_ref().unwrap();
    assert_eq!(
        last.verdict,
        pddl_forge::behaviour::Verdict::NoDifferenceFound,
        "{last:?}"
    );
    assert_eq!(last.agreement, Some((1.0, 1.0)));
    assert!(
        r.reason.contains("reference: no-difference-found"),
        "{}",
        r.reason
    );
    let report: serde_json::Value =
        serde_json::from_str(&util::read(&dir.join("report.json"))).unwrap();
    assert_eq!(report["reference"]["verdict"], "no-difference-found");
    assert_eq!(report["reference"]["domain"], d.display().to_string());
}

#[test]
fn run_reference_exits_on_the_verdict() {
    let t = tempfile::tempdir().unwrap();
    let (d, p) = reference(t.path());
    // The demo's gripper model is not the fixture's: whatever the verdict, the exit code follows it.
    let out = t.path().join("run");
    let o = util::forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        out.to_str().unwrap(),
        "--reference",
        d.to_str().unwrap(),
        p.to_str().unwrap(),
        "--max-iterations",
        "4",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let report: serde_json::Value =
        serde_json::from_str(&util::read(&out.join("report.json"))).unwrap();
    let verdict = report["reference"]["verdict"].as_str().unwrap().to_string();
    assert!(
        stderr.contains(&format!("reference: {verdict}")),
        "{stderr}"
    );
    let want = if verdict == "no-difference-found" && report["goal_reachable"] == true {
        0
    } else {
        1
    };
    assert_eq!(o.status.code(), Some(want), "{verdict}: {stderr}");
    assert!(matches!(
        &events(&out)[0],
        Event::RunStarted { reference, .. } if reference.len() == 2
    ));
    // A reference that cannot be read is refused before anything runs.
    let o = util::forge_demo(&[
        "run",
        "--scenario",
        "gripper",
        "--out",
        t.path().join("run2").to_str().unwrap(),
        "--reference",
        t.path().join("missing.pddl").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--reference"));
}

#[test]
fn step4_findings_carry_fixes_and_prompts_list_fixes_as_hints() {
    let src = |rel: &str| {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(rel);
        pddl_forge::pddl::Source::new(p.display().to_string(), util::read(&p))
    };
    let m = pddl_forge::pddl::import(
        &src("plan/broken-domain.pddl"),
        Some(&src("plan/broken-unsolvable.pddl")),
    )
    .unwrap()
    .model;
    let dir = tempfile::tempdir().unwrap();
    let s = pddl_forge::pipeline::engine::summarize(
        &m,
        &pddl_forge::pipeline::Planner::Builtin,
        &pddl_forge::plan::Limits::standard(Duration::from_secs(30)),
        dir.path(),
    );
    let reach: Vec<_> = s
        .findings
        .iter()
        .filter(|d| d.code.as_str().starts_with("unreachable"))
        .collect();
    assert!(!reach.is_empty(), "{:?}", s.findings);
    assert!(reach.iter().any(|d| !d.fixes.is_empty()), "{reach:?}");
    // The prompt that feeds them back lists each fix's title as a hint.
    let text = pddl_forge::pipeline::prompts::render_diagnostics(&s.findings);
    let with = reach.iter().find(|d| !d.fixes.is_empty()).unwrap();
    assert!(
        text.contains(&format!(
            "Possible fix ({}): {}",
            with.fixes[0].applicability, with.fixes[0].title
        )),
        "{text}"
    );
}

#[tokio::test]
async fn an_align_file_fixes_the_reference_alignment_and_the_journal_keeps_it() {
    let t = tempfile::tempdir().unwrap();
    let (d, p) = reference(t.path());
    // The clean model is the reference, but the file says its `free` has no counterpart: the
    // problem put into the model's names then frees no gripper, and the model picks nothing up.
    let align = t.path().join("align.json");
    std::fs::write(&align, r#"{"predicates": {"FREE": null}}"#).unwrap();
    let dir = t.path().join("session");
    let opts = EngineOptions {
        config: RunConfig {
            max_iterations: 2,
            reference: vec![d.clone(), p.clone()],
            align: Some(align.clone()),
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    };
    let backend = demo(CLEAN.into(), vec![CLEAN.into()]);
    let mut e = Engine::start(&dir, backend, opts, "carry balls", None).unwrap();
    e.run().await.unwrap();
    let first = planned(&dir)[0].reference.clone().unwrap();
    assert_eq!(
        first.verdict,
        pddl_forge::behaviour::Verdict::Differs,
        "{first:?}"
    );
    assert_eq!(
        first.alignment.as_ref().unwrap().predicates.get("free"),
        Some(&None)
    );
    assert!(
        first.witnesses.iter().any(|w| w.accepted_by == "reference"),
        "{first:?}"
    );
    assert!(matches!(
        &events(&dir)[0],
        Event::RunStarted { align: Some(a), .. } if *a == align.display().to_string()
    ));
    // A file that names what the model does not have: cannot-compare, naming the file.
    std::fs::write(&align, r#"{"actions": {"teleport": null}}"#).unwrap();
    let model = pddl_forge::model::read_model(CLEAN).model.unwrap();
    let r = pddl_forge::pipeline::behaviour_check::compare_reference_aligned(
        &model,
        &d,
        Some(&p),
        Some(&align),
        &pddl_forge::plan::Limits::standard(Duration::from_secs(10)),
    );
    assert_eq!(r.verdict, pddl_forge::behaviour::Verdict::CannotCompare);
    assert!(
        r.message.contains("align.json") && r.message.contains("no action named teleport"),
        "{}",
        r.message
    );
}

#[test]
fn run_align_needs_a_reference_and_a_file_that_reads() {
    let t = tempfile::tempdir().unwrap();
    let (d, _) = reference(t.path());
    let run = |extra: &[&str]| {
        let out = t.path().join("run");
        let mut args = vec![
            "run",
            "--scenario",
            "gripper",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = util::forge_demo(&args);
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let junk = t.path().join("junk.json");
    std::fs::write(&junk, "{\"fluents\": {}}").unwrap();
    let (code, err) = run(&["--align", junk.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--reference"), "{err}");
    let (code, err) = run(&[
        "--reference",
        d.to_str().unwrap(),
        "--align",
        junk.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--align") && err.contains("fluents"), "{err}");
}
