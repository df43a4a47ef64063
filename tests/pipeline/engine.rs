//! The pipeline engine end to end on scripted replies (no network): convergence, a loop that never
//! converges, unreadable replies, human decisions, repairs, reachability feedback, crash and resume.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::pipeline::{
    Backend, Command, Decision, Demo, Engine, EngineOptions, Event, Origin, Pending, Progress,
    RunConfig, Script,
};
use std::time::Duration;
use tokio::sync::mpsc;
use util::journal_events as events;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");

/// A model with one remaining error: `move` has an untyped parameter.
fn one_error() -> String {
    CLEAN.replace("move(from: ROOM, to: ROOM)", "move(from: ROOM, to)")
}

fn script(corrections: Vec<String>) -> Script {
    Script {
        plan: "Initial state: ...\nGoal: ...\nActions: move, pick, drop\nConstraints: ...".into(),
        model: BROKEN.into(),
        corrections,
        feedback: vec![],
    }
}

fn demo(s: Script) -> Backend {
    Backend::Demo(Demo {
        script: s,
        chunk_delay: Duration::ZERO,
    })
}

fn opts(max_iterations: usize) -> EngineOptions {
    EngineOptions {
        config: RunConfig {
            max_iterations,
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    }
}

#[tokio::test]
async fn a_converging_run_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(
        dir.path(),
        demo(script(vec![one_error(), CLEAN.into()])),
        opts(15),
        "carry balls",
        None,
    )
    .unwrap();
    let r = e.run().await.unwrap();
    assert!(r.completed, "{r:?}");
    assert_eq!(r.initial_error_count, Some(8));
    assert_eq!(r.correction_iterations, 2);
    assert_eq!(r.error_count_per_iteration, vec![8, 1, 0]);
    assert_eq!(r.goal_reachable, Some(true));
    assert_eq!(r.involved_actions_rate, Some(1.0));
    assert_eq!(r.action_count, 3);
    assert!(r.scripted_replay);
    assert_eq!(r.initial_errors_by_kind.get("Missing Type"), Some(&1));
    for f in [
        "model.json",
        "domain.pddl",
        "problem.pddl",
        "plan.txt",
        "report.json",
        "journal.jsonl",
    ] {
        assert!(dir.path().join(f).exists(), "{f} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["completed"], true);
    assert_eq!(report["step4_status"], "solved");
    report_has_one_schema(&std::fs::read_to_string(dir.path().join("report.json")).unwrap());
    // The correction prompt carried the model and each diagnostic with its suggestion.
    let prompts: Vec<String> = events(dir.path())
        .into_iter()
        .filter_map(|e| match e {
            Event::PromptSent {
                step: pddl_forge::pipeline::Step::Correct,
                prompt,
                ..
            } => Some(prompt),
            _ => None,
        })
        .collect();
    assert_eq!(prompts.len(), 2);
    assert!(
        prompts[0].contains("[untyped-parameter] at /actions/0/signature"),
        "{}",
        prompts[0]
    );
    assert!(prompts[0].contains("Suggestion: Add the type of the parameter 'to'"));
    assert!(prompts[0].contains("\"domain\": \"gripper\""));
    // A second run in the same directory is refused (resume instead).
    assert!(Engine::start(dir.path(), demo(script(vec![])), opts(15), "x", None).is_err());
}

/// `report.json` starts with `"schema_version": 1` and has every documented field, whatever the
/// run's outcome (`null` for what is not known).
fn report_has_one_schema(text: &str) {
    assert!(
        text.starts_with("{\n  \"schema_version\": 1,\n"),
        "{}",
        &text[..text.len().min(80)]
    );
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = vec![
        "schema_version",
        "goal",
        "scenario",
        "provider",
        "model",
        "scripted_replay",
        "action_count",
        "step1_seconds",
        "step2_seconds",
        "step3_seconds",
        "step3_mean_iteration_seconds",
        "step4_seconds",
        "initial_error_count",
        "correction_iterations",
        "completed",
        "goal_reachable",
        "step4_status",
        "plan_length",
        "plan_cost",
        "plan_improvement",
        "involved_actions_rate",
        "unused_actions",
        "reachable_unused_actions",
        "unreachable_actions",
        "dead_conditional_effects",
        "findings_scope",
        "verdict",
        "behaviour",
        "reference",
        "final_error_count",
        "final_warning_count",
        "initial_errors_by_kind",
        "errors_by_kind",
        "error_count_per_iteration",
        "input_tokens",
        "output_tokens",
        "llm_calls_without_usage",
        "tokens_by_step",
        "llm_calls",
        "reason",
    ];
    let mut got = keys.clone();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(got, want);
}

#[tokio::test]
async fn a_run_that_never_converges_stops_at_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(
        dir.path(),
        demo(script(vec![one_error()])),
        opts(3),
        "carry balls",
        None,
    )
    .unwrap();
    let r = e.run().await.unwrap();
    assert!(!r.completed);
    assert_eq!(r.correction_iterations, 3);
    assert_eq!(r.final_error_count, Some(1));
    assert!(r.reason.contains("iteration limit of 3"), "{}", r.reason);
    assert!(
        !dir.path().join("domain.pddl").exists(),
        "a model with errors is not compiled"
    );
    assert!(dir.path().join("model.json").exists());
    // Step 4 never ran: its fields are there, null.
    let text = std::fs::read_to_string(dir.path().join("report.json")).unwrap();
    report_has_one_schema(&text);
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in [
        "goal_reachable",
        "step4_status",
        "verdict",
        "plan_cost",
        "plan_improvement",
    ] {
        assert_eq!(report[k], serde_json::Value::Null, "{k}");
    }
}

#[tokio::test]
async fn unreadable_replies_are_recorded_and_fed_back() {
    let dir = tempfile::tempdir().unwrap();
    let truncated = CLEAN[..CLEAN.len() / 2].to_string();
    let s = Script {
        model: "I am sorry, I cannot produce JSON today.".into(),
        corrections: vec![truncated, String::new(), CLEAN.into()],
        ..script(vec![])
    };
    let mut e = Engine::start(dir.path(), demo(s), opts(15), "carry balls", None).unwrap();
    let r = e.run().await.unwrap();
    assert!(r.completed, "{r:?}");
    let ev = events(dir.path());
    let unreadable = ev
        .iter()
        .filter(|e| matches!(e, Event::ModelProposed { model: None, .. }))
        .count();
    assert_eq!(
        unreadable, 3,
        "the step-2 prose, the truncated JSON and the empty reply"
    );
    assert_eq!(r.correction_iterations, 3);
    // The step-2 reply was re-asked with the reason it failed.
    let second_model_prompt = ev
        .iter()
        .filter_map(|e| match e {
            Event::PromptSent {
                step: pddl_forge::pipeline::Step::Model,
                prompt,
                ..
            } => Some(prompt.clone()),
            _ => None,
        })
        .nth(1)
        .unwrap();
    assert!(
        second_model_prompt.contains("could not be used")
            && second_model_prompt.contains("cannot produce JSON")
    );
}

#[tokio::test]
async fn human_review_accepts_rejects_and_edits() {
    let dir = tempfile::tempdir().unwrap();
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut e = Engine::start(
        dir.path(),
        demo(script(vec![one_error()])),
        opts(15),
        "carry balls",
        None,
    )
    .unwrap()
    .with_progress(ptx)
    .with_commands(crx);
    // The reviewer folds the journaled events as the TUI does, and answers each review request.
    let reviewer = tokio::spawn(async move {
        let mut state = pddl_forge::pipeline::RunState::default();
        let mut seen = 0;
        while let Some(p) = prx.recv().await {
            match p {
                Progress::Event(ev) => state.apply(&ev),
                Progress::ReviewRequested => {
                    let d = match (&state.pending, seen) {
                        (Some(Pending::PlanText(t)), _) => {
                            Decision::Replace(format!("{t}\n(edited by a human)"))
                        }
                        (_, 1) => Decision::Accept,
                        (_, 2) => Decision::Reject {
                            note: Some("keep the move action".into()),
                            ask_again: true,
                        },
                        _ => Decision::Replace(CLEAN.to_string()),
                    };
                    seen += 1;
                    ctx.send(Command::Decide(d)).unwrap();
                }
                // Done: closing the command channel lets the engine return.
                Progress::Idle => break,
                _ => {}
            }
        }
        seen
    });
    let r = e.run().await.unwrap();
    drop(e);
    assert!(r.completed, "{r:?}");
    assert_eq!(reviewer.await.unwrap(), 4);
    let ev = events(dir.path());
    assert!(ev.iter().any(|e| matches!(e, Event::PlanTextAccepted { edited: true, text } if text.contains("edited by a human"))));
    assert!(ev.iter().any(|e| matches!(
        e,
        Event::ModelProposed {
            origin: Origin::Edit,
            ..
        }
    )));
    let note_prompt = ev
        .iter()
        .filter_map(|e| match e {
            Event::PromptSent { prompt, .. } if prompt.contains("keep the move action") => Some(()),
            _ => None,
        })
        .count();
    assert_eq!(
        note_prompt, 1,
        "the rejection note went into the next prompt"
    );
}

#[tokio::test]
async fn deterministic_repairs_run_before_an_llm_call() {
    let dir = tempfile::tempdir().unwrap();
    let mut o = opts(15);
    o.config.repairs = true;
    let mut e = Engine::start(
        dir.path(),
        demo(script(vec![CLEAN.into()])),
        o,
        "carry balls",
        None,
    )
    .unwrap();
    let r = e.run().await.unwrap();
    assert!(r.completed);
    let ev = events(dir.path());
    let repair = ev.iter().find_map(|e| match e {
        Event::ModelProposed {
            origin: Origin::Repair,
            edits,
            diagnostics,
            ..
        } => Some((edits.len(), diagnostics.clone())),
        _ => None,
    });
    let (edits, diags) = repair.expect("a repair proposal");
    assert!(
        edits >= 2,
        "wrong-type-form and the duplicate predicate at least"
    );
    assert!(!diags.iter().any(|d| d.code.as_str() == "wrong-type-form"));
}

#[tokio::test]
async fn reachability_feedback_goes_back_to_the_llm() {
    let dir = tempfile::tempdir().unwrap();
    // Clean, but with an action nobody needs (unused in the plan): feedback removes it.
    let extra = CLEAN.replace(
        "\"actions\": [",
        "\"actions\": [{\"signature\": \"spin(room: ROOM)\", \"preconditions\": [\"at_robby(room)\"], \"effects\": [\"at_robby(room)\"]}, ",
    );
    let s = Script {
        model: extra,
        feedback: vec![CLEAN.into()],
        ..script(vec![])
    };
    let mut o = opts(15);
    o.config.reachability_feedback = true;
    let mut e = Engine::start(dir.path(), demo(s), o, "carry balls", None).unwrap();
    let r = e.run().await.unwrap();
    assert!(r.completed);
    assert_eq!(r.action_count, 3);
    assert_eq!(r.involved_actions_rate, Some(1.0));
    let ev = events(dir.path());
    let fb = ev.iter().find_map(|e| match e {
        Event::PromptSent {
            step: pddl_forge::pipeline::Step::Feedback,
            prompt,
            ..
        } => Some(prompt.clone()),
        _ => None,
    });
    assert!(fb.expect("a feedback prompt").contains("spin"));
}

/// Gripper with `n` balls, all to be carried to room b: clean, and big enough that grounding it
/// reads the clock (every 64 steps).
fn gripper_with(n: usize) -> String {
    let balls: Vec<String> = (1..=n).map(|i| format!("ball{i}")).collect();
    let list = |f: &dyn Fn(&String) -> String| balls.iter().map(f).collect::<Vec<_>>().join(", ");
    CLEAN
        .replace(
            "\"ball1: BALL\", \"ball2: BALL\", \"ball3: BALL\"",
            &list(&|b| format!("\"{b}: BALL\"")),
        )
        .replace(
            "\"at(ball1, rooma)\", \"at(ball2, rooma)\", \"at(ball3, rooma)\"",
            &list(&|b| format!("\"at({b}, rooma)\"")),
        )
        .replace(
            "\"at(ball1, roomb)\", \"at(ball2, roomb)\", \"at(ball3, roomb)\"",
            &list(&|b| format!("\"at({b}, roomb)\"")),
        )
}

#[tokio::test]
async fn a_step_4_stopped_by_its_time_limit_is_no_finding_and_no_feedback() {
    let dir = tempfile::tempdir().unwrap();
    let model = gripper_with(40);
    assert!(pddl_forge::check::read_and_check(&model).1.is_empty());
    let s = Script {
        model,
        feedback: vec![CLEAN.into()],
        ..script(vec![])
    };
    let mut o = opts(15);
    o.config.reachability_feedback = true;
    o.plan_timeout = Duration::ZERO;
    let mut e = Engine::start(dir.path(), demo(s), o, "carry balls", None).unwrap();
    let r = e.run().await.unwrap();
    assert_eq!(
        r.step4_status,
        Some(pddl_forge::plan::Status::TimeLimit),
        "{r:?}"
    );
    // Neither a plan nor a proof: the goal's verdict is unknown, not "unreachable".
    assert_eq!(r.goal_reachable, None);
    assert!(r.completed, "{r:?}");
    assert!(r.reason.contains("no verdict on the goal"), "{}", r.reason);
    // No feedback round was spent on a goal that may well be reachable.
    assert!(
        !events(dir.path()).iter().any(|e| matches!(
            e,
            Event::PromptSent {
                step: pddl_forge::pipeline::Step::Feedback,
                ..
            }
        )),
        "a limit was fed back as a finding"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["goal_reachable"], serde_json::Value::Null);
    assert_eq!(report["step4_status"], "timeout");
    assert_eq!(report["plan_length"], serde_json::Value::Null);
    report_has_one_schema(&std::fs::read_to_string(dir.path().join("report.json")).unwrap());
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("- goal: unknown (timeout"), "{md}");
    assert!(!md.contains("unreachable"), "{md}");
}

