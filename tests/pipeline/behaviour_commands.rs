//! A human's behaviour commands to the engine: failing behaviour chosen as feedback (journaled as
//! `feedback_chosen`, asked as one behaviour round about those items only, reviewed, refused for a
//! pass or another model's verdict), and the suite and the reference chosen or cleared (checked
//! with the readers `test` and `compare` use, journaled, run again on the current model, kept by
//! a resume).
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::pipeline::behaviour_feedback::ChosenItem;
use pddl_forge::pipeline::{
    Actor, Backend, Command, Decision, Demo, Engine, EngineOptions, Event, PlanSummary, Planner,
    Progress, RunConfig, RunState, Script, Step,
};
use std::path::{Path, PathBuf};
use std::time::Duration;
use tokio::sync::mpsc;

pub(crate) use util::behaviour::drops_anything;
use util::behaviour::GRIPPER as CLEAN;

/// A suite with a case that passes on the faulty model and two that fail on it.
pub(crate) fn suite(dir: &Path) -> PathBuf {
    util::behaviour::write_gripper_suite(
        dir,
        r#",
    {"label": "nothing is dropped in another room", "expect": "invalid",
     "plan": "move-drop.plan", "failsAt": 2}"#,
        &[(
            "move-drop.plan",
            "(move rooma roomb)\n(drop ball1 roomb left)\n",
        )],
    )
}

/// The clean gripper as a PDDL reference domain and problem.
pub(crate) fn reference(dir: &Path) -> (PathBuf, PathBuf) {
    util::behaviour::write_pddl(dir, "ref-", CLEAN)
}

pub(crate) fn backend(feedback: Vec<String>) -> Backend {
    Backend::Demo(Demo {
        script: Script {
            plan: "Initial state: ...".into(),
            model: CLEAN.into(),
            corrections: vec![],
            feedback,
        },
        chunk_delay: Duration::ZERO,
    })
}

/// An engine in human mode, served on this runtime, and what it reports folded as the TUI does.
pub(crate) struct Session {
    dir: PathBuf,
    pub(crate) state: RunState,
    commands: Option<mpsc::UnboundedSender<Command>>,
    progress: mpsc::UnboundedReceiver<Progress>,
    engine: tokio::task::JoinHandle<()>,
}

impl Session {
    pub(crate) fn spawn(e: Engine) -> Session {
        let (ptx, prx) = mpsc::unbounded_channel();
        let (ctx, crx) = mpsc::unbounded_channel();
        let dir = e.dir().to_path_buf();
        let state = e.state().clone();
        let mut e = e.with_progress(ptx).with_commands(crx);
        let engine = tokio::spawn(async move {
            e.run().await.unwrap();
        });
        Session {
            dir,
            state,
            commands: Some(ctx),
            progress: prx,
            engine,
        }
    }

    /// A session opened on `model` (no LLM has run), with `tests` as the run's suite.
    pub(crate) fn open(
        dir: &Path,
        model: &str,
        tests: Option<PathBuf>,
        feedback: Vec<String>,
    ) -> Session {
        let opts = EngineOptions {
            config: RunConfig {
                tests,
                ..RunConfig::default()
            },
            ..EngineOptions::default()
        };
        let mut e = Engine::start(dir, backend(feedback), opts, "(opened)", None).unwrap();
        e.open_model(model, "faulty.json").unwrap();
        Session::spawn(e)
    }

    pub(crate) fn send(&self, c: Command) {
        self.commands.as_ref().unwrap().send(c).unwrap();
    }

    /// Reports until one matches `want` (30 s at most); the events folded into `state`.
    pub(crate) async fn until(&mut self, want: impl Fn(&Progress) -> bool) -> Progress {
        loop {
            let p = tokio::time::timeout(Duration::from_secs(30), self.progress.recv())
                .await
                .expect("the engine answered in time")
                .expect("the engine runs");
            if let Progress::Event(e) = &p {
                self.state.apply(e);
            }
            if want(&p) {
                return p;
            }
        }
    }

    pub(crate) async fn notice(&mut self) -> String {
        match self.until(|p| matches!(p, Progress::Notice(_))).await {
            Progress::Notice(n) => n,
            _ => unreachable!(),
        }
    }

    pub(crate) async fn chosen(&mut self) -> Result<String, String> {
        match self
            .until(|p| matches!(p, Progress::BehaviourChosen(_)))
            .await
        {
            Progress::BehaviourChosen(r) => r,
            _ => unreachable!(),
        }
    }

