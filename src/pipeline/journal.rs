//! The session journal: an append-only file of JSON lines, one per event, flushed and synced per line,
//! guarded by an exclusive lock so two processes cannot write one session. Every decision about a
//! session (is there one? does it decode?) is made holding that lock, and nothing is changed until it
//! has been made. Session files are never opened through a symbolic link. Reading drops a torn last
//! line (a run killed mid-write resumes from its last complete event); any other line that does not
//! decode is an error naming its line, never skipped. The engine stamps each line with when it was
//! written (`"at_unix_ms"`); a line without a stamp (an older journal) reads as before, and the
//! session's working time ([`working_seconds`]) counts only what its stamps show.

use crate::atomic::{open_no_follow, remove_temporaries};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;
use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

pub const JOURNAL_FILE: &str = "journal.jsonl";
pub const LOCK_FILE: &str = "session.lock";
const LOCK_PATIENCE: std::time::Duration = std::time::Duration::from_millis(500);
const LOCK_POLL: std::time::Duration = std::time::Duration::from_millis(20);

#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("session {0} is in use by another pddl-forge process")]
    Locked(PathBuf),
    #[error("{} already holds a session; use --resume {} or another directory", .0.display(), .0.display())]
    Exists(PathBuf),
    #[error("{} holds no run to resume", .0.display())]
    NoSession(PathBuf),
    #[error("{} line {line}: {message}", path.display())]
    Undecodable {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// (`error`, not `source`: the message already says it, so a report of the error's chain
    /// does not say it twice.)
    #[error("{}", io_message(path, error))]
    Io { path: PathBuf, error: io::Error },
    #[error("cannot encode a journal event: {0}")]
    Encode(#[from] serde_json::Error),
}

/// `PATH: error`, or the error alone when it already starts with the path (a file in the way of a
/// directory names itself).
fn io_message(path: &Path, error: &io::Error) -> String {
    let e = error.to_string();
    let p = path.display().to_string();
    if e.starts_with(&p) {
        e
    } else {
        format!("{p}: {e}")
    }
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> JournalError + '_ {
    move |error| JournalError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// An open journal, holding the session lock until dropped.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
    _lock: File,
}

/// What a journal held when read back: every complete line, decoded.
#[derive(Debug)]
pub struct Replay<T = Value> {
    pub events: Vec<T>,
    /// Bytes after the last complete line (an event cut off by a crash), dropped on resume.
    pub truncated_tail: usize,
}

/// An existing session whose lock is held and whose journal has been read, with nothing changed
/// yet. Dropping it releases the lock and leaves every file as it was; [`Locked::into_journal`]
/// commits to writing.
#[derive(Debug)]
pub struct Locked<T> {
    pub replay: Replay<T>,
    dir: PathBuf,
    journal: Journal,
    complete: u64,
}

/// True when the journal at `path` is a regular file without one complete line (empty, or only a
/// torn first line): what a start killed before its first synced event leaves.
fn holds_no_event(path: &Path) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return false;
    };
    if !meta.file_type().is_file() {
        return false;
    }
    match std::fs::read(path) {
        Ok(bytes) => !bytes.contains(&b'\n'),
        Err(_) => false,
    }
}

impl Journal {
    /// Starts the journal of a new session in `dir` (created if needed): takes the lock, then refuses
    /// when a journal is there already ([`JournalError::Exists`], nothing written); otherwise creates
    /// it and removes the temporaries an interrupted save left.
    pub fn create(dir: &Path) -> Result<Journal, JournalError> {
        crate::atomic::create_dirs(dir).map_err(io_err(dir))?;
        let lock = take_lock(dir)?;
        let path = dir.join(JOURNAL_FILE);
        // `create_new` also refuses a symbolic link (even a dangling one) at the journal's name.
        let file = match open_no_follow(
            &path,
            OpenOptions::new().create_new(true).append(true).read(true),
        ) {
            Ok(f) => f,
            // A journal with no complete line is no session: a start killed before its first
            // event was synced. Under the lock it is safe to start over in it.
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && holds_no_event(&path) => {
                let f = open_no_follow(&path, OpenOptions::new().append(true).read(true))
                    .map_err(io_err(&path))?;
                f.set_len(0).map_err(io_err(&path))?;
                f
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                return Err(JournalError::Exists(dir.to_path_buf()))
            }
            Err(e) => return Err(io_err(&path)(e)),
        };
        remove_temporaries(dir).map_err(io_err(dir))?;
        Ok(Journal {
            file,
            path,
            _lock: lock,
        })
    }

