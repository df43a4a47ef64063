//! Session files under pressure: two starts racing for one directory, a start or resume refused while
//! another process holds the lock, session files that are symbolic links, temporaries left by an
//! interrupted save, and journal lines that do not decode (refused with their line number, nothing
//! truncated or written).
#![allow(clippy::unwrap_used)]

use pddl_forge::llm::{Provider, ProviderKind, ProviderSettings, Secret};
use pddl_forge::pipeline::journal::Journal;
use pddl_forge::pipeline::{
    Backend, Demo, Engine, EngineOptions, Event, ExportedFile, Origin, PlanSummary, Script, Step,
    Verdict,
};
use std::fs::{self, File, OpenOptions};
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Barrier};

const TEMP: &str = ".pddl-forge-k3Xq9Z.tmp";

fn demo() -> Backend {
    let mut d = Demo::new(Script::shipped("gripper").unwrap());
    d.chunk_delay = std::time::Duration::ZERO;
    Backend::Demo(d)
}

/// A live backend that is never called (nothing listens there): resumes are refused before.
fn live() -> Backend {
    let mut s = ProviderSettings::new(ProviderKind::OpenAi, "http://127.0.0.1:9/v1", "gpt-mock");
    s.api_key = Some(Secret::new("sk-never-sent"));
    Backend::Live(Provider::from_settings(&s).unwrap())
}

fn start(dir: &Path) -> Result<Engine, String> {
    Engine::start(dir, demo(), EngineOptions::default(), "carry balls", None)
        .map_err(|e| e.to_string())
}

fn resume(dir: &Path, backend: Backend) -> Result<Engine, String> {
    Engine::resume(dir, backend, EngineOptions::default()).map_err(|e| e.to_string())
}

/// Holds the lock of session `dir` as another pddl-forge process would.
fn hold_lock(dir: &Path) -> File {
    fs::create_dir_all(dir).unwrap();
    let f = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(dir.join("session.lock"))
        .unwrap();
    f.try_lock().unwrap();
    f
}