#[test]
fn an_older_journals_goal_reachable_false_after_a_limit_reads_as_unknown() {
    // Older versions wrote `goal_reachable: plan found`; only a proof may read as unreachable.
    let line = |status: &str, verdict: &str, reachable: bool| {
        format!(
            r#"{{"event":"planned","job":1,"summary":{{"planner":"built-in","status":"{status}","message":"m","plan":[],"seconds":1.0,"verdict":"{verdict}","verdict_text":"t","goal_reachable":{reachable},"involved_actions_rate":null,"unused_actions":[],"unreachable_actions":[],"unreachable_goals":[],"findings":[],"fingerprint":"f"}}}}"#
        )
    };
    for (status, verdict, reachable, want) in [
        ("timeout", "relaxed-reachable", false, None),
        ("memory-limit", "", false, None),
        ("cancelled", "", false, None),
        ("error", "", false, None),
        ("unsolvable", "relaxed-reachable", false, Some(false)),
        ("memory-limit", "goal-unreachable", false, Some(false)),
        ("solved", "valid", true, Some(true)),
        // An edited line cannot claim what its status does not prove.
        ("timeout", "", true, None),
    ] {
        let e: Event = serde_json::from_str(&line(status, verdict, reachable)).unwrap();
        let s = pddl_forge::pipeline::RunState::replay([&e]);
        let got = s.step4.as_ref().unwrap().goal_reachable;
        assert_eq!(got, want, "{status} {verdict} {reachable}");
        assert_eq!(
            s.step4.as_ref().unwrap().has_findings(),
            want == Some(false),
            "{status}"
        );
    }
}