    pub(crate) async fn planned(&mut self) -> PlanSummary {
        self.until(|p| matches!(p, Progress::Event(e) if matches!(**e, Event::Planned { .. })))
            .await;
        self.state.step4.clone().unwrap()
    }

    /// Closes the commands and waits for the engine to end.
    pub(crate) async fn close(mut self) -> (PathBuf, RunState) {
        self.commands = None;
        tokio::time::timeout(Duration::from_secs(30), self.engine)
            .await
            .unwrap()
            .unwrap();
        while let Ok(p) = self.progress.try_recv() {
            if let Progress::Event(e) = &p {
                self.state.apply(e);
            }
        }
        (self.dir, self.state)
    }
}

pub(crate) fn prompts(dir: &Path, step: Step) -> Vec<String> {
    util::journal_events(dir)
        .into_iter()
        .filter_map(|e| match e {
            Event::PromptSent {
                step: s, prompt, ..
            } if s == step => Some(prompt),
            _ => None,
        })
        .collect()
}

pub(crate) fn case(index: usize, label: &str) -> ChosenItem {
    ChosenItem::Case {
        index,
        label: label.into(),
    }
}

#[tokio::test]
async fn a_chosen_failing_case_is_the_only_feedback_and_its_answer_is_reviewed() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let dir = t.path().join("session");
    let mut s = Session::open(
        &dir,
        &drops_anything(),
        Some(tests),
        vec![CLEAN.into(), CLEAN.into()],
    );
    s.send(Command::Plan(Planner::Builtin));
    let plan = s.planned().await;
    let b = plan.behaviour.as_ref().unwrap();
    assert_eq!((b.passed, b.failed), (1, 2), "{b:?}");
    let fp = s.state.current.as_ref().unwrap().fingerprint.clone();

    // A pass, an item of another model, and an unknown case are refused, naming why.
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: vec![case(0, "the balls can be delivered")],
    });
    let n = s.notice().await;
    assert!(n.contains("'the balls can be delivered' passes"), "{n}");
    let other = pddl_forge::digest::Fingerprint::of(CLEAN);
    s.send(Command::SendFeedback {
        fingerprint: other.clone(),
        items: vec![case(2, "nothing is dropped in another room")],
    });
    let n = s.notice().await;
    assert!(
        n.contains(&format!("that verdict is for model {}", other.short())),
        "{n}"
    );
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: vec![case(1, "another label")],
    });
    let n = s.notice().await;
    assert!(n.contains("no case 'another label'"), "{n}");
    assert!(
        prompts(&dir, Step::Behaviour).is_empty(),
        "nothing was sent"
    );

    // The third case, chosen: one behaviour round about it alone, even though the run had
    // finished; its answer waits for review.
    let chosen = vec![case(2, "nothing is dropped in another room")];
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: chosen.clone(),
    });
    s.until(|p| *p == Progress::ReviewRequested).await;
    let sent = prompts(&dir, Step::Behaviour);
    assert_eq!(sent.len(), 1);
    assert!(
        sent[0].contains("1. nothing is dropped in another room (expects invalid)"),
        "{}",
        sent[0]
    );
    assert!(sent[0].contains("What fails (1)"), "{}", sent[0]);
    assert!(
        !sent[0].contains("a ball nobody carries"),
        "only the chosen case: {}",
        sent[0]
    );
    assert!(sent[0].contains("A human reviewer chose"), "{}", sent[0]);

    // Rejected and asked again with a note: the same item again, with the note.
    s.send(Command::Decide(Decision::Reject {
        note: Some("keep the move action as it is".into()),
        ask_again: true,
    }));
    s.until(|p| *p == Progress::ReviewRequested).await;
    let sent = prompts(&dir, Step::Behaviour);
    assert_eq!(sent.len(), 2, "asked again as a behaviour round");
    assert!(sent[1].contains("nothing is dropped in another room"));
    assert!(!sent[1].contains("a ball nobody carries"));
    assert!(sent[1].contains("keep the move action as it is"));

    // Accepted: step 4 and the suite run on the new model, and the run finishes again without a
    // behaviour round of its own.
    s.send(Command::Decide(Decision::Accept));
    let after = s.planned().await;
    assert!(after.behaviour.as_ref().unwrap().all_pass());
    s.until(|p| *p == Progress::Idle).await;
    let (dir, state) = s.close().await;
    assert_eq!(prompts(&dir, Step::Behaviour).len(), 2);
    let (_, reason) = state.finished.clone().unwrap();
    assert!(
        reason.contains("the behaviour round you sent is done"),
        "{reason}"
    );
    assert!(state.chosen.is_none());

    // Journaled with the model's fingerprint and the items; the journal's fold is the state, and
    // a resume trusts it.
    let events = util::journal_events(&dir);
    let journaled: Vec<_> = events
        .iter()
        .filter_map(|e| match e {
            Event::FeedbackChosen {
                fingerprint,
                items,
                by,
            } => Some((fingerprint.clone(), items.clone(), *by)),
            _ => None,
        })
        .collect();
    assert_eq!(journaled, vec![(fp, chosen, Actor::Human)]);
    assert_eq!(Engine::recorded(&dir).unwrap(), state);
    Engine::resume(&dir, backend(vec![]), EngineOptions::default()).expect("trusted");

    // A journal whose chosen feedback names another model than the one its result is for is
    // not trusted.
    let journal = dir.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let forged = text.replacen(
        &format!(
            "\"event\":\"feedback_chosen\",\"fingerprint\":\"{}\"",
            journaled[0].0.as_str()
        ),
        &format!(
            "\"event\":\"feedback_chosen\",\"fingerprint\":\"{}\"",
            other.as_str()
        ),
        1,
    );
    assert_ne!(forged, text);
    std::fs::write(&journal, forged).unwrap();
    let refused = Engine::resume(&dir, backend(vec![]), EngineOptions::default()).err();
    let said = refused.map(|e| e.to_string()).unwrap_or_default();
    assert!(
        said.contains("for another model than the current one's step-4 result"),
        "{said}"
    );
}