/// Every file in `dir` (recursively) with its bytes, links as their targets: what a refusal must
/// leave exactly as it was.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let t = e.file_type().unwrap();
            if t.is_dir() {
                todo.push(p);
            } else if t.is_symlink() {
                let target = fs::read_link(&p).unwrap();
                out.push((p, target.as_os_str().as_encoded_bytes().to_vec()));
            } else {
                out.push((p.clone(), fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// A session stopped just after it started, killed in the middle of its next line, with a
/// temporary left by an interrupted save.
fn interrupted_session(dir: &Path) {
    drop(start(dir).unwrap());
    let mut j = OpenOptions::new()
        .append(true)
        .open(dir.join("journal.jsonl"))
        .unwrap();
    std::io::Write::write_all(&mut j, b"{\"event\":\"prompt_sent\",\"st").unwrap();
    fs::write(dir.join(TEMP), "half a model").unwrap();
}

fn run_started_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .unwrap_or_default()
        .lines()
        .filter(|l| l.contains("\"run_started\""))
        .count()
}

#[test]
fn two_starts_racing_for_one_directory_make_one_session() {
    for trial in 0..60 {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("session");
        let barrier = Arc::new(Barrier::new(2));
        let racers: Vec<_> = (0..2)
            .map(|_| {
                let (dir, barrier) = (dir.clone(), barrier.clone());
                std::thread::spawn(move || {
                    barrier.wait();
                    // Dropped at once: the lock is free again while the other racer may still wait.
                    Engine::start(&dir, demo(), EngineOptions::default(), "carry balls", None)
                        .map(drop)
                        .map_err(|e| e.to_string())
                })
            })
            .collect();
        let results: Vec<_> = racers.into_iter().map(|t| t.join().unwrap()).collect();
        let started = results.iter().filter(|r| r.is_ok()).count();
        assert_eq!(started, 1, "trial {trial}: {results:?}");
        assert_eq!(run_started_lines(&dir), 1, "trial {trial}: {results:?}");
        let refusal = results.iter().find_map(|r| r.as_ref().err()).unwrap();
        assert!(
            refusal.contains("already holds a session") || refusal.contains("in use"),
            "trial {trial}: {refusal}"
        );
    }
}

#[test]
fn a_start_is_refused_while_another_process_holds_the_lock_and_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let lock = hold_lock(&dir);
    let err = start(&dir).err().unwrap();
    assert!(
        err.contains("in use by another pddl-forge process"),
        "{err}"
    );
    assert!(!dir.join("journal.jsonl").exists());
    drop(lock);
    start(&dir).unwrap();
}

#[test]
fn a_start_waiting_for_the_lock_sees_the_session_its_holder_made() {
    // The holder creates the session while the start waits for the lock, then lets go: the start
    // decides only once it holds the lock, so it refuses (whether it waited long enough or not).
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let lock = hold_lock(&dir);
    let d = dir.clone();
    let waiting = std::thread::spawn(move || start(&d).map(drop));
    std::thread::sleep(std::time::Duration::from_millis(100));
    fs::write(
        dir.join("journal.jsonl"),
        "{\"event\":\"run_started\",\"version\":\"0\",\"goal\":\"g\",\"scenario\":null,\
         \"provider\":\"demo\",\"model\":\"m\",\"max_iterations\":15,\"repairs\":false,\
         \"reachability_feedback\":false}\n",
    )
    .unwrap();
    drop(lock);
    let err = waiting.join().unwrap().err().unwrap();
    assert!(
        err.contains("already holds a session") || err.contains("in use"),
        "{err}"
    );
    assert_eq!(run_started_lines(&dir), 1);
}

#[test]
fn a_refused_resume_changes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    interrupted_session(&dir);
    let before = snapshot(&dir);

    // Locked.
    let lock = hold_lock(&dir);
    let err = resume(&dir, demo()).err().unwrap();
    assert!(err.contains("in use"), "{err}");
    drop(lock);
    assert_eq!(snapshot(&dir), before);

    // Another provider than the one the session was made with.
    let err = resume(&dir, live()).err().unwrap();
    assert!(
        err.contains("was made with the demo provider, not openai (gpt-mock at"),
        "{err}"
    );
    assert_eq!(snapshot(&dir), before);

    // No run: only a torn first line.
    let empty = root.path().join("empty");
    fs::create_dir(&empty).unwrap();
    fs::write(empty.join("journal.jsonl"), "{\"event\":\"run_sta").unwrap();
    fs::write(empty.join(TEMP), "x").unwrap();
    fs::write(empty.join("session.lock"), "").unwrap();
    let empty_before = snapshot(&empty);
    for err in [
        resume(&empty, demo()).err().unwrap(),
        Engine::recorded(&empty).err().unwrap().to_string(),
    ] {
        assert!(err.contains("holds no run to resume"), "{err}");
    }
    assert_eq!(snapshot(&empty), empty_before);

    // No session at all: nothing is created.
    let none = root.path().join("none");
    assert!(resume(&none, demo())
        .err()
        .unwrap()
        .contains("holds no run"));
    assert!(!none.exists());

    // The same session resumes once nothing stands in the way: the torn tail is cut, the
    // temporary removed, and the resume journaled on a line of its own.
    let e = resume(&dir, demo()).unwrap();
    drop(e);
    assert!(!dir.join(TEMP).exists());
    let journal = fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    assert!(journal.ends_with('\n'), "{journal}");
    assert!(!journal.contains("\"st{"), "{journal}");
    assert_eq!(
        pddl_forge::pipeline::journal::replay(&dir)
            .unwrap()
            .events
            .len(),
        2
    );
}

#[test]
fn a_line_that_does_not_decode_refuses_the_resume_with_its_line_number() {
    let root = tempfile::tempdir().unwrap();
    for (bad, why) in [
        ("this is not json", "expected"),
        (
            "{\"event\":\"teleported\",\"to\":\"mars\"}",
            "unknown variant `teleported`",
        ),
        (
            "{\"event\":\"decided\",\"iteration\":\"two\"}",
            "invalid type",
        ),
    ] {
        let dir = root.path().join(format!("s{}", bad.len()));
        interrupted_session(&dir);
        // The bad line becomes line 2, between the start and the torn tail.
        let text = fs::read_to_string(dir.join("journal.jsonl")).unwrap();
        let (first, torn) = text.split_at(text.find('\n').unwrap() + 1);
        fs::write(dir.join("journal.jsonl"), format!("{first}{bad}\n{torn}")).unwrap();
        let before = snapshot(&dir);
        for err in [
            Engine::recorded(&dir).err().unwrap().to_string(),
            resume(&dir, demo()).err().unwrap(),
        ] {
            assert!(err.contains("journal.jsonl line 2: "), "{bad}: {err}");
            assert!(err.contains(why), "{bad}: {err}");
        }
        assert_eq!(snapshot(&dir), before, "{bad}");
    }
}