#[tokio::test]
async fn a_run_killed_at_any_event_resumes_to_the_same_result() {
    // Reference run.
    let reference = tempfile::tempdir().unwrap();
    let mut e = Engine::start(
        reference.path(),
        demo(script(vec![one_error(), CLEAN.into()])),
        opts(15),
        "carry balls",
        None,
    )
    .unwrap();
    let expected = e.run().await.unwrap();
    drop(e);
    let full = std::fs::read(reference.path().join("journal.jsonl")).unwrap();
    let lines: Vec<usize> = full
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .map(|(i, _)| i + 1)
        .collect();
    // Cut the journal after each complete event, and in the middle of the next one (a torn write).
    for (k, &end) in lines.iter().enumerate().take(lines.len() - 1) {
        let dir = tempfile::tempdir().unwrap();
        let torn = (end + lines[k + 1]) / 2;
        std::fs::write(dir.path().join("journal.jsonl"), &full[..torn]).unwrap();
        let mut e = Engine::resume(
            dir.path(),
            demo(script(vec![one_error(), CLEAN.into()])),
            opts(15),
        )
        .unwrap();
        let got = e.run().await.unwrap();
        assert_eq!(
            got.error_count_per_iteration, expected.error_count_per_iteration,
            "cut after event {k}"
        );
        assert_eq!(got.completed, expected.completed);
        assert_eq!(
            got.correction_iterations, expected.correction_iterations,
            "cut after event {k}"
        );
        assert_eq!(
            std::fs::read_to_string(dir.path().join("plan.txt")).unwrap(),
            std::fs::read_to_string(reference.path().join("plan.txt")).unwrap()
        );
    }
}