#[tokio::test]
async fn a_witness_of_the_reference_is_sent_alone() {
    let t = tempfile::tempdir().unwrap();
    let (rd, rp) = reference(t.path());
    let dir = t.path().join("session");
    let mut s = Session::open(&dir, &drops_anything(), None, vec![CLEAN.into()]);
    s.send(Command::ChooseReference(vec![rd.clone(), rp]));
    assert!(s.chosen().await.is_ok());
    let plan = s.planned().await;
    let r = plan.reference.as_ref().unwrap();
    assert!(r.differs() && !r.witnesses.is_empty(), "{r:?}");
    let fp = s.state.current.as_ref().unwrap().fingerprint.clone();
    let last = r.witnesses.len() - 1;
    s.send(Command::SendFeedback {
        fingerprint: fp.clone(),
        items: vec![ChosenItem::Witness { index: last + 1 }],
    });
    let n = s.notice().await;
    assert!(n.contains(&format!("no witness {}", last + 2)), "{n}");
    s.send(Command::SendFeedback {
        fingerprint: fp,
        items: vec![ChosenItem::Witness { index: last }],
    });
    s.until(|p| *p == Progress::ReviewRequested).await;
    let sent = prompts(&dir, Step::Behaviour);
    assert_eq!(sent.len(), 1);
    let prompt = &sent[0];
    assert!(prompt.contains("What fails (1)"), "{prompt}");
    assert!(prompt.contains(&rd.display().to_string()), "{prompt}");
    let w = &r.witnesses[last];
    assert!(
        prompt.contains(&format!("they part at step {}", w.diverges_at)),
        "{prompt}"
    );
    s.close().await;
}