fn forge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .env_remove("OPENAI_BASE_URL")
        .env_remove("PDDL_FORGE_PROVIDER")
        .env("XDG_CONFIG_HOME", "/nonexistent-pddl-forge-test")
        .output()
        .unwrap()
}

#[test]
fn the_command_line_and_the_tui_refuse_such_a_resume_with_exit_2() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    interrupted_session(&dir);
    let mut j = OpenOptions::new()
        .append(true)
        .open(dir.join("journal.jsonl"))
        .unwrap();
    std::io::Write::write_all(&mut j, b"\n").unwrap(); // the torn tail is now a complete bad line
    let before = snapshot(&dir);
    let d = dir.to_str().unwrap();
    for args in [vec!["run", "--resume", d], vec!["tui", "--resume", d]] {
        let o = forge(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("journal.jsonl line 2: "),
            "{args:?}: {stderr}"
        );
    }
    // Held by another process: refused, nothing touched.
    let lock = hold_lock(&dir);
    let o = forge(&["run", "--scenario", "gripper", "--out", d]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("in use"));
    drop(lock);
    assert_eq!(snapshot(&dir), before);
}

#[test]
fn session_files_are_never_written_through_a_symbolic_link() {
    let root = tempfile::tempdir().unwrap();
    let outside = root.path().join("outside.txt");
    fs::write(&outside, "precious").unwrap();
    let nowhere = root.path().join("nowhere");
    for name in ["journal.jsonl", "session.lock"] {
        for target in [&outside, &nowhere] {
            let dir = root
                .path()
                .join(format!("{name}-{}", target.file_name().unwrap().display()));
            fs::create_dir(&dir).unwrap();
            symlink(target, dir.join(name)).unwrap();
            let err = start(&dir).err().unwrap();
            assert!(err.contains("a symbolic link"), "{name}: {err}");
            assert!(err.contains(name), "{name}: {err}");
            if name == "journal.jsonl" {
                let err = resume(&dir, demo()).err().unwrap();
                assert!(err.contains("a symbolic link"), "{name}: {err}");
                let err = Engine::recorded(&dir).err().unwrap().to_string();
                assert!(err.contains("a symbolic link"), "{name}: {err}");
            }
            assert_eq!(fs::read_to_string(&outside).unwrap(), "precious");
            assert!(
                !nowhere.exists(),
                "{name}: a dangling link's target was created"
            );
        }
    }
    // A lock file that became a link after the session was made refuses its resume.
    let dir = root.path().join("relinked");
    drop(start(&dir).unwrap());
    fs::remove_file(dir.join("session.lock")).unwrap();
    symlink(&outside, dir.join("session.lock")).unwrap();
    let err = resume(&dir, demo()).err().unwrap();
    assert!(
        err.contains("session.lock") && err.contains("a symbolic link"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(&outside).unwrap(), "precious");
}

#[test]
fn a_whole_run_replaces_linked_outputs_and_leaves_their_targets_alone() {
    let root = tempfile::tempdir().unwrap();
    let outside = root.path().join("outside.txt");
    fs::write(&outside, "precious").unwrap();
    let dir = root.path().join("session");
    fs::create_dir(&dir).unwrap();
    for name in ["model.json", "domain.pddl", "report.json"] {
        symlink(&outside, dir.join(name)).unwrap();
    }
    let mut e = start(&dir).unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let report = rt.block_on(e.run()).unwrap();
    assert!(report.completed, "{}", report.reason);
    drop(e);
    assert_eq!(fs::read_to_string(&outside).unwrap(), "precious");
    for name in ["model.json", "domain.pddl", "report.json"] {
        let m = fs::symlink_metadata(dir.join(name)).unwrap();
        assert!(
            m.file_type().is_file(),
            "{name} is a file of the session now"
        );
    }
}

#[test]
fn step_4_does_not_write_the_fast_downward_files_through_a_link() {
    let root = tempfile::tempdir().unwrap();
    let outside = root.path().join("outside.txt");
    fs::write(&outside, "precious").unwrap();
    fs::create_dir(root.path().join("fd")).unwrap();
    symlink(&outside, root.path().join("fd/problem.pddl")).unwrap();
    let text = include_str!("../fixtures/models/gripper.json");
    let model = pddl_forge::model::read_model(text).model.unwrap();
    let planner = pddl_forge::plan::Planner::FastDownward(root.path().join("no-driver.py"));
    let limits = pddl_forge::plan::Limits::with_timeout(std::time::Duration::from_secs(30));
    let r = pddl_forge::plan::step4(&model, &planner, &limits, root.path());
    match &r.outcome {
        pddl_forge::plan::Outcome::Error(m) => {
            assert!(
                m.contains("problem.pddl") && m.contains("a symbolic link"),
                "{m}"
            )
        }
        o => panic!("expected a refusal, got {o:?}"),
    }
    assert_eq!(fs::read_to_string(&outside).unwrap(), "precious");
}

#[test]
fn step_4_does_not_write_into_a_linked_fast_downward_directory() {
    let root = tempfile::tempdir().unwrap();
    let elsewhere = root.path().join("elsewhere");
    fs::create_dir(&elsewhere).unwrap();
    let session = root.path().join("session");
    fs::create_dir(&session).unwrap();
    symlink(&elsewhere, session.join("fd")).unwrap();
    let text = include_str!("../fixtures/models/gripper.json");
    let model = pddl_forge::model::read_model(text).model.unwrap();
    let planner = pddl_forge::plan::Planner::FastDownward(root.path().join("no-driver.py"));
    let limits = pddl_forge::plan::Limits::with_timeout(std::time::Duration::from_secs(30));
    let r = pddl_forge::plan::step4(&model, &planner, &limits, &session);
    match &r.outcome {
        pddl_forge::plan::Outcome::Error(m) => assert!(m.contains("a symbolic link"), "{m}"),
        o => panic!("expected a refusal, got {o:?}"),
    }
    assert_eq!(
        fs::read_dir(&elsewhere).unwrap().count(),
        0,
        "nothing written there"
    );
}

#[test]
fn a_journal_without_one_complete_event_is_no_session() {
    // A start killed before its first event was synced leaves an empty journal, or a torn first
    // line: a new start may begin there; a journal with one complete event is a session.
    for left in ["", "{\"event\":\"run_st"] {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("session");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("journal.jsonl"), left).unwrap();
        let e = start(&dir).expect("a start over a journal with no event");
        drop(e);
        assert_eq!(run_started_lines(&dir), 1, "{left:?}");
        assert!(start(&dir).is_err(), "now it holds a session");
    }
}

