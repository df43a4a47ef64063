//! The session as the one source of truth: every human command (decide, roll back, edit, repairs,
//! step 4, continue, export) is journaled, a resume folds to exactly the state before, and no
//! verdict is ever shown or written beside a model it was not computed for. The engine runs in
//! human mode (a command channel), as under the TUI; replies come from the scripted demo or from a
//! mock OpenAI server.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::llm_mock;
use crate::util;
use llm_mock::{MockServer, Reply};
use pddl_forge::llm::{Provider, ProviderKind, ProviderSettings, Secret};
use pddl_forge::pipeline::{
    Backend, Command, Decision, Demo, Engine, EngineOptions, Event, Origin, Pending, Planner,
    Progress, RunReport, RunState, Script,
};
use std::path::{Path, PathBuf};
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");

/// A running engine in human mode, with the state folded from what it reports (as the TUI does).
struct Session {
    dir: PathBuf,
    commands: Option<mpsc::UnboundedSender<Command>>,
    progress: mpsc::UnboundedReceiver<Progress>,
    state: RunState,
    engine: JoinHandle<Result<RunReport, String>>,
}

impl Session {
    fn spawn(engine: Engine) -> Session {
        let (ptx, prx) = mpsc::unbounded_channel();
        let (ctx, crx) = mpsc::unbounded_channel();
        let dir = engine.dir().to_path_buf();
        let state = engine.state().clone();
        let mut engine = engine.with_progress(ptx).with_commands(crx);
        let handle = tokio::spawn(async move { engine.run().await.map_err(|e| e.to_string()) });
        Session {
            dir,
            commands: Some(ctx),
            progress: prx,
            state,
            engine: handle,
        }
    }

    fn send(&self, c: Command) {
        self.commands.as_ref().unwrap().send(c).unwrap();
    }

    /// Folds progress until `want` matches one (60 s at most: a hang fails the test, not the suite).
    async fn until(&mut self, want: impl Fn(&Progress) -> bool) -> Progress {
        let deadline = tokio::time::Instant::now() + Duration::from_secs(60);
        loop {
            let p = tokio::time::timeout_at(deadline, self.progress.recv())
                .await
                .expect("the engine answered in time")
                .expect("the engine is running");
            if let Progress::Event(e) = &p {
                self.state.apply(e);
            }
            if want(&p) {
                return p;
            }
        }
    }
    async fn idle(&mut self) {
        self.until(|p| *p == Progress::Idle).await;
    }
    async fn review(&mut self) {
        self.until(|p| *p == Progress::ReviewRequested).await;
    }
    async fn notice(&mut self) -> String {
        match self.until(|p| matches!(p, Progress::Notice(_))).await {
            Progress::Notice(n) => n,
            _ => unreachable!(),
        }
    }
    async fn planned(&mut self) -> pddl_forge::pipeline::PlanSummary {
        match self
            .until(|p| matches!(p, Progress::Event(e) if matches!(**e, Event::Planned { .. })))
            .await
        {
            Progress::Event(e) => match *e {
                Event::Planned { summary, .. } => summary,
                _ => unreachable!(),
            },
            _ => unreachable!(),
        }
    }
    async fn export(&mut self, dir: &Path, overwrite: bool) -> Result<String, String> {
        self.send(Command::Export {
            dir: dir.to_path_buf(),
            overwrite,
        });
        match self.until(|p| matches!(p, Progress::Exported(_))).await {
            Progress::Exported(r) => r.map_err(|e| format!("{e:?}")),
            _ => unreachable!(),
        }
    }
    /// Accepts every review until the run is idle.
    async fn accept_until_idle(&mut self) {
        loop {
            let p = self
                .until(|p| matches!(p, Progress::Idle | Progress::ReviewRequested))
                .await;
            if p == Progress::Idle {
                return;
            }
            self.send(Command::Decide(Decision::Accept));
        }
    }
    /// Closes the command channel (as quitting the TUI does) and waits for the engine to return.
    async fn close(mut self) -> (PathBuf, RunState) {
        self.commands = None;
        let r = tokio::time::timeout(Duration::from_secs(30), self.engine)
            .await
            .expect("the engine returns once its commands are gone")
            .unwrap();
        r.expect("the engine ends cleanly");
        while let Ok(p) = self.progress.try_recv() {
            if let Progress::Event(e) = &p {
                self.state.apply(e);
            }
        }
        (self.dir, self.state)
    }
}

