//! A run's files are written as one set (`run`'s own outputs and the TUI's export share the writer):
//! a write that fails midway changes nothing and leaves no temporary; one stopped as if killed is
//! told apart by the set's manifest, and a resume reports it — for the session directory (and
//! writes the set again) and for a directory an export was journaled as started in.
#![allow(clippy::unwrap_used)]

use crate::util;
use pddl_forge::pipeline::export_set::{self, Stage, Stop, MANIFEST};
use pddl_forge::pipeline::{
    outputs, Backend, Command, Demo, Engine, EngineOptions, Event, Progress,
};
use pddl_forge::pipeline::{RunConfig, Script};
use std::path::Path;
use std::time::Duration;
use tokio::sync::mpsc;

const CLEAN: &str = include_str!("../fixtures/models/gripper.json");

fn set(tag: &str) -> Vec<(String, String)> {
    ["model.json", "domain.pddl", "problem.pddl", "report.json"]
        .iter()
        .map(|n| (n.to_string(), format!("{tag}: {n}\n")))
        .collect()
}

/// Every file in `dir` with its contents, sorted (the manifest included).
fn contents(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read_to_string(e.path()).unwrap_or_default(),
            )
        })
        .collect();
    v.sort();
    v
}

fn temporaries(dir: &Path) -> usize {
    contents(dir)
        .iter()
        .filter(|(n, _)| pddl_forge::atomic::is_temporary(n))
        .count()
}

#[test]
fn a_write_that_fails_midway_changes_nothing_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    outputs::write(dir.path(), &set("A"), true).unwrap();
    let before = contents(dir.path());
    assert!(before.iter().any(|(n, _)| n == MANIFEST));
    for at in [
        Stage::Temporary(0),
        Stage::Temporary(2),
        Stage::Temporary(3),
    ] {
        let err = export_set::write_with(dir.path(), &set("B"), true, &mut |s| {
            if s == at {
                Err(Stop::Fail(std::io::Error::other("disk full")))
            } else {
                Ok(())
            }
        })
        .unwrap_err();
        assert!(format!("{err:?}").contains("disk full"), "{err:?}");
        assert_eq!(
            contents(dir.path()),
            before,
            "{at:?}: nothing mixed, no temporary"
        );
        assert_eq!(export_set::torn(dir.path()), None);
    }
}

#[test]
fn a_write_killed_midway_is_told_apart_and_the_next_write_mends_it() {
    let dir = tempfile::tempdir().unwrap();
    outputs::write(dir.path(), &set("A"), true).unwrap();
    assert_eq!(export_set::torn(dir.path()), None);
    // Killed after model.json was renamed into place: B's model beside A's PDDL and report.
    let _ = export_set::write_with(dir.path(), &set("B"), true, &mut |s| match s {
        Stage::Rename(1) => Err(Stop::Kill),
        _ => Ok(()),
    });
    let left = contents(dir.path());
    assert!(left.contains(&("model.json".into(), "B: model.json\n".into())));
    assert!(left.contains(&("domain.pddl".into(), "A: domain.pddl\n".into())));
    assert_eq!(temporaries(dir.path()), 3, "{left:?}");
    let torn = export_set::torn(dir.path()).expect("a torn set");
    assert_eq!(torn.files, ["domain.pddl", "problem.pddl", "report.json"]);
    assert_eq!(torn.temporaries, 3);
    let text = torn.to_string();
    assert!(
        text.contains("are not one set: domain.pddl, problem.pddl, report.json"),
        "{text}"
    );
    // A kill before the manifest is written leaves the old set whole (and temporaries only).
    let dir2 = tempfile::tempdir().unwrap();
    outputs::write(dir2.path(), &set("A"), true).unwrap();
    let _ = export_set::write_with(dir2.path(), &set("B"), true, &mut |s| match s {
        Stage::Temporary(2) => Err(Stop::Kill),
        _ => Ok(()),
    });
    assert_eq!(export_set::torn(dir2.path()), None);
    assert_eq!(temporaries(dir2.path()), 2);
    // Its temporaries are all there: the write can be finished, whole.
    let again = tempfile::tempdir().unwrap();
    for (n, t) in contents(dir.path()) {
        std::fs::write(again.path().join(n), t).unwrap();
    }
    assert_eq!(export_set::recover(again.path()), 3);
    assert_eq!(export_set::torn(again.path()), None);
    assert_eq!(temporaries(again.path()), 0);
    assert!(contents(again.path())
        .iter()
        .filter(|(n, _)| n != MANIFEST)
        .all(|(_, t)| t.starts_with("B: ")));
    // The next write replaces the whole set and removes the temporaries.
    outputs::write(dir.path(), &set("C"), true).unwrap();
    assert_eq!(export_set::torn(dir.path()), None);
    assert_eq!(temporaries(dir.path()), 0);
    assert!(contents(dir.path())
        .iter()
        .filter(|(n, _)| n != MANIFEST)
        .all(|(_, t)| t.starts_with("C: ")));
}