#[tokio::test]
async fn progress_streams_text_and_events() {
    let dir = tempfile::tempdir().unwrap();
    let (tx, mut rx) = mpsc::unbounded_channel();
    let mut e = Engine::start(
        dir.path(),
        demo(script(vec![CLEAN.into()])),
        opts(15),
        "carry balls",
        None,
    )
    .unwrap()
    .with_progress(tx);
    e.run().await.unwrap();
    drop(e);
    let mut deltas = String::new();
    let mut n_events = 0;
    while let Ok(p) = rx.try_recv() {
        match p {
            Progress::Delta {
                step: pddl_forge::pipeline::Step::Plan,
                text,
            } => deltas.push_str(&text),
            Progress::Event(_) => n_events += 1,
            _ => {}
        }
    }
    assert!(deltas.starts_with("Initial state"), "{deltas}");
    assert!(n_events > 5);
}

#[tokio::test]
async fn cancellation_leaves_a_resumable_session() {
    let dir = tempfile::tempdir().unwrap();
    let cancel = pddl_forge::llm::CancellationToken::new();
    let slow = Backend::Demo(Demo {
        script: script(vec![CLEAN.into()]),
        chunk_delay: Duration::from_millis(20),
    });
    let mut e = Engine::start(dir.path(), slow, opts(15), "carry balls", None)
        .unwrap()
        .with_cancel(cancel.clone());
    let c2 = cancel.clone();
    tokio::spawn(async move {
        tokio::time::sleep(Duration::from_millis(100)).await;
        c2.cancel();
    });
    assert!(matches!(
        e.run().await,
        Err(pddl_forge::pipeline::EngineError::Cancelled)
    ));
    drop(e);
    let mut e = Engine::resume(dir.path(), demo(script(vec![CLEAN.into()])), opts(15)).unwrap();
    assert!(e.run().await.unwrap().completed);
}

