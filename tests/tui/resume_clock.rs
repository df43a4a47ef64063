//! The elapsed clock after a resume: a finished headless run whose journal stamps span 2 min 5 s
//! is opened with `--resume` in the real binary in a pseudo-terminal; the status line reads 02:05,
//! not 00:00. The same journal with its stamps removed (as older versions wrote it) still resumes.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used)]

use crate::pty::{Pty, ENTER_ALT, LEAVE_ALT};
use serde_json::Value;
use std::path::Path;

/// A finished demo run of the gripper scenario in `dir`, written headless.
fn finished_run(home: &Path, dir: &Path) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args([
            "run",
            "--scenario",
            "gripper",
            "--provider",
            "demo",
            "--out",
        ])
        .arg(dir)
        .env("HOME", home)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
}

/// Rewrites each journal line of `dir` with `f` (`None` drops the stamp).
fn restamp(dir: &Path, f: impl Fn(usize, u64) -> Option<u64>) {
    let p = dir.join("journal.jsonl");
    let text = std::fs::read_to_string(&p).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut v: Value = serde_json::from_str(line).unwrap();
        let at = v["at_unix_ms"]
            .as_u64()
            .expect("the engine stamps every line");
        let m = v.as_object_mut().unwrap();
        match f(i, at) {
            Some(t) => m.insert("at_unix_ms".into(), t.into()),
            None => m.remove("at_unix_ms"),
        };
        out.push_str(&serde_json::to_string(&v).unwrap());
        out.push('\n');
    }
    std::fs::write(&p, out).unwrap();
}

fn resume_and_read_clock(home: &Path, dir: &Path, want: &str) {
    let mut t = Pty::spawn(
        env!("CARGO_BIN_EXE_pddl-forge"),
        &["--resume", &dir.display().to_string()],
        home,
        &[],
    );
    let at = t.wait_for(ENTER_ALT, 0);
    let at = t.wait_for("iteration 2", at);
    // Wide enough for the status line to keep its clock; the resize redraws the whole screen.
    t.resize(160, 30);
    let at = t.wait_for(&format!("│ {want} │"), at);
    t.send("q");
    t.wait_for(LEAVE_ALT, at);
}

#[test]
fn a_resumed_session_shows_the_time_it_worked() {
    let home = tempfile::tempdir().unwrap();
    let dir = home.path().join("run");
    finished_run(home.path(), &dir);
    // The run started 125 s before its last line.
    restamp(&dir, |i, _| {
        Some(if i == 0 { 1_000_000 } else { 1_125_000 })
    });
    resume_and_read_clock(home.path(), &dir, "02:05");
}

#[test]
fn a_journal_without_stamps_still_resumes() {
    let home = tempfile::tempdir().unwrap();
    let dir = home.path().join("run");
    finished_run(home.path(), &dir);
    restamp(&dir, |_, _| None);
    resume_and_read_clock(home.path(), &dir, "00:00");
}