    /// Opens the journal of the existing session `dir`: takes the lock, then reads and decodes every
    /// complete line as a `T`. Changes nothing: a session that is refused after this (no run, the
    /// wrong provider) is left exactly as it was. A missing journal is [`JournalError::NoSession`]
    /// and creates nothing.
    pub fn lock<T: DeserializeOwned>(dir: &Path) -> Result<Locked<T>, JournalError> {
        let path = dir.join(JOURNAL_FILE);
        if std::fs::symlink_metadata(&path).is_err() {
            return Err(JournalError::NoSession(dir.to_path_buf()));
        }
        let lock = take_lock(dir)?;
        let mut file = open_no_follow(&path, OpenOptions::new().append(true).read(true))
            .map_err(io_err(&path))?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(io_err(&path))?;
        let (replay, complete) = decode(&bytes, &path)?;
        Ok(Locked {
            replay,
            dir: dir.to_path_buf(),
            journal: Journal {
                file,
                path,
                _lock: lock,
            },
            complete,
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

    /// Appends one event with the time it is written (`"at_unix_ms"`, milliseconds since the Unix
    /// epoch) as one more field of its JSON object; an event that is not an object is written as
    /// [`Journal::append`] writes it.
    pub fn append_stamped<T: Serialize>(&mut self, event: &T) -> Result<(), JournalError> {
        let mut v = serde_json::to_value(event)?;
        if let Value::Object(m) = &mut v {
            m.insert(STAMP.into(), Value::from(now_unix_ms()));
        }
        self.append(&v)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The field of a journal line that says when it was written.
pub const STAMP: &str = "at_unix_ms";

fn now_unix_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis().min(u64::MAX as u128) as u64)
}

/// How long the session's processes worked, from its lines' stamps: each process's part runs from
/// the line that began it (`run_started`, `resumed`) to the last stamped line it wrote; the parts are
/// summed, so the hours between a stop and its resume are not counted. Lines without a stamp (older
/// journals) add nothing; a stamp earlier than its part's start (a clock set back) adds nothing.
pub fn working_seconds(events: &[Value]) -> f64 {
    let mut total_ms: u64 = 0;
    let mut part: Option<(u64, u64)> = None;
    for e in events {
        let begins = matches!(
            e.get("event").and_then(Value::as_str),
            Some("run_started" | "resumed")
        );
        let at = e.get(STAMP).and_then(Value::as_u64);
        if begins {
            if let Some((from, to)) = part.take() {
                total_ms = total_ms.saturating_add(to.saturating_sub(from));
            }
            part = at.map(|t| (t, t));
        } else if let (Some(t), Some((_, to))) = (at, part.as_mut()) {
            *to = (*to).max(t);
        }
    }
    if let Some((from, to)) = part {
        total_ms = total_ms.saturating_add(to.saturating_sub(from));
    }
    total_ms as f64 / 1000.0
}

impl<T> Locked<T> {
    /// Commits to writing the session: cuts off a torn last line (so new events start on a fresh
    /// line) and removes the temporaries an interrupted save left. Returns the events read and the
    /// journal, open for appending, still holding the lock.
    pub fn into_journal(self) -> Result<(Vec<T>, Journal), JournalError> {
        let Locked {
            replay,
            dir,
            journal,
            complete,
        } = self;
        if replay.truncated_tail > 0 {
            journal
                .file
                .set_len(complete)
                .map_err(io_err(&journal.path))?;
        }
        remove_temporaries(&dir).map_err(io_err(&dir))?;
        Ok((replay.events, journal))
    }
}

/// Opens the lock file of `dir` (never through a symbolic link) and takes its exclusive lock.
fn take_lock(dir: &Path) -> Result<File, JournalError> {
    let lock_path = dir.join(LOCK_FILE);
    let lock = open_no_follow(
        &lock_path,
        OpenOptions::new().create(true).truncate(false).write(true),
    )
    .map_err(io_err(&lock_path))?;
    // A busy lock is retried briefly: a child process forked by another thread holds a copy of our
    // descriptors until it execs, which can outlive the `Journal` that released the lock.
    let mut waited = std::time::Duration::ZERO;
    loop {
        match lock.try_lock() {
            Ok(()) => return Ok(lock),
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
}

/// Decodes the complete lines of a journal's bytes; returns them with the length of that prefix.
/// The bytes after the last newline are a torn tail (dropped); a complete line that is not JSON, or
/// not a `T`, is an error with its 1-based line number.
fn decode<T: DeserializeOwned>(
    bytes: &[u8],
    path: &Path,
) -> Result<(Replay<T>, u64), JournalError> {
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut events = Vec::new();
    for (i, line) in bytes[..complete]
        .split_inclusive(|&b| b == b'\n')
        .enumerate()
    {
        let event = serde_json::from_slice::<T>(line).map_err(|e| JournalError::Undecodable {
            path: path.to_path_buf(),
            line: i + 1,
            message: e.to_string(),
        })?;
        events.push(event);
    }
    let replay = Replay {
        events,
        truncated_tail: bytes.len() - complete,
    };
    Ok((replay, complete as u64))
}

/// Reads the events of session `dir` as `T`s without its lock and without changing anything (lines
/// are appended whole; one being written now reads as a torn tail). The journal is not read through
/// a symbolic link.
pub fn read<T: DeserializeOwned>(dir: &Path) -> Result<Replay<T>, JournalError> {
    let path = dir.join(JOURNAL_FILE);
    let mut file = match open_no_follow(&path, OpenOptions::new().read(true)) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(JournalError::NoSession(dir.to_path_buf()))
        }
        Err(e) => return Err(io_err(&path)(e)),
    };
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(io_err(&path))?;
    Ok(decode(&bytes, &path)?.0)
}

/// Reads the events of session `dir` as JSON values ([`read`]).
pub fn replay(dir: &Path) -> Result<Replay, JournalError> {
    read(dir)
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
    fn stamped_lines_say_when_and_old_lines_without_a_stamp_still_read() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(JOURNAL_FILE);
        // Lines as older versions wrote them: no stamp.
        std::fs::write(
            &p,
            "{\"event\":\"run_started\",\"goal\":\"g\"}\n{\"event\":\"prompt_sent\"}\n",
        )
        .unwrap();
        let (events, mut j) = Journal::lock::<Value>(dir.path())
            .unwrap()
            .into_journal()
            .unwrap();
        assert_eq!(working_seconds(&events), 0.0, "no stamps: nothing known");
        j.append_stamped(&json!({"event": "resumed"})).unwrap();
        drop(j);
        let r = replay(dir.path()).unwrap();
        assert_eq!(r.events.len(), 3);
        assert!(r.events[0].get(STAMP).is_none());
        let at = r.events[2][STAMP].as_u64().expect("a stamp");
        assert!(at > 1_700_000_000_000, "{at}");
        assert_eq!(r.events[2]["event"], "resumed");
    }

    #[test]
    fn working_time_sums_each_process_part_and_skips_the_gap_between() {
        let line = |event: &str, at: Option<u64>| match at {
            Some(t) => json!({"event": event, STAMP: t}),
            None => json!({"event": event}),
        };
        let events = vec![
            // An older process: no stamps at all.
            line("run_started", None),
            line("prompt_sent", None),
            // A resume stamped from here on: 5 s of work ...
            line("resumed", Some(1_000_000)),
            line("response_received", Some(1_003_000)),
            line("decided", Some(1_005_000)),
            // ... a day off ...
            line("resumed", Some(87_400_000)),
            // ... and 2.5 s more (a clock set back adds nothing).
            line("planned", Some(87_402_500)),
            line("decided", Some(80_000_000)),
        ];
        assert_eq!(working_seconds(&events), 7.5);
        assert_eq!(working_seconds(&events[..2]), 0.0);
    }

    #[test]
    fn appends_replays_and_survives_a_torn_line() {
        let dir = tempfile::tempdir().unwrap();
        {
            let mut j = Journal::create(dir.path()).unwrap();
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
        // Locking reads the same and changes nothing; committing cuts the torn tail.
        let before = std::fs::read(&p).unwrap();
        let locked = Journal::lock::<Value>(dir.path()).unwrap();
        assert_eq!(locked.replay.events.len(), 2);
        assert_eq!(std::fs::read(&p).unwrap(), before);
        let (events, mut j) = locked.into_journal().unwrap();
        assert_eq!(events.len(), 2);
        j.append(&json!({"event": "d"})).unwrap();
        let r = replay(dir.path()).unwrap();
        assert_eq!(r.events.len(), 3);
        assert_eq!(r.truncated_tail, 0);
        assert_eq!(r.events[2]["event"], "d");
    }

    #[test]
    fn a_complete_line_that_does_not_decode_is_an_error_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(JOURNAL_FILE);
        std::fs::write(&p, "{\"n\": 1}\nnot json\n{\"n\": 3}\n{\"n\"").unwrap();
        let before = std::fs::read(&p).unwrap();
        for err in [
            replay(dir.path()).unwrap_err(),
            Journal::lock::<Value>(dir.path()).unwrap_err(),
        ] {
            assert!(
                matches!(err, JournalError::Undecodable { line: 2, .. }),
                "{err}"
            );
            let text = err.to_string();
            assert!(text.contains("journal.jsonl line 2: expected"), "{text}");
        }
        assert_eq!(std::fs::read(&p).unwrap(), before, "nothing was cut");
        // Valid JSON of the wrong shape is refused the same way.
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct N {
            n: u32,
        }
        std::fs::write(&p, "{\"n\": 1}\n{\"m\": 2}\n").unwrap();
        let err = read::<N>(dir.path()).unwrap_err();
        assert!(
            err.to_string().contains("line 2: missing field `n`"),
            "{err}"
        );
    }

    #[test]
    fn an_existing_journal_is_refused_by_create_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        Journal::create(dir.path())
            .unwrap()
            .append(&json!({"event": "a"}))
            .unwrap();
        let err = Journal::create(dir.path()).unwrap_err();
        assert!(matches!(err, JournalError::Exists(_)), "{err}");
        assert!(err.to_string().contains("already holds a session"), "{err}");
        assert_eq!(replay(dir.path()).unwrap().events.len(), 1);
    }

    #[test]
    fn a_missing_journal_is_no_session_and_creates_nothing() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("never");
        assert!(matches!(
            Journal::lock::<Value>(&dir),
            Err(JournalError::NoSession(_))
        ));
        assert!(matches!(
            read::<Value>(&dir),
            Err(JournalError::NoSession(_))
        ));
        assert!(!dir.exists());
    }

    #[test]
    fn two_writers_cannot_share_a_session() {
        let dir = tempfile::tempdir().unwrap();
        let _first = Journal::create(dir.path()).unwrap();
        assert!(matches!(
            Journal::create(dir.path()),
            Err(JournalError::Locked(_))
        ));
        assert!(matches!(
            Journal::lock::<Value>(dir.path()),
            Err(JournalError::Locked(_))
        ));
    }
}