#[test]
fn a_start_in_a_directory_removes_temporaries_an_interrupted_save_left() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    fs::create_dir(&dir).unwrap();
    fs::write(dir.join(TEMP), "half").unwrap();
    fs::write(dir.join("notes.tmp"), "the user's").unwrap();
    drop(start(&dir).unwrap());
    assert!(!dir.join(TEMP).exists());
    assert!(dir.join("notes.tmp").exists());
}

/// The journal name of an event's variant. Exhaustive on purpose: a new variant does not compile
/// until it is named here, and the round trip below then fails until it builds one.
fn variant(e: &Event) -> &'static str {
    match e {
        Event::RunStarted { .. } => "run_started",
        Event::PromptSent { .. } => "prompt_sent",
        Event::ResponseReceived { .. } => "response_received",
        Event::LlmFailed { .. } => "llm_failed",
        Event::LlmCancelled { .. } => "llm_cancelled",
        Event::PlanTextProposed { .. } => "plan_text_proposed",
        Event::PlanTextAccepted { .. } => "plan_text_accepted",
        Event::ModelProposed { .. } => "model_proposed",
        Event::Decided { .. } => "decided",
        Event::NothingToRepair { .. } => "nothing_to_repair",
        Event::RolledBack { .. } => "rolled_back",
        Event::Continued { .. } => "continued",
        Event::Step4Started { .. } => "step4_started",
        Event::Planned { .. } => "planned",
        Event::ExportStarted { .. } => "export_started",
        Event::Exported { .. } => "exported",
        Event::RunFinished { .. } => "run_finished",
        Event::FeedbackChosen { .. } => "feedback_chosen",
        Event::SuiteChosen { .. } => "suite_chosen",
        Event::ReferenceChosen { .. } => "reference_chosen",
        Event::AlignmentChosen { .. } => "alignment_chosen",
        Event::Resumed { .. } => "resumed",
    }
}
const VARIANTS: usize = 22;