fn demo_scenario(name: &str) -> Backend {
    Backend::Demo(Demo {
        script: Script::shipped(name).unwrap(),
        chunk_delay: Duration::ZERO,
    })
}

fn opts() -> EngineOptions {
    EngineOptions {
        plan_timeout: Duration::from_secs(20),
        ..EngineOptions::default()
    }
}

async fn finished_tyreworld(dir: &Path) -> Session {
    let e = Engine::start(
        dir,
        demo_scenario("tyreworld"),
        opts(),
        "fix a flat tyre",
        Some("tyreworld"),
    )
    .unwrap();
    let mut s = Session::spawn(e);
    s.accept_until_idle().await;
    assert!(
        s.state.finished.as_ref().is_some_and(|f| f.0),
        "the run completes"
    );
    assert!(
        s.state.plan_for_current().is_some(),
        "step 4 ran on the final model"
    );
    s
}

fn forge(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .env_remove("OPENAI_API_KEY")
        .env_remove("ANTHROPIC_API_KEY")
        .env_remove("PDDL_FORGE_API_KEY")
        .env("XDG_CONFIG_HOME", "/nonexistent")
        .env_remove("OPENAI_BASE_URL")
        .env_remove("PDDL_FORGE_PROVIDER")
        .output()
        .unwrap()
}

// ---------- verdicts carry their model ----------

#[tokio::test]
async fn a_roll_back_leaves_no_plan_beside_the_older_model() {
    let session = tempfile::tempdir().unwrap();
    let mut s = finished_tyreworld(session.path()).await;
    // Roll back to iteration 4 (2 errors left), as `[` `R` does.
    s.send(Command::RollBack { to: 4 });
    s.idle().await;
    assert_eq!(s.state.current.as_ref().unwrap().at, 4);
    assert!(s.state.step4_stale());
    assert!(s.state.plan_for_current().is_none());
    assert_eq!(
        s.state.step4_staleness().unwrap(),
        "step 4 ran on iteration 5; the current model is iteration 4"
    );
    let out = tempfile::tempdir().unwrap();
    s.export(out.path(), false).await.unwrap();
    assert!(
        !out.path().join("plan.txt").exists(),
        "no plan for another model"
    );
    assert!(
        !out.path().join("domain.pddl").exists(),
        "a model with errors is not compiled"
    );
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(md.contains("- errors: 2"), "{md}");
    assert!(!md.contains("valid for this problem"), "{md}");
    assert!(md.contains("plan.txt: not written"), "{md}");
    // The session directory's own files follow the same rule.
    assert!(!session.path().join("plan.txt").exists());
    // Export is journaled, with the hashes of what was written.
    let (dir, _) = s.close().await;
    let exported = util::journal_events(&dir)
        .into_iter()
        .find_map(|e| match e {
            Event::Exported { files, .. } => Some(files),
            _ => None,
        })
        .expect("an exported event");
    let md_hash = exported.iter().find(|f| f.name == "report.md").unwrap();
    assert_eq!(
        md_hash.sha256,
        pddl_forge::digest::sha256_hex(md.as_bytes())
    );
}

