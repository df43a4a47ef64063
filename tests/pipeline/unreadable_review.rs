//! An LLM reply that could not be read: with a human reviewer the engine asks for a decision
//! before feeding it back (journaled), headless it is fed back at once, as before; a session
//! stopped at that review resumes headless without one.
#![allow(clippy::unwrap_used)]

use crate::util::journal_events as events;
use pddl_forge::pipeline::{
    Actor, Backend, Command, Decision, Demo, Engine, EngineOptions, Event, Progress, RunState,
    Script, Step, Verdict,
};
use std::time::Duration;
use tokio::sync::mpsc;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");
const BROKEN: &str = include_str!("../fixtures/models/gripper-llm-mistakes.json");

/// Step 2 gives the broken model, the first correction is cut in half, the second is clean.
fn backend() -> Backend {
    Backend::Demo(Demo {
        script: Script {
            plan: "Initial state: ...\nGoal: ...\nActions: move, pick, drop".into(),
            model: BROKEN.into(),
            corrections: vec![CLEAN[..CLEAN.len() / 2].to_string(), CLEAN.into()],
            feedback: vec![],
        },
        chunk_delay: Duration::ZERO,
    })
}

/// Index of the unreadable proposal in the journal.
fn unreadable_at(ev: &[Event]) -> usize {
    ev.iter()
        .position(|e| matches!(e, Event::ModelProposed { model: None, .. }))
        .expect("an unreadable reply")
}

/// Runs in human mode; `answer` decides each review (folding the journal as the TUI does).
/// `None` from it closes the command channel (the human quits).
async fn reviewed(
    dir: &std::path::Path,
    answer: impl Fn(&RunState) -> Option<Decision> + Send + 'static,
) {
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut e = Engine::start(
        dir,
        backend(),
        EngineOptions::default(),
        "carry balls",
        None,
    )
    .unwrap()
    .with_progress(ptx)
    .with_commands(crx);
    let reviewer = tokio::spawn(async move {
        let mut state = RunState::default();
        let mut ctx = Some(ctx);
        while let Some(p) = prx.recv().await {
            match p {
                Progress::Event(ev) => state.apply(&ev),
                Progress::ReviewRequested => match answer(&state) {
                    Some(d) => ctx.as_ref().unwrap().send(Command::Decide(d)).unwrap(),
                    None => ctx = None,
                },
                Progress::Idle => break,
                _ => {}
            }
        }
    });
    e.run().await.unwrap();
    drop(e);
    reviewer.await.unwrap();
}

#[tokio::test]
async fn a_human_reviews_an_unreadable_reply_before_it_is_fed_back() {
    let dir = tempfile::tempdir().unwrap();
    reviewed(dir.path(), |s| {
        Some(if s.unreadable_waiting().is_some() {
            Decision::Reject {
                note: Some("only JSON, please".into()),
                ask_again: true,
            }
        } else {
            Decision::Accept
        })
    })
    .await;
    let ev = events(dir.path());
    let at = unreadable_at(&ev);
    assert!(matches!(
        &ev[at + 1],
        Event::Decided {
            verdict: Verdict::Reject { note: Some(n), ask_again: true },
            by: Actor::Human,
            ..
        } if n == "only JSON, please"
    ));
    let Event::PromptSent { step, prompt, .. } = &ev[at + 2] else {
        panic!("{:?}", ev[at + 2])
    };
    assert_eq!(*step, Step::Correct);
    assert!(prompt.contains("only JSON, please") && prompt.contains("could not be read"));
    let state = RunState::replay(&ev);
    assert_eq!(state.current_errors(), Some(0), "the clean reply came next");
}

#[tokio::test]
async fn headless_an_unreadable_reply_is_fed_back_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Engine::start(
        dir.path(),
        backend(),
        EngineOptions::default(),
        "carry balls",
        None,
    )
    .unwrap();
    assert!(e.run().await.unwrap().completed);
    let ev = events(dir.path());
    let at = unreadable_at(&ev);
    assert!(matches!(
        ev[at + 1],
        Event::PromptSent {
            step: Step::Correct,
            ..
        }
    ));
    assert!(!ev.iter().any(|e| matches!(
        e,
        Event::Decided {
            by: Actor::Human,
            ..
        }
    )));
}

#[tokio::test]
async fn a_session_stopped_at_the_review_resumes_headless_without_one() {
    let dir = tempfile::tempdir().unwrap();
    // Accept until the unreadable reply waits, then quit there.
    reviewed(dir.path(), |s| {
        s.unreadable_waiting().is_none().then_some(Decision::Accept)
    })
    .await;
    let ev = events(dir.path());
    let at = unreadable_at(&ev);
    assert_eq!(ev.len(), at + 1, "stopped at the review: {:?}", ev.last());
    assert!(RunState::replay(&ev).unreadable_review.is_some());
    let mut e = Engine::resume(dir.path(), backend(), EngineOptions::default()).unwrap();
    assert!(e.run().await.unwrap().completed);
    let ev = events(dir.path());
    assert!(matches!(ev[at + 1], Event::Resumed { .. }));
    assert!(matches!(
        ev[at + 2],
        Event::PromptSent {
            step: Step::Correct,
            ..
        }
    ));
}