fn demo() -> Backend {
    Backend::Demo(Demo {
        script: Script {
            plan: "Initial state: ...\nGoal: ...\nActions: move, pick, drop".into(),
            model: CLEAN.into(),
            corrections: vec![],
            feedback: vec![],
        },
        chunk_delay: Duration::ZERO,
    })
}

fn opts() -> EngineOptions {
    EngineOptions {
        config: RunConfig {
            max_iterations: 3,
            ..RunConfig::default()
        },
        ..EngineOptions::default()
    }
}

/// A finished run in `dir`, then an export to `to` through the engine's command (as the TUI's).
async fn run_and_export(dir: &Path, to: &Path) {
    let (ctx, crx) = mpsc::unbounded_channel();
    let (ptx, mut prx) = mpsc::unbounded_channel();
    let mut e = Engine::start(dir, demo(), opts(), "carry balls", None)
        .unwrap()
        .with_progress(ptx)
        .with_commands(crx);
    let task = tokio::spawn(async move { e.run().await.map(|_| ()) });
    let mut sent = false;
    while let Some(p) = prx.recv().await {
        match p {
            Progress::ReviewRequested => ctx
                .send(Command::Decide(pddl_forge::pipeline::Decision::Accept))
                .unwrap(),
            Progress::Idle if !sent => {
                ctx.send(Command::Export {
                    dir: to.to_path_buf(),
                    overwrite: false,
                })
                .unwrap();
                sent = true;
            }
            Progress::Exported(r) => {
                r.unwrap();
                break;
            }
            _ => {}
        }
    }
    drop(ctx);
    task.await.unwrap().unwrap();
}