/// A model opened from PDDL files with a fault the import repaired (tyreworld's actions use
/// objects only its problem declares): the fault is a diagnostic of the opened model, so the
/// diagnostics pane (the current model's diagnostics) and report.md list it.
#[tokio::test]
async fn faults_of_opened_pddl_files_stay_diagnostics_of_the_model() {
    use pddl_forge::pddl::{import, Source};
    let read = |rel: &str| Source::new(rel, util::read(&util::bench(rel)));
    let m = import(
        &read("tyreworld/domain.pddl"),
        Some(&read("tyreworld/p01.pddl")),
    )
    .unwrap()
    .model;
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(dir.path(), demo(script(vec![])), opts(3), "tyres", None).unwrap();
    e.open_model(&pddl_forge::model::to_json_string(&m), "tyreworld")
        .unwrap();
    let cur = e.state().current.as_ref().expect("the opened model");
    assert!(
        cur.diagnostics
            .iter()
            .any(|d| d.code.as_str() == "undeclared-constant"),
        "{:#?}",
        cur.diagnostics
    );
    let files = pddl_forge::pipeline::outputs::files(e.state());
    let md = &files.iter().find(|(n, _)| n == "report.md").unwrap().1;
    assert!(md.contains("[undeclared-constant] /constants/0"), "{md}");
}

/// A model opened from a file, with no LLM call, is not reported as made by the demo provider:
/// report.md says no LLM was called and report.json has no provider (null) and no scripted replay.
#[tokio::test]
async fn an_opened_model_is_not_reported_as_made_by_a_provider() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(dir.path(), demo(script(vec![])), opts(3), "(opened)", None).unwrap();
    e.open_model(CLEAN, "gripper.json").unwrap();
    let files = pddl_forge::pipeline::outputs::files(e.state());
    let get = |name: &str| &files.iter().find(|(n, _)| n == name).unwrap().1;
    let md = get("report.md");
    assert!(md.contains("LLM: none was called"), "{md}");
    assert!(!md.contains("demo"), "{md}");
    let report: serde_json::Value = serde_json::from_str(get("report.json")).unwrap();
    assert!(report["provider"].is_null(), "{report:#}");
    assert!(report["model"].is_null(), "{report:#}");
    assert_eq!(report["scripted_replay"], false);
}
