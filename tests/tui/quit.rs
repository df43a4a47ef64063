//! Quitting never waits for a planner: the real binary in a real pseudo-terminal opens a task the
//! built-in planner cannot solve fast (sokoban p05), starts step 4 with `p`, and quits with `q` while
//! it plans. The process must be gone within seconds, not at the 60 s plan timeout. And `r` after an
//! LLM failure resumes the session in the same process.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used)]

use crate::pty;
use crate::util;
use pty::{Pty, ENTER_ALT, LEAVE_ALT};
use std::path::Path;
use std::time::{Duration, Instant};

/// The TUI in a pseudo-terminal of its own (its controlling terminal), with `args`.
fn tui(home: &Path, args: &[&str]) -> Pty {
    Pty::spawn(env!("CARGO_BIN_EXE_pddl-forge"), args, home, &[])
}

/// The gripper scenario against an OpenAI-compatible server that is not there (port 9) with no
/// retries: the TUI shows the LLM failure and `r`. Returns it with where its output was read to.
fn failing_live_session(home: &Path, sessions: &Path, model: &str) -> (Pty, usize) {
    let mut t = tui(
        home,
        &[
            "--sessions",
            &sessions.display().to_string(),
            "--base-url",
            "http://127.0.0.1:9/v1",
            "--model",
            model,
            "--max-retries",
            "0",
            "--scenario",
            "gripper",
        ],
    );
    let at = t.wait_for(ENTER_ALT, 0);
    let at = t.wait_for("r retries", at);
    (t, at)
}

#[test]
fn q_while_step_4_plans_exits_at_once() {
    // The benchmarks are a required input: a missing file fails the test, never skips it.
    let (domain, problem) = (
        util::bench("sokoban/domain.pddl"),
        util::bench("sokoban/p05.pddl"),
    );
    let home = tempfile::tempdir().unwrap();
    let mut t = tui(
        home.path(),
        &[
            "--open",
            &domain.display().to_string(),
            &problem.display().to_string(),
            "--plan-timeout",
            "60",
        ],
    );
    let at = t.wait_for(ENTER_ALT, 0);
    let at = t.wait_for("plan and reachability", at);

    // The planner must be busy when q comes: wait until it has used 500 ms of CPU (a shared,
    // loaded machine gives it less than the wall time; the wait is bounded, never skipped).
    let before = t.cpu_time();
    t.send("p");
    let started = Instant::now();
    let mut planned = Duration::ZERO;
    while planned < Duration::from_millis(500) {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the planner does not seem to run: {planned:?} of CPU in {:?}",
            started.elapsed()
        );
        std::thread::sleep(Duration::from_millis(100));
        planned = t.cpu_time().saturating_sub(before);
    }

    let quit = Instant::now();
    t.send("q");
    t.wait_for(LEAVE_ALT, at);
    let deadline = quit + Duration::from_secs(5);
    while t.child.try_wait().unwrap().is_none() {
        assert!(
            Instant::now() < deadline,
            "still running {:?} after q: quitting waits for the planner",
            quit.elapsed()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!("exited {:?} after q", quit.elapsed());
}

/// An LLM failure is on screen with `r`; `r` stops the engine and resumes its session (the lock is
/// free by then): the journal shows the failed call, `resumed`, and the same step asked again.
#[test]
fn r_after_an_llm_failure_resumes_the_session() {
    let home = tempfile::tempdir().unwrap();
    let sessions = home.path().join("s");
    let (mut t, at) = failing_live_session(home.path(), &sessions, "m");
    t.send("r");
    let journal = || -> String {
        std::fs::read_dir(&sessions)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|d| std::fs::read_to_string(d.path().join("journal.jsonl")).ok())
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while journal().matches("\"llm_failed\"").count() < 2 {
        assert!(
            Instant::now() < deadline,
            "no second attempt after r:\n{}",
            journal()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let j = journal();
    assert_eq!(j.matches("\"resumed\"").count(), 1, "{j}");
    assert!(
        !t.seen.contains("locked"),
        "the resume found the session locked"
    );
    // The second failure is in the journal; the app may not have heard yet that the engine is
    // idle, and then asks before quitting, as it does while work runs: q answers it.
    let before = t.seen.len();
    t.send("q");
    let (which, at) = t.wait_for_any(&[LEAVE_ALT, "Quit?"], before.max(at));
    if which == 1 {
        t.send("q");
        t.wait_for(LEAVE_ALT, at);
    }
}

/// A resumed live session is named by the provider it was made with, not by what this environment
/// would start: with no API key set now, the status line said `DEMO (scripted replay)` and the
/// messages "demo provider" while the resume used the recorded OpenAI-compatible server.
#[test]
fn a_resumed_live_session_is_not_labelled_demo() {
    let home = tempfile::tempdir().unwrap();
    let sessions = home.path().join("s");
    let (mut t, at) = failing_live_session(home.path(), &sessions, "recorded-model");
    t.send("q");
    t.wait_for(LEAVE_ALT, at);
    drop(t);
    let dir = std::fs::read_dir(&sessions)
        .unwrap()
        .flatten()
        .map(|d| d.path())
        .find(|p| p.join("journal.jsonl").exists())
        .expect("a session directory");
    let mut t = tui(home.path(), &["--resume", &dir.display().to_string()]);
    let at = t.wait_for(ENTER_ALT, 0);
    t.wait_for("recorded-model", at);
    let since = &t.seen[at..];
    assert!(!since.contains("DEMO"), "labelled as the demo: {since}");
    assert!(!since.contains("scripted replay"), "{since}");
    t.send("q");
}