#[tokio::test]
async fn an_export_is_journaled_as_started_then_done() {
    let root = tempfile::tempdir().unwrap();
    let (dir, to) = (root.path().join("s"), root.path().join("x"));
    run_and_export(&dir, &to).await;
    let kinds: Vec<String> = std::fs::read_to_string(dir.join("journal.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["event"].to_string())
        .filter(|k| k.contains("export"))
        .collect();
    assert_eq!(kinds, ["\"export_started\"", "\"exported\""]);
    assert_eq!(export_set::torn(&to), None);
    assert_eq!(
        export_set::torn(&dir),
        None,
        "the session's own set is whole too"
    );
}

/// A finished run exported to `to`, then a second export to `to` journaled as started and killed
/// after its first rename, and the session's own outputs killed after their second rename.
async fn torn_twice(dir: &Path, to: &Path) -> Vec<(String, String)> {
    run_and_export(dir, to).await;
    let state = Engine::recorded(dir).unwrap();
    let mut files = outputs::files(&state);
    for (_, text) in files.iter_mut() {
        text.push_str("\n(another model's)\n");
    }
    let line = serde_json::to_string(&Event::ExportStarted {
        dir: to.display().to_string(),
        files: outputs::fingerprints(&files),
        fingerprint: None,
    })
    .unwrap();
    let mut journal = std::fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    journal.push_str(&line);
    journal.push('\n');
    std::fs::write(dir.join("journal.jsonl"), journal).unwrap();
    let _ = export_set::write_with(to, &files, true, &mut |s| match s {
        Stage::Rename(1) => Err(Stop::Kill),
        _ => Ok(()),
    });
    let _ = export_set::write_with(dir, &files, true, &mut |s| match s {
        Stage::Rename(2) => Err(Stop::Kill),
        _ => Ok(()),
    });
    assert!(export_set::torn(dir).is_some() && export_set::torn(to).is_some());
    files
}

#[tokio::test]
async fn a_resume_finishes_a_write_a_kill_stopped_after_its_manifest() {
    let root = tempfile::tempdir().unwrap();
    let (dir, to) = (root.path().join("s"), root.path().join("x"));
    let files = torn_twice(&dir, &to).await;
    let e = Engine::resume(&dir, demo(), opts()).unwrap();
    let notes = e.resume_notes().to_vec();
    drop(e);
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(
        notes[0].contains(&format!(
            "a write to {} stopped midway; it was finished",
            dir.display()
        )),
        "{notes:?}"
    );
    assert!(
        notes[1].contains(&format!(
            "a write to {} stopped midway; it was finished: {} file(s)",
            to.display(),
            files.len() - 1
        )),
        "{notes:?}"
    );
    // The export is the whole second set now: all of it, none of the first.
    assert_eq!(export_set::torn(&to), None);
    assert_eq!(temporaries(&to), 0);
    for (name, text) in &files {
        assert_eq!(
            &std::fs::read_to_string(to.join(name)).unwrap(),
            text,
            "{name}"
        );
    }
}

#[tokio::test]
async fn a_resume_reports_a_torn_export_and_a_torn_session_set() {
    let root = tempfile::tempdir().unwrap();
    let (dir, to) = (root.path().join("s"), root.path().join("x"));
    torn_twice(&dir, &to).await;
    // Without their temporaries, the writes cannot be finished.
    for d in [&dir, &to] {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            if pddl_forge::atomic::is_temporary(&e.file_name().to_string_lossy()) {
                std::fs::remove_file(e.path()).unwrap();
            }
        }
    }
    let mut e = Engine::resume(&dir, demo(), opts()).unwrap();
    let notes = e.resume_notes().to_vec();
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(
        notes[0].contains(&format!("the files in {} are not one set", dir.display()))
            && notes[0].contains("written again as one set"),
        "{notes:?}"
    );
    assert!(
        notes[1].contains("an export did not finish")
            && notes[1].contains(&format!("the files in {} are not one set", to.display())),
        "{notes:?}"
    );
    // The resumed run says so, and writes its own set again, whole.
    let (ptx, mut prx) = mpsc::unbounded_channel();
    e = e.with_progress(ptx);
    e.run().await.unwrap();
    drop(e);
    let mut said = Vec::new();
    while let Ok(p) = prx.try_recv() {
        if let Progress::Notice(n) = p {
            said.push(n);
        }
    }
    assert_eq!(said, notes);
    assert_eq!(export_set::torn(&dir), None);
    assert_eq!(temporaries(&dir), 0);
    assert!(
        export_set::torn(&to).is_some(),
        "the export is the human's to redo"
    );
}

#[test]
fn run_resume_on_the_command_line_says_the_outputs_were_torn() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("s");
    let forge = util::forge_demo;
    util::demo_gripper_run(&out);
    // What a kill after the first rename of a later write leaves: another model.json beside the
    // rest, and the temporaries of the files not yet renamed.
    std::fs::write(out.join("model.json"), CLEAN.replace("gripper", "gripper2")).unwrap();
    std::fs::write(out.join(".pddl-forge-a1b2c3.tmp"), "half").unwrap();
    let o = forge(&["run", "--resume", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("are not one set: model.json is not what its last write"),
        "{stderr}"
    );
    assert_eq!(export_set::torn(&out), None, "written again as one set");
    assert!(!out.join(".pddl-forge-a1b2c3.tmp").exists());
}

#[test]
fn a_manifest_this_writer_did_not_write_counts_as_torn_and_reads_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    outputs::write(dir.path(), &set("A"), true).unwrap();
    for forged in [
        r#"{"schema_version":1,"files":[{"name":"../../etc/passwd","sha256":"00","bytes":1}],"removed":[]}"#.to_string(),
        "not json".to_string(),
        format!("{{\"schema_version\":1,\"files\":[],\"removed\":[],\"pad\":\"{}\"}}", "x".repeat(1 << 20)),
    ] {
        std::fs::write(dir.path().join(MANIFEST), &forged).unwrap();
        let torn = export_set::torn(dir.path()).expect("torn");
        assert_eq!(torn.files, [MANIFEST]);
    }
}