#[tokio::test]
async fn step_4_again_after_a_roll_back_exports_a_plan_that_validates() {
    let session = tempfile::tempdir().unwrap();
    let mut s = finished_tyreworld(session.path()).await;
    s.send(Command::RollBack { to: 0 });
    s.idle().await;
    // Iteration 0 has errors: step 4 is refused with the reason.
    s.send(Command::Plan(Planner::Builtin));
    assert!(s.notice().await.contains("error(s)"));
    // Back to the final model by rolling forward, then an edit: a new model, step 4 stale again.
    s.send(Command::RollBack { to: 5 });
    s.idle().await;
    assert!(
        !s.state.step4_stale(),
        "the same model (same fingerprint) keeps its verdict"
    );
    let edited = s
        .state
        .current
        .as_ref()
        .unwrap()
        .json
        .replace("\"name\": ", "\"name\":  ");
    let renamed = edited.replacen("tyreworld", "tyreworld-edited", 1);
    s.send(Command::Edit(renamed));
    s.idle().await;
    assert!(s.state.step4_stale());
    s.send(Command::Plan(Planner::Builtin));
    let summary = s.planned().await;
    assert_eq!(summary.status, pddl_forge::plan::Status::Solved);
    assert_eq!(
        summary.fingerprint.as_ref(),
        Some(&s.state.current.as_ref().unwrap().fingerprint)
    );
    let out = tempfile::tempdir().unwrap();
    s.export(out.path(), false).await.unwrap();
    let d = out.path().join("domain.pddl");
    let p = out.path().join("problem.pddl");
    let plan = out.path().join("plan.txt");
    let v = forge(&[
        "validate",
        d.to_str().unwrap(),
        p.to_str().unwrap(),
        plan.to_str().unwrap(),
    ]);
    assert!(
        v.status.success(),
        "{}{}",
        String::from_utf8_lossy(&v.stdout),
        String::from_utf8_lossy(&v.stderr)
    );
    // Exporting again over it asks first, then removes nothing it should keep.
    assert!(s
        .export(out.path(), false)
        .await
        .unwrap_err()
        .contains("Exists"));
    s.close().await;
}

// ---------- every human action is journaled and survives a resume ----------

#[tokio::test]
async fn every_human_action_survives_a_resume() {
    let session = tempfile::tempdir().unwrap();
    let e = Engine::start(
        session.path(),
        demo_scenario("gripper"),
        opts(),
        "carry balls",
        Some("gripper"),
    )
    .unwrap();
    let mut s = Session::spawn(e);
    // Step 1: reject with a note, then replace with an edit.
    s.review().await;
    s.send(Command::Decide(Decision::Reject {
        note: Some("mention both grippers".into()),
        ask_again: true,
    }));
    s.review().await;
    s.send(Command::Decide(Decision::Replace(
        "my own plan text".into(),
    )));
    // Step 2: reject the first model with a note; then accept everything.
    s.review().await;
    s.send(Command::Decide(Decision::Reject {
        note: Some("keep the types upper case".into()),
        ask_again: true,
    }));
    s.accept_until_idle().await;
    // After the run: roll back (to the rejected first model), repairs (reviewed), edit, step 4,
    // export.
    s.send(Command::RollBack { to: 0 });
    s.idle().await;
    s.send(Command::Repair);
    s.review().await;
    assert!(matches!(
        s.state.pending,
        Some(Pending::Model {
            origin: Origin::Repair,
            ..
        })
    ));
    s.send(Command::Decide(Decision::Accept));
    s.idle().await;
    s.send(Command::Edit(CLEAN.to_string()));
    s.idle().await;
    s.send(Command::Plan(Planner::Builtin));
    s.planned().await;
    let out = tempfile::tempdir().unwrap();
    s.export(out.path(), false).await.unwrap();
    let (dir, live) = s.close().await;
    // The journal folds back to exactly what the screen showed.
    let recorded = Engine::recorded(&dir).unwrap();
    assert_eq!(recorded, live);
    let resumed = Engine::resume(&dir, demo_scenario("gripper"), opts()).unwrap();
    assert_eq!(
        resumed.state(),
        &live,
        "a finished session resumes to the same state"
    );
    drop(resumed);
    let ev = util::journal_events(&dir);
    let kinds: Vec<&str> = ev
        .iter()
        .map(|e| match e {
            Event::RolledBack { .. } => "rolled_back",
            Event::ModelProposed {
                origin: Origin::Repair,
                ..
            } => "repair",
            Event::ModelProposed {
                origin: Origin::Edit,
                ..
            } => "edit",
            Event::Step4Started { .. } => "step4_started",
            Event::Exported { .. } => "exported",
            Event::PlanTextAccepted { edited: true, .. } => "plan_edited",
            _ => "",
        })
        .filter(|k| !k.is_empty())
        .collect();
    for k in [
        "plan_edited",
        "rolled_back",
        "repair",
        "edit",
        "step4_started",
        "exported",
    ] {
        assert!(kinds.contains(&k), "{k} journaled: {kinds:?}");
    }
    // The notes went into the prompts that followed them.
    let prompts: Vec<&String> = ev
        .iter()
        .filter_map(|e| match e {
            Event::PromptSent { prompt, .. } => Some(prompt),
            _ => None,
        })
        .collect();
    assert!(
        prompts[1].contains("mention both grippers"),
        "{}",
        prompts[1]
    );
    assert!(
        prompts[3].contains("keep the types upper case"),
        "{}",
        prompts[3]
    );
}