#[tokio::test]
async fn the_suite_and_the_reference_chosen_are_checked_journaled_run_again_and_resumed() {
    let t = tempfile::tempdir().unwrap();
    let tests = suite(t.path());
    let (rd, rp) = reference(t.path());
    let dir = t.path().join("session");
    let mut s = Session::open(&dir, &drops_anything(), None, vec![]);
    s.send(Command::Plan(Planner::Builtin));
    let first = s.planned().await;
    assert!(first.behaviour.is_none());

    // Files that cannot be used are refused, naming the file and the problem; nothing journaled.
    s.send(Command::ChooseSuite(Some(
        "/nonexistent/suite.ptest.json".into(),
    )));
    let e = s.chosen().await.unwrap_err();
    assert!(e.starts_with("/nonexistent/suite.ptest.json: "), "{e}");
    let bad = t.path().join("bad.ptest.json");
    std::fs::write(
        &bad,
        r#"{"cases": [{"label": "x", "expect": "solvable", "colour": 1}]}"#,
    )
    .unwrap();
    s.send(Command::ChooseSuite(Some(bad.clone())));
    let e = s.chosen().await.unwrap_err();
    assert!(
        e.contains(&bad.display().to_string()) && e.contains("colour"),
        "{e}"
    );
    s.send(Command::ChooseReference(vec![t.path().join("none.pddl")]));
    let e = s.chosen().await.unwrap_err();
    assert!(e.contains("none.pddl"), "{e}");
    s.send(Command::ChooseReference(vec![
        rd.clone(),
        rp.clone(),
        rp.clone(),
    ]));
    let e = s.chosen().await.unwrap_err();
    assert!(e.contains("3 files"), "{e}");
    let journaled = |dir: &Path| {
        util::journal_events(dir)
            .into_iter()
            .filter(|e| matches!(e, Event::SuiteChosen { .. } | Event::ReferenceChosen { .. }))
            .count()
    };
    assert_eq!(journaled(&dir), 0);

    // The suite: journaled, and the suite runs on the current model, its plan kept.
    s.send(Command::ChooseSuite(Some(tests.clone())));
    let said = s.chosen().await.unwrap();
    assert!(said.contains(&tests.display().to_string()), "{said}");
    let with_suite = s.planned().await;
    assert_eq!(with_suite.plan, first.plan);
    assert_eq!(with_suite.fingerprint, first.fingerprint);
    assert_eq!(with_suite.behaviour.as_ref().unwrap().failed, 2);
    assert!(with_suite.reference.is_none());
    assert_eq!(s.state.tests, Some(tests.display().to_string()));

    // The reference too: both run now.
    s.send(Command::ChooseReference(vec![rd.clone(), rp.clone()]));
    s.chosen().await.unwrap();
    let both = s.planned().await;
    assert!(both.behaviour.is_some());
    assert!(both.reference.as_ref().unwrap().differs());
    let (dir, state) = s.close().await;
    assert_eq!(journaled(&dir), 2);
    assert_eq!(Engine::recorded(&dir).unwrap(), state);

    // A resume keeps both (the engine's options say nothing of them), and checks with them.
    let e = Engine::resume(&dir, backend(vec![]), EngineOptions::default()).unwrap();
    assert_eq!(e.state().tests, Some(tests.display().to_string()));
    assert_eq!(
        e.state().reference,
        vec![rd.display().to_string(), rp.display().to_string()]
    );
    let mut s = Session::spawn(e);
    s.send(Command::Plan(Planner::Builtin));
    let again = s.planned().await;
    assert_eq!(again.behaviour.as_ref().unwrap().failed, 2);
    assert!(again.reference.is_some());

    // Cleared: journaled, and the checks run again without them.
    s.send(Command::ChooseSuite(None));
    assert!(s.chosen().await.unwrap().contains("no suite"));
    let cleared = s.planned().await;
    assert!(cleared.behaviour.is_none() && cleared.reference.is_some());
    s.send(Command::ChooseReference(vec![]));
    s.chosen().await.unwrap();
    let cleared = s.planned().await;
    assert!(cleared.behaviour.is_none() && cleared.reference.is_none());
    let (dir, state) = s.close().await;
    assert_eq!(state.tests, None);
    assert!(state.reference.is_empty());
    assert_eq!(Engine::recorded(&dir).unwrap(), state);
}

/// The new journal lines read and write back byte for byte.
#[test]
fn the_behaviour_events_round_trip() {
    for line in [
        r#"{"event":"feedback_chosen","fingerprint":"ab12","items":[{"kind":"case","index":2,"label":"l"},{"kind":"witness","index":0},{"kind":"change","index":1}],"by":"human"}"#,
        r#"{"event":"suite_chosen","tests":"/s/g.ptest.json","by":"human"}"#,
        r#"{"event":"suite_chosen","tests":null,"by":"human"}"#,
        r#"{"event":"reference_chosen","reference":["/r/d.pddl","/r/p.pddl"],"by":"human"}"#,
        r#"{"event":"reference_chosen","reference":[],"by":"human"}"#,
    ] {
        let e: Event = serde_json::from_str(line).unwrap();
        assert_eq!(serde_json::to_string(&e).unwrap(), line);
    }
}
