//! Cancelling an LLM call (the TUI's Esc): the engine drops the call at once (its request is
//! aborted), journals a human `llm_cancelled`, stops the run with a reason that says how to go on,
//! and a resume asks the same step again. Commands sent while the call ran are served after it.

use pddl_forge::pipeline::{
    journal, Actor, Backend, Command, Demo, Engine, EngineOptions, Event, Progress, Script, Step,
};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;

fn slow_demo(chunk_delay: Duration) -> Backend {
    Backend::Demo(Demo {
        script: Script::shipped("gripper").unwrap(),
        chunk_delay,
    })
}

async fn until(rx: &mut mpsc::UnboundedReceiver<Progress>, want: impl Fn(&Progress) -> bool) {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(60);
    loop {
        let p = tokio::time::timeout_at(deadline, rx.recv())
            .await
            .expect("the engine answered in time")
            .expect("the engine is running");
        if want(&p) {
            return;
        }
    }
}

fn is_event(p: &Progress, f: impl Fn(&Event) -> bool) -> bool {
    matches!(p, Progress::Event(e) if f(e))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_llm_call_stops_at_once_is_journaled_and_is_asked_again_on_resume() {
    let session = tempfile::tempdir().unwrap();
    // Each streamed piece takes 10 s: the call would run for minutes.
    let e = Engine::start(
        session.path(),
        slow_demo(Duration::from_secs(10)),
        EngineOptions::default(),
        "carry balls",
        Some("gripper"),
    )
    .unwrap();
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut engine = e.with_progress(ptx).with_commands(crx);
    let run = tokio::spawn(async move { engine.run().await.map_err(|e| e.to_string()) });
    until(&mut prx, |p| {
        is_event(p, |e| matches!(e, Event::PromptSent { .. }))
    })
    .await;
    // A command sent during the call waits for it; the cancel does not.
    ctx.send(Command::Repair).unwrap();
    let t = Instant::now();
    ctx.send(Command::CancelCall).unwrap();
    until(&mut prx, |p| {
        is_event(p, |e| matches!(e, Event::LlmCancelled { .. }))
    })
    .await;
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    until(
        &mut prx,
        |p| matches!(p, Progress::Notice(n) if n == "no model to repair"),
    )
    .await;
    drop(ctx);
    run.await.unwrap().unwrap();

    let events = journal::read::<Event>(session.path()).unwrap().events;
    let cancelled = events
        .iter()
        .find(|e| matches!(e, Event::LlmCancelled { .. }))
        .expect("journaled");
    assert!(matches!(
        cancelled,
        Event::LlmCancelled {
            step: Step::Plan,
            by: Actor::Human,
            ..
        }
    ));
    let finished = events.iter().find_map(|e| match e {
        Event::RunFinished { completed, reason } => Some((*completed, reason.clone())),
        _ => None,
    });
    let (completed, reason) = finished.expect("the run stopped");
    assert!(!completed);
    assert!(
        reason.contains("you cancelled the LLM call") && reason.contains("r asks again"),
        "{reason}"
    );
    // A resume asks step 1 again and the run goes on to its end.
    let mut e = Engine::resume(
        session.path(),
        slow_demo(Duration::ZERO),
        EngineOptions::default(),
    )
    .unwrap();
    let report = e.run().await.unwrap();
    assert!(report.completed, "{report:?}");
    let events = journal::read::<Event>(session.path()).unwrap().events;
    let prompts = events
        .iter()
        .filter(|e| {
            matches!(
                e,
                Event::PromptSent {
                    step: Step::Plan,
                    ..
                }
            )
        })
        .count();
    assert!(prompts >= 2, "step 1 asked again: {events:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_without_a_call_says_so() {
    let session = tempfile::tempdir().unwrap();
    let e = Engine::start(
        session.path(),
        slow_demo(Duration::ZERO),
        EngineOptions::default(),
        "carry balls",
        Some("gripper"),
    )
    .unwrap();
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut engine = e.with_progress(ptx).with_commands(crx);
    let run = tokio::spawn(async move { engine.run().await.map_err(|e| e.to_string()) });
    until(&mut prx, |p| matches!(p, Progress::ReviewRequested)).await;
    ctx.send(Command::CancelCall).unwrap();
    until(
        &mut prx,
        |p| matches!(p, Progress::Notice(n) if n == "no LLM call is running"),
    )
    .await;
    drop(ctx);
    run.await.unwrap().unwrap();
}
