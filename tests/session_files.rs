//! Session files under pressure: two starts racing for one directory, a start or resume refused while
//! another process holds the lock, session files that are symbolic links, temporaries left by an
//! interrupted save, and journal lines that do not decode (refused with their line number, nothing
//! truncated or written).
#![allow(clippy::unwrap_used)]

use pddl_forge::pipeline::{Backend, Demo, Engine, EngineOptions, Script};
use std::path::Path;
use std::sync::{Arc, Barrier};

fn demo() -> Backend {
    Backend::Demo(Demo::new(Script::shipped("gripper").unwrap()))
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