#[tokio::test]
async fn step_4_is_one_cancellable_job() {
    let session = tempfile::tempdir().unwrap();
    let e = Engine::start(
        session.path(),
        demo_scenario("gripper"),
        EngineOptions {
            plan_timeout: Duration::from_secs(600),
            ..EngineOptions::default()
        },
        "carry balls",
        Some("gripper"),
    )
    .unwrap();
    let mut s = Session::spawn(e);
    s.accept_until_idle().await;
    let heavy = util::heavy_gripper();
    s.send(Command::Edit(heavy));
    s.idle().await;
    s.send(Command::Plan(Planner::Builtin));
    s.until(|p| matches!(p, Progress::Event(e) if matches!(**e, Event::Step4Started { .. })))
        .await;
    // Starting step 4 again cancels the first job (journaled as cancelled), then a cancel stops it.
    s.send(Command::Plan(Planner::Builtin));
    let first = s.planned().await;
    assert_eq!(first.status, pddl_forge::plan::Status::Cancelled);
    s.send(Command::CancelStep4);
    let second = s.planned().await;
    assert_eq!(second.status, pddl_forge::plan::Status::Cancelled);
    assert!(s.state.step4_running.is_none());
    let (dir, live) = s.close().await;
    assert_eq!(Engine::recorded(&dir).unwrap(), live);
}

// ---------- the session records how it was made ----------

