//! A cancelled step 4 stops working, not only its report: after `p` again (a new job) or a cancel
//! (Esc), the cancelled job's thread ends within a second, so repeated cancels never stack jobs.
//! Alone in its test binary: it counts the process's step-4 threads.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pddl_forge::pipeline::engine::step4_threads_running;
use pddl_forge::pipeline::{
    Backend, Command, Decision, Demo, Engine, EngineOptions, Event, Planner, Progress, Script,
};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;

/// Waits for a progress message matching `want` (60 s at most).
async fn until(
    rx: &mut mpsc::UnboundedReceiver<Progress>,
    mut want: impl FnMut(&Progress) -> bool,
) {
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

/// How long until at most `n` step-4 threads work (10 s at most).
async fn settles_to(n: usize) -> Duration {
    let t = Instant::now();
    while step4_threads_running() > n && t.elapsed() < Duration::from_secs(10) {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    t.elapsed()
}

/// The gripper model with `n` more balls (constants) and an action `finish` that needs every one of them
/// tagged (`n` ground preconditions): grounding plans the join of its preconditions once per
/// precondition, what the code before ran without looking at the cancel flag (minutes for 3000).
fn wide_gripper(n: usize) -> String {
    let clean = include_str!("../fixtures/models/gripper.json");
    let mut m: serde_json::Value = serde_json::from_str(clean).unwrap();
    m["predicates"]
        .as_array_mut()
        .unwrap()
        .extend(["tagged(ball: BALL)".into(), "finished(room: ROOM)".into()]);
    let pre: Vec<String> = (1..=n).map(|i| format!("tagged(x{i})")).collect();
    let actions = m["actions"].as_array_mut().unwrap();
    actions.push(serde_json::json!({
        "signature": "tag(ball: BALL)",
        "description": "tags a ball",
        "preconditions": [],
        "effects": ["tagged(ball)"]
    }));
    actions.push(serde_json::json!({
        "signature": "finish(room: ROOM)",
        "description": "every extra ball is tagged",
        "preconditions": pre,
        "effects": ["finished(room)"]
    }));
    m["constants"] = (1..=n).map(|i| format!("x{i}: BALL")).collect();
    m["problem"]["goal"]
        .as_array_mut()
        .unwrap()
        .push("finished(roomb)".into());
    m.to_string()
}

fn started(p: &Progress) -> bool {
    matches!(p, Progress::Event(e) if matches!(**e, Event::Step4Started { .. }))
}

fn planned(p: &Progress) -> bool {
    matches!(p, Progress::Event(e) if matches!(**e, Event::Planned { .. }))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_step_4_stops_working_within_a_second() {
    let session = tempfile::tempdir().unwrap();
    let e = Engine::start(
        session.path(),
        Backend::Demo(Demo {
            script: Script::shipped("gripper").unwrap(),
            chunk_delay: Duration::ZERO,
        }),
        EngineOptions {
            plan_timeout: Duration::from_secs(600),
            ..EngineOptions::default()
        },
        "carry balls",
        Some("gripper"),
    )
    .unwrap();
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut engine = e.with_progress(ptx).with_commands(crx);
    let run = tokio::spawn(async move { engine.run().await.map_err(|e| e.to_string()) });
    loop {
        let mut review = false;
        until(&mut prx, |p| {
            review = *p == Progress::ReviewRequested;
            matches!(p, Progress::Idle | Progress::ReviewRequested)
        })
        .await;
        if !review {
            break;
        }
        ctx.send(Command::Decide(Decision::Accept)).unwrap();
    }
    ctx.send(Command::Edit(wide_gripper(3000))).unwrap();
    until(&mut prx, |p| *p == Progress::Idle).await;
    assert_eq!(step4_threads_running(), 0);

    // `p` three times: each new job cancels the one before, whose thread must stop.
    for round in 0..3 {
        ctx.send(Command::Plan(Planner::Builtin)).unwrap();
        until(&mut prx, started).await;
        let waited = settles_to(1).await;
        assert!(
            waited < Duration::from_secs(1),
            "round {round}: {} step-4 threads still work {waited:?} after the job before was cancelled",
            step4_threads_running()
        );
        tokio::time::sleep(Duration::from_millis(700)).await;
        assert_eq!(
            step4_threads_running(),
            1,
            "round {round}: the job ended on its own: the task is too small to show anything"
        );
    }
    // Esc: the last job is cancelled, and nothing works on.
    ctx.send(Command::CancelStep4).unwrap();
    until(&mut prx, planned).await;
    let waited = settles_to(0).await;
    assert!(
        waited < Duration::from_secs(1),
        "{} step-4 threads still work {waited:?} after the cancel",
        step4_threads_running()
    );
    drop(ctx);
    tokio::time::timeout(Duration::from_secs(30), run)
        .await
        .expect("the engine returns")
        .unwrap()
        .expect("the engine ends cleanly");
}
