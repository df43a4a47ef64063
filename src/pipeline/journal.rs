//! The session journal: an append-only file of JSON lines, one per event, flushed and synced per line,
//! guarded by an exclusive lock so two processes cannot write one session. Reading stops at the last
//! complete line, so a run killed mid-write resumes from its last complete event.

use serde::Serialize;
use serde_json::Value;
use std::fs::{File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

pub const JOURNAL_FILE: &str = "journal.jsonl";
pub const LOCK_FILE: &str = "session.lock";
const LOCK_PATIENCE: std::time::Duration = std::time::Duration::from_millis(500);
const LOCK_POLL: std::time::Duration = std::time::Duration::from_millis(20);

#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("session {0} is in use by another pddl-forge process")]
    Locked(PathBuf),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("cannot encode a journal event: {0}")]
    Encode(#[from] serde_json::Error),
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> JournalError + '_ {
    move |source| JournalError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An open journal, holding the session lock until dropped.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
    _lock: File,
}

/// What a journal held when read back.
#[derive(Debug, Default)]
pub struct Replay {
    pub events: Vec<Value>,
    /// Bytes after the last complete line (an event cut off by a crash), dropped on resume.
    pub truncated_tail: usize,
    /// Complete lines that were not valid JSON (should not happen; counted, not fatal).
    pub corrupt_lines: usize,
}

impl Journal {
    /// Opens (creating if needed) the journal of session `dir` for appending, taking its lock. A torn
    /// last line left by a crash is cut off first, so new events start on a fresh line.
    pub fn open(dir: &Path) -> Result<Journal, JournalError> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let lock_path = dir.join(LOCK_FILE);
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io_err(&lock_path))?;
        // A busy lock is retried briefly: a child process forked by another thread holds a copy of our
        // descriptors until it execs, which can outlive the `Journal` that released the lock.
        let mut waited = std::time::Duration::ZERO;
        loop {
            match lock.try_lock() {
                Ok(()) => break,
                Err(std::fs::TryLockError::WouldBlock) if waited < LOCK_PATIENCE => {
                    std::thread::sleep(LOCK_POLL);
                    waited += LOCK_POLL;
                }
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(JournalError::Locked(dir.to_path_buf()))
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io_err(&lock_path)(e)),
            }
        }
        let path = dir.join(JOURNAL_FILE);
        let complete = complete_len(&path)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(&path)
            .map_err(io_err(&path))?;
        let len = file.metadata().map_err(io_err(&path))?.len();
        if complete < len {
            file.set_len(complete).map_err(io_err(&path))?;
        }
        Ok(Journal {
            file,
            path,
            _lock: lock,
        })
    }

    /// Appends one event as a single JSON line and makes it durable before returning.
    pub fn append<T: Serialize>(&mut self, event: &T) -> Result<(), JournalError> {
        let mut line = serde_json::to_vec(event)?;
        line.push(b'\n');
        self.file.write_all(&line).map_err(io_err(&self.path))?;
        self.file.sync_data().map_err(io_err(&self.path))?;
        Ok(())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Length of the prefix of the file made of complete (newline-terminated) lines.
fn complete_len(path: &Path) -> Result<u64, JournalError> {
    match std::fs::read(path) {
        Ok(bytes) => Ok(bytes
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i as u64 + 1)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(0),
        Err(e) => Err(io_err(path)(e)),
    }
}

/// Reads the events of session `dir` (no lock needed: lines are appended whole).
pub fn replay(dir: &Path) -> Result<Replay, JournalError> {
    let path = dir.join(JOURNAL_FILE);
    let file = File::open(&path).map_err(io_err(&path))?;
    let mut reader = BufReader::new(file);
    let mut out = Replay::default();
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let n = reader.read_until(b'\n', &mut buf).map_err(io_err(&path))?;
        if n == 0 {
            break;
        }
        if buf.last() != Some(&b'\n') {
            out.truncated_tail = n;
            break;
        }
        match serde_json::from_slice::<Value>(&buf) {
            Ok(v) => out.events.push(v),
            Err(_) => out.corrupt_lines += 1,
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn journaled_seconds_read_back_bit_for_bit() {
        // Call durations are `Duration::as_secs_f64()` values; 1.1923891420000001 came back as
        // 1.192389142 before serde_json's float_roundtrip, and a resumed run's report differed from
        // the run it resumed.
        let mut xs = vec![1.192_389_142_000_000_1_f64];
        xs.extend(
            (0..20_000u64)
                .map(|i| std::time::Duration::from_nanos(1_192_389_142 + i * 7_919).as_secs_f64()),
        );
        for x in xs {
            let line = serde_json::to_string(&json!({ "seconds": x })).unwrap();
            let back: serde_json::Value = serde_json::from_str(&line).unwrap();
            assert_eq!(
                back["seconds"].as_f64().unwrap().to_bits(),
                x.to_bits(),
                "{line}"
            );
        }
    }

    #[test]
    fn appends_replays_and_survives_a_torn_line() {
        let dir = tempfile::tempdir().unwrap();
        {
            let mut j = Journal::open(dir.path()).unwrap();
            j.append(&json!({"event": "a", "n": 1})).unwrap();
            j.append(&json!({"event": "b", "text": "line\nbreak"}))
                .unwrap();
        }
        // Simulate a crash in the middle of writing a third event.
        let p = dir.path().join(JOURNAL_FILE);
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"event\": \"c\", \"te").unwrap();
        drop(f);
        let r = replay(dir.path()).unwrap();
        assert_eq!(r.events.len(), 2);
        assert!(r.truncated_tail > 0);
        assert_eq!(r.events[1]["text"], "line\nbreak");
        // Resuming cuts the torn tail and continues on a clean line.
        let mut j = Journal::open(dir.path()).unwrap();
        j.append(&json!({"event": "d"})).unwrap();
        let r = replay(dir.path()).unwrap();
        assert_eq!(r.events.len(), 3);
        assert_eq!(r.truncated_tail, 0);
        assert_eq!(r.events[2]["event"], "d");
    }

    #[test]
    fn two_writers_cannot_share_a_session() {
        let dir = tempfile::tempdir().unwrap();
        let _first = Journal::open(dir.path()).unwrap();
        assert!(matches!(
            Journal::open(dir.path()),
            Err(JournalError::Locked(_))
        ));
    }
}