/// One of every event, with the awkward values a run writes (line breaks, floats, absent options,
/// real diagnostics and repair edits).
fn every_event() -> Vec<Event> {
    let broken = include_str!("../fixtures/models/gripper-llm-mistakes.json");
    let (json, diagnostics) = pddl_forge::check::read_and_check(broken);
    let model = pddl_forge::model::read_model(broken).model.unwrap();
    let edits = pddl_forge::check::repair(&model).edits;
    assert!(!diagnostics.is_empty() && !edits.is_empty());
    let summary = PlanSummary {
        planner: pddl_forge::planner_kind::PlannerKind::Builtin,
        status: pddl_forge::plan::Status::MemoryLimit,
        message: "over \"the\" limit\n".into(),
        plan: vec!["(move rooma roomb)".into()],
        cost: Some(pddl_forge::plan::PlanCost {
            value: 7,
            kind: pddl_forge::plan::CostKind::General,
        }),
        improvement: None,
        seconds: 1.192_389_142_000_000_1,
        verdict: Some(pddl_forge::plan::Verdict::GoalUnreachable),
        verdict_text: "no plan".into(),
        goal_reachable: None,
        involved_actions_rate: Some(2.0 / 3.0),
        unused_actions: vec!["drop".into()],
        unreachable_actions: vec![],
        unreachable_goals: vec!["at(ball1, roomb)".into()],
        findings: diagnostics.clone(),
        fingerprint: Some("ab12".into()),
        model_at: Some(3),
        interrupted: true,
        behaviour: Some(Box::new(
            pddl_forge::pipeline::behaviour_check::BehaviourSummary {
                suite: "/tmp/s.ptest.json".into(),
                error: None,
                cases: vec![pddl_forge::pipeline::behaviour_check::CaseLine {
                    label: "no \"drop\"\tfirst".into(),
                    status: pddl_forge::behaviour::CaseStatus::Fail,
                    expect: "invalid".into(),
                    evidence: pddl_forge::behaviour::Evidence {
                        summary: "All 1 step applies.".into(),
                        failing_step: Some(1),
                        goals_left_false: vec!["at(ball1, roomb)".into()],
                        ..Default::default()
                    },
                }],
                passed: 0,
                failed: 1,
                unknown: 0,
            },
        )),
        reference: Some(Box::new(
            pddl_forge::pipeline::behaviour_check::ReferenceCheck {
                domain: "/tmp/ref.pddl".into(),
                problem: None,
                verdict: pddl_forge::behaviour::Verdict::Differs,
                agreement: Some((0.5, 1.0)),
                witnesses: vec![pddl_forge::pipeline::behaviour_check::WitnessLine {
                    kind: "step".into(),
                    candidate_plan: vec!["(drop ball1 rooma left)".into()],
                    reference_plan: vec!["(drop ball1 rooma left)".into()],
                    accepted_by: "candidate".into(),
                    diverges_at: 1,
                    literal: Some("carry(ball1, left)".into()),
                    detail: "the reference refuses step 1".into(),
                }],
                message: "explored".into(),
                alignment: None,
            },
        )),
        previous: None,
    };
    vec![
        Event::RunStarted {
            version: "0.1.0".into(),
            goal: "carry\nballs ✓".into(),
            scenario: None,
            provider: pddl_forge::llm::ProviderKind::OpenAi,
            model: "gpt".into(),
            max_iterations: 15,
            repairs: true,
            reachability_feedback: false,
            base_url: Some("http://localhost:8080/v1".into()),
            tests: Some("/tmp/s.ptest.json".into()),
            reference: vec!["/tmp/ref.pddl".into()],
            align: Some("/tmp/align.json".into()),
        },
        Event::PromptSent {
            step: Step::Feedback,
            iteration: 2,
            prompt: "fix {{this}}".into(),
        },
        Event::ResponseReceived {
            step: Step::Correct,
            iteration: 1,
            text: broken.into(),
            input_tokens: Some(u64::MAX),
            output_tokens: None,
            seconds: 0.1 + 0.2,
            attempts: 3,
            cut_off_at: Some(1 << 20),
        },
        Event::LlmFailed {
            step: Step::Plan,
            iteration: 0,
            error: "HTTP 503".into(),
            seconds: 1e-9,
            kind: pddl_forge::pipeline::event::FailureKind::Auth,
        },
        Event::LlmCancelled {
            step: Step::Correct,
            iteration: 3,
            seconds: 0.25,
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::PlanTextProposed {
            text: "plan".into(),
            edited: true,
            unusable: Some("the reply is empty".into()),
        },
        Event::PlanTextAccepted {
            text: String::new(),
            edited: false,
        },
        Event::ModelProposed {
            iteration: 1,
            origin: Origin::Repair,
            model: json,
            raw: Some("{ not json".into()),
            diagnostics,
            edits,
        },
        Event::Decided {
            iteration: 1,
            verdict: Verdict::Reject {
                note: Some("use upper case".into()),
                ask_again: true,
            },
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::NothingToRepair { iteration: 4 },
        Event::RolledBack {
            to: 2,
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::Continued {
            max_iterations: 30,
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::Step4Started {
            job: 7,
            planner: pddl_forge::planner_kind::PlannerKind::FastDownward,
            timeout_seconds: 30.0,
            memory_bytes: None,
            fingerprint: "ab12".into(),
        },
        Event::Planned {
            job: Some(7),
            summary,
        },
        Event::ExportStarted {
            dir: "/tmp/out ✓".into(),
            files: vec![],
            fingerprint: None,
        },
        Event::Exported {
            dir: "/tmp/out".into(),
            files: vec![ExportedFile {
                name: "model.json".into(),
                sha256: "00ff".into(),
                bytes: 12,
            }],
            fingerprint: Some("ab12".into()),
        },
        Event::RunFinished {
            completed: false,
            reason: "the iteration limit".into(),
        },
        Event::FeedbackChosen {
            fingerprint: "ab12".into(),
            items: vec![
                pddl_forge::pipeline::behaviour_feedback::ChosenItem::Case {
                    index: 0,
                    label: "no \"drop\"\tfirst".into(),
                },
                pddl_forge::pipeline::behaviour_feedback::ChosenItem::Change { index: 3 },
            ],
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::SuiteChosen {
            tests: None,
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::ReferenceChosen {
            reference: vec!["/tmp/ref ✓.pddl".into(), "/tmp/p.pddl".into()],
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::AlignmentChosen {
            fingerprint: "ab12".into(),
            alignment: Some({
                let mut a = pddl_forge::behaviour::Alignment::default();
                a.predicates
                    .insert("at-robby".into(), Some("at robby ✓".into()));
                a.actions.insert("pick".into(), None);
                a
            }),
            by: pddl_forge::pipeline::Actor::Human,
        },
        Event::Resumed {
            version: "0.1.0".into(),
        },
    ]
}

#[test]
fn every_event_this_version_writes_reads_back_from_the_journal() {
    let events = every_event();
    let names: std::collections::BTreeSet<_> = events.iter().map(variant).collect();
    assert_eq!(names.len(), VARIANTS, "one of each variant: {names:?}");
    let dir = tempfile::tempdir().unwrap();
    let mut journal = Journal::create(dir.path()).unwrap();
    for e in &events {
        journal.append(e).unwrap();
    }
    drop(journal);
    let back = pddl_forge::pipeline::journal::read::<Event>(dir.path()).unwrap();
    assert_eq!(back.truncated_tail, 0);
    assert_eq!(back.events, events);
    // Each line is tagged with the variant's name.
    let text = fs::read_to_string(dir.path().join("journal.jsonl")).unwrap();
    for (line, e) in text.lines().zip(&events) {
        assert!(
            line.starts_with(&format!("{{\"event\":\"{}\"", variant(e))),
            "{line}"
        );
    }
}

fn live_with(base_url: &str, model: &str) -> Backend {
    let mut s = ProviderSettings::new(ProviderKind::OpenAi, base_url, model);
    s.api_key = Some(Secret::new("sk-never-sent"));
    Backend::Live(Provider::from_settings(&s).unwrap())
}

#[test]
fn the_engine_resumes_only_with_the_recorded_provider_model_and_base_url() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let e = Engine::start(&dir, live(), EngineOptions::default(), "carry balls", None).unwrap();
    drop(e);
    let before = snapshot(&dir);
    for (backend, what) in [
        (
            live_with("http://127.0.0.1:9/v1", "gpt-other"),
            "another model",
        ),
        (
            live_with("http://127.0.0.1:10/v1", "gpt-mock"),
            "another API root",
        ),
        (demo(), "another provider"),
    ] {
        let err = resume(&dir, backend).err().expect(what);
        assert!(
            err.contains("was made with openai (gpt-mock at http://127.0.0.1:9/v1)"),
            "{what}: {err}"
        );
        assert_eq!(
            snapshot(&dir),
            before,
            "{what}: a refused resume changes nothing"
        );
    }
    // The same provider, model and API root (a trailing slash is the same root).
    assert!(resume(&dir, live_with("http://127.0.0.1:9/v1/", "gpt-mock")).is_ok());
}
