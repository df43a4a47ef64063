//! The sessions a sessions directory holds, most recently written first, for the start screen to
//! offer their resume: each named by its directory and described by its journal's first event.

use super::event::Event;
use super::journal::JOURNAL_FILE;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// How many directory entries are looked at, and how much of a journal's first line is read.
const MAX_ENTRIES: usize = 10_000;
const MAX_FIRST_LINE: u64 = 64 * 1024;

/// A session that can be offered for a resume.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecentSession {
    pub dir: PathBuf,
    /// The directory's name, control characters shown as symbols.
    pub name: String,
    /// The scenario, or the start of the goal, as the journal's first event says.
    pub label: String,
}

/// What the journal's first event says the session is, or `None` when it is no session's start.
fn label_of(journal: &Path) -> Option<String> {
    let mut text = String::new();
    std::fs::File::open(journal)
        .ok()?
        .take(MAX_FIRST_LINE)
        .read_to_string(&mut text)
        .ok()?;
    let first = text.lines().next()?;
    match serde_json::from_str::<Event>(first).ok()? {
        Event::RunStarted { goal, scenario, .. } => {
            let label = match scenario {
                Some(s) => s,
                None => goal,
            };
            Some(crate::text::sanitize_line(&label).into_owned())
        }
        _ => None,
    }
}

/// Up to `max` sessions under `root`, the most recently written journal first. A directory
/// without a readable journal is left out; an unreadable `root` gives none.
pub fn recent_sessions(root: &Path, max: usize) -> Vec<RecentSession> {
    let Ok(entries) = std::fs::read_dir(root) else {
        return Vec::new();
    };
    let mut found: Vec<(SystemTime, PathBuf)> = entries
        .take(MAX_ENTRIES)
        .flatten()
        .filter_map(|e| {
            let journal = e.path().join(JOURNAL_FILE);
            let written = std::fs::metadata(&journal).ok()?.modified().ok()?;
            Some((written, e.path()))
        })
        .collect();
    found.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| b.1.cmp(&a.1)));
    found
        .into_iter()
        .filter_map(|(_, dir)| {
            let label = label_of(&dir.join(JOURNAL_FILE))?;
            let name = dir.file_name()?.to_string_lossy();
            let name = crate::text::sanitize_line(&name).into_owned();
            Some(RecentSession { dir, name, label })
        })
        .take(max)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session(root: &Path, name: &str, first: &str) {
        let d = root.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join(JOURNAL_FILE),
            format!("{first}\n{{\"event\":\"other\"}}\n"),
        )
        .unwrap();
    }

    #[test]
    fn newest_first_labelled_by_scenario_or_goal_and_bounded() {
        let root = tempfile::tempdir().unwrap();
        let start = |goal: &str, scenario: Option<&str>| {
            serde_json::json!({"event": "run_started", "version": "0.1.0", "goal": goal,
                "scenario": scenario, "provider": "demo", "model": "m", "max_iterations": 15,
                "repairs": false, "reachability_feedback": false})
            .to_string()
        };
        session(
            root.path(),
            "100-gripper",
            &start("carry balls", Some("gripper")),
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        session(
            root.path(),
            "200-goal",
            &start("deliver \u{1b}[31mtwo parcels", None),
        );
        session(root.path(), "300-broken", "not json");
        std::fs::create_dir_all(root.path().join("400-empty")).unwrap();
        let got = recent_sessions(root.path(), 5);
        let names: Vec<&str> = got.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["200-goal", "100-gripper"]);
        assert_eq!(got[1].label, "gripper");
        assert!(!got[0].label.contains('\u{1b}'), "{}", got[0].label);
        assert!(got[0].label.contains("two parcels"));
        assert_eq!(recent_sessions(root.path(), 1).len(), 1);
        assert!(recent_sessions(&root.path().join("missing"), 5).is_empty());
    }
}