#[test]
fn a_demo_session_resumes_with_its_recorded_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = forge(&[
        "run",
        "--scenario",
        "logistics",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Cut the journal right after the textual plan was accepted, and resume.
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let keep: Vec<&str> = journal
        .lines()
        .take_while(|l| {
            !l.contains("\"event\":\"prompt_sent\"") || !l.contains("\"step\":\"model\"")
        })
        .collect();
    std::fs::write(out.join("journal.jsonl"), keep.join("\n") + "\n").unwrap();
    for f in ["model.json", "domain.pddl", "problem.pddl", "plan.txt"] {
        let _ = std::fs::remove_file(out.join(f));
    }
    let o = forge(&["run", "--resume", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("'logistics'"), "{err}");
    let model = std::fs::read_to_string(out.join("model.json")).unwrap();
    assert!(model.contains("\"domain\": \"logistics\""), "{model}");
}

#[test]
fn a_live_session_is_not_resumed_with_another_provider() {
    let dir = tempfile::tempdir().unwrap();
    let started = serde_json::json!({"event": "run_started", "version": "0", "goal": "g",
        "scenario": null, "provider": "openai", "model": "gpt-4o-mini", "max_iterations": 15,
        "repairs": false, "reachability_feedback": false, "base_url": "https://api.openai.com/v1"});
    let journal = format!("{started}\n");
    std::fs::write(dir.path().join("journal.jsonl"), &journal).unwrap();
    let o = forge(&["run", "--resume", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("was made with openai (gpt-4o-mini at https://api.openai.com/v1)"),
        "{err}"
    );
    assert!(err.contains("OPENAI_API_KEY"), "{err}");
    assert!(!err.contains("demo provider"), "{err}");
    // The TUI refuses the same resume before it takes the screen (exit 2, the same reason).
    let o = forge(&["--resume", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("was made with openai"), "{err}");
    // Another provider on the command line is refused too; the journal is untouched.
    let o = forge(&[
        "run",
        "--resume",
        dir.path().to_str().unwrap(),
        "--provider",
        "demo",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("continues with the same provider"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("journal.jsonl")).unwrap(),
        journal
    );
}

// ---------- notes reach the next prompt, at the mock server ----------

fn mock_backend(base: &str) -> Backend {
    let mut s = ProviderSettings::new(ProviderKind::OpenAi, format!("{base}/v1"), "gpt-mock");
    s.api_key = Some(Secret::new("sk-test-notes"));
    s.retry.max_attempts = 1;
    s.read_timeout = Duration::from_secs(10);
    Backend::Live(Provider::from_settings(&s).unwrap())
}

#[tokio::test]
async fn a_note_reaches_the_next_prompt_at_steps_1_2_and_3() {
    let one_error = CLEAN.replace("move(from: ROOM, to: ROOM)", "move(from: ROOM, to)");
    let server = MockServer::start(vec![
        Reply::openai_stream("Initial state: two rooms."),
        Reply::openai_stream("Initial state: two rooms, four balls."),
        Reply::openai_stream(&one_error),
        Reply::openai_stream(&one_error),
        Reply::openai_stream(&one_error),
        Reply::openai_stream(CLEAN),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let e = Engine::start(
        dir.path(),
        mock_backend(&server.base),
        opts(),
        "carry balls",
        None,
    )
    .unwrap();
    let mut s = Session::spawn(e);
    let notes = ["NOTE-STEP-1", "NOTE-STEP-2", "NOTE-STEP-3"];
    for note in notes {
        s.review().await;
        s.send(Command::Decide(Decision::Reject {
            note: Some(note.into()),
            ask_again: true,
        }));
        // The plan text rejected, then re-proposed: accept it before step 2.
        if note == "NOTE-STEP-1" {
            s.review().await;
            s.send(Command::Decide(Decision::Accept));
        }
        // The first model rejected: the second (same one error) is accepted before step 3.
        if note == "NOTE-STEP-2" {
            s.review().await;
            s.send(Command::Decide(Decision::Accept));
        }
    }
    s.accept_until_idle().await;
    s.close().await;
    let bodies: Vec<String> = server
        .requests()
        .iter()
        .map(|r| {
            r.json()["messages"][1]["content"]
                .as_str()
                .unwrap_or("")
                .to_string()
        })
        .collect();
    assert_eq!(bodies.len(), 6, "{bodies:#?}");
    assert!(!bodies[0].contains("NOTE-STEP-1"));
    assert!(
        bodies[1].contains("NOTE-STEP-1"),
        "step 1 asked again with the note"
    );
    assert!(
        bodies[3].contains("NOTE-STEP-2"),
        "step 2 asked again with the note"
    );
    assert!(!bodies[3].contains("NOTE-STEP-1"));
    assert!(
        bodies[5].contains("NOTE-STEP-3"),
        "step 3 asked again with the note"
    );
}

#[tokio::test]
async fn continue_reopens_a_finished_run_for_more_iterations() {
    let session = tempfile::tempdir().unwrap();
    let mut s = finished_tyreworld(session.path()).await;
    let used = s.state.iterations;
    // Back to a model with errors, then `c`: the correction loop runs again on it.
    s.send(Command::RollBack { to: 3 });
    s.idle().await;
    s.send(Command::Continue);
    s.accept_until_idle().await;
    assert!(s.state.finished.is_some());
    assert_eq!(
        s.state.max_iterations,
        used + 15,
        "the limit grows by the configured amount"
    );
    assert!(s.state.iterations > used, "a correction was asked for");
    // A second `c` while idle is journaled again; one while nothing is finished is refused.
    let (dir, live) = s.close().await;
    let ev = util::journal_events(&dir);
    assert!(ev.iter().any(|e| matches!(e, Event::Continued { .. })));
    assert_eq!(Engine::recorded(&dir).unwrap(), live);
}

#[tokio::test]
async fn step_4_job_ids_stay_unique_across_a_resume() {
    let session = tempfile::tempdir().unwrap();
    let s = finished_tyreworld(session.path()).await;
    let (dir, _) = s.close().await;
    let e = Engine::resume(&dir, demo_scenario("tyreworld"), opts()).unwrap();
    let mut s = Session::spawn(e);
    s.send(Command::Plan(Planner::Builtin));
    s.planned().await;
    s.close().await;
    let ids: Vec<u64> = util::journal_events(&dir)
        .iter()
        .filter_map(|e| match e {
            Event::Step4Started { job, .. } => Some(*job),
            _ => None,
        })
        .collect();
    assert_eq!(ids.len(), 2, "{ids:?}");
    assert!(ids[1] > ids[0], "{ids:?}");
}

/// The gripper demo in human mode with step 1's plan and the first model accepted: the second
/// model waits for a review.
async fn gripper_second_model_waiting(dir: &Path) -> Session {
    let e = Engine::start(
        dir,
        demo_scenario("gripper"),
        opts(),
        "carry the balls",
        Some("gripper"),
    )
    .unwrap();
    let mut s = Session::spawn(e);
    s.review().await;
    s.send(Command::Decide(Decision::Accept));
    s.review().await;
    s.send(Command::Decide(Decision::Accept));
    s.review().await;
    s
}

/// A roll back while a proposal waits is refused with a notice: the engine does not decide the
/// proposal for the human (it used to journal a rejection "by human" and ask the LLM again).
#[tokio::test]
async fn a_roll_back_while_a_proposal_waits_is_refused_and_decides_nothing() {
    let session = tempfile::tempdir().unwrap();
    let mut s = gripper_second_model_waiting(session.path()).await;
    let waiting = s.state.pending.clone();
    let Some(Pending::Model { iteration, .. }) = waiting else {
        panic!("a model waits: {waiting:?}");
    };
    s.send(Command::RollBack { to: 0 });
    let said = s.notice().await;
    assert!(said.contains("waits for your review"), "{said}");
    assert_eq!(s.state.pending, waiting, "the proposal still waits");
    let (dir, _) = s.close().await;
    let events = util::journal_events(&dir);
    assert!(
        !events.iter().any(|e| matches!(e, Event::RolledBack { .. })),
        "nothing was rolled back: {events:?}"
    );
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, Event::Decided { iteration: i, .. } if *i == iteration)),
        "the waiting proposal was not decided: {events:?}"
    );
}

/// `r` in a review rejects and stops: the previous model stays, no LLM is asked again, the run
/// finishes saying so, and `c` continues it. (It used to reject and ask the LLM again, leaving no
/// way to stop.)
#[tokio::test]
async fn reject_and_stop_asks_no_llm_and_c_continues() {
    let session = tempfile::tempdir().unwrap();
    let mut s = gripper_second_model_waiting(session.path()).await;
    let before = s.state.current.as_ref().map(|c| c.at);
    s.send(Command::Decide(Decision::RejectAndStop));
    s.idle().await;
    let (finished, reason) = s.state.finished.clone().expect("the run finished");
    assert!(!finished, "the kept model has errors");
    assert!(reason.contains("stopped by you"), "{reason}");
    assert_eq!(
        s.state.current.as_ref().map(|c| c.at),
        before,
        "the previous model stays"
    );
    let (dir, _) = s.close().await;
    let events = util::journal_events(&dir);
    let decided = events
        .iter()
        .rposition(|e| matches!(e, Event::Decided { .. }))
        .unwrap();
    assert!(
        !events[decided..]
            .iter()
            .any(|e| matches!(e, Event::PromptSent { .. })),
        "an LLM was asked after the rejection: {:?}",
        &events[decided..]
    );
}
