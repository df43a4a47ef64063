//! Writing a run's files as one set, and telling a torn set apart. A write puts every file beside
//! its target as a temporary (synced) first — a failure there removes them and changes nothing —
//! then writes the set's manifest (`pddl-forge-export.json`: each file's name, SHA-256, size and
//! temporary, and the files the set removes), then renames the temporaries into place. A write
//! stopped after its manifest is finished from the temporaries it left ([`recover`]); a directory
//! whose files still are not those of its manifest is reported ([`torn`]).

use super::event::ExportedFile;
use crate::atomic::{is_temporary, open_no_follow, TEMP_PREFIX, TEMP_SUFFIX};
use serde::{Deserialize, Serialize};
use std::fs::OpenOptions;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// The manifest's file name (in the directory written).
pub const MANIFEST: &str = "pddl-forge-export.json";

/// The longest directory name a report shows (in characters).
const MAX_SHOWN_DIR: usize = 200;

/// A manifest longer than this was not written here (it is read as torn).
const MAX_MANIFEST: usize = 64 * 1024;

/// Files an earlier write may have left that belong to one model only: when this write does not
/// produce them, they are removed (after asking, like an overwrite).
const MODEL_BOUND: [&str; 3] = ["plan.txt", "domain.pddl", "problem.pddl"];

/// Why an export wrote nothing, or stopped.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ExportError {
    /// These files exist in the directory; nothing was written (ask before overwriting).
    #[error("{}", .0.join(", "))]
    Exists(Vec<String>),
    /// Writing failed (the message names the file).
    #[error("{0}")]
    Failed(String),
}

/// Each file's name, SHA-256 and size, as an export journals them.
pub fn fingerprints(files: &[(String, String)]) -> Vec<ExportedFile> {
    files
        .iter()
        .map(|(name, text)| ExportedFile {
            name: name.clone(),
            sha256: crate::digest::sha256_hex(text.as_bytes()),
            bytes: text.len() as u64,
        })
        .collect()
}

/// What a set's manifest says: the files written and the model-bound files it removed.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    pub schema_version: u32,
    pub files: Vec<ExportedFile>,
    pub removed: Vec<String>,
    /// The temporary each file of `files` is renamed from (same order): what [`recover`] renames
    /// into place when a write stopped before it did.
    #[serde(default)]
    pub temporaries: Vec<String>,
}

fn stale<'a>(files: &'a [(String, String)]) -> impl Iterator<Item = &'static str> + 'a {
    MODEL_BOUND
        .into_iter()
        .filter(|s| files.iter().all(|(n, _)| n != s))
}

/// Names of the files in `dir` that writing `files` would replace or remove.
pub fn existing(dir: &Path, files: &[(String, String)]) -> Vec<String> {
    let exists = |n: &str| std::fs::symlink_metadata(dir.join(n)).is_ok();
    let mut names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    names.extend(stale(files).map(str::to_string));
    names.retain(|n| exists(n));
    names
}

/// The model-bound files in `dir` that writing `files` would remove (those `files` no longer has):
/// what a change of model must name before it rewrites a directory.
pub fn removed_by(dir: &Path, files: &[(String, String)]) -> Vec<String> {
    stale(files)
        .filter(|n| std::fs::symlink_metadata(dir.join(n)).is_ok())
        .map(str::to_string)
        .collect()
}

/// A point of a write where [`write_with`] asks its hook whether to go on (tests stop it there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Before the temporary of the file with this index is written.
    Temporary(usize),
    /// Before the temporary of the file with this index is renamed into place.
    Rename(usize),
}

/// How a hook stops a write: as a failure (the writer cleans up what it can) or as a kill (it
/// stops there and then, leaving everything as a killed process would).
#[derive(Debug)]
pub enum Stop {
    Fail(io::Error),
    Kill,
}

/// Writes `files` into `dir` (created) as one set. Without `overwrite`, nothing is written when
/// any of them exists, or any model-bound file this write would remove. Files of an earlier write
/// that this state no longer produces (a `plan.txt` for another model) are removed, so a directory
/// never holds a plan beside a model it does not solve. The files are readable by others as the
/// umask allows (0644 under the usual 022): exports are meant to be shared, unlike the session's
/// own files.
pub fn write(
    dir: &Path,
    files: &[(String, String)],
    overwrite: bool,
) -> Result<Vec<ExportedFile>, ExportError> {
    write_with(dir, files, overwrite, &mut |_| Ok(()))
}

/// [`write`], asking `hook` before each temporary and each rename (what tests use to make a write
/// fail, or stop as if killed, midway).
pub fn write_with(
    dir: &Path,
    files: &[(String, String)],
    overwrite: bool,
    hook: &mut dyn FnMut(Stage) -> Result<(), Stop>,
) -> Result<Vec<ExportedFile>, ExportError> {
    if !overwrite {
        let exists = existing(dir, files);
        if !exists.is_empty() {
            return Err(ExportError::Exists(exists));
        }
    }
    // A file where a directory must be is named (`atomic::create_dirs`), not the OS's "File exists".
    crate::atomic::create_dirs(dir).map_err(|e| {
        ExportError::Failed(if e.kind() == std::io::ErrorKind::AlreadyExists {
            format!("{e}: choose another directory")
        } else {
            format!("cannot create {}: {e}", dir.display())
        })
    })?;
    for name in files.iter().map(|(n, _)| n.as_str()).chain([MANIFEST]) {
        let path = dir.join(name);
        if path.is_dir() {
            return Err(ExportError::Failed(format!(
                "{} is a directory: cannot write {name} there",
                path.display()
            )));
        }
    }
    let failed = |path: &Path, e: io::Error| {
        ExportError::Failed(format!("cannot write {}: {e}", path.display()))
    };
    let killed = || ExportError::Failed("the write was stopped".into());
    // Temporaries of an earlier write that stopped midway are no one's: they go first.
    remove_own_temporaries(dir);
    let mut temps: Vec<tempfile::TempPath> = Vec::new();
    for (i, (name, text)) in files.iter().enumerate() {
        let path = dir.join(name);
        let t = match hook(Stage::Temporary(i)) {
            Ok(()) => temporary(dir, text.as_bytes()),
            Err(Stop::Fail(e)) => Err(e),
            Err(Stop::Kill) => {
                temps.into_iter().for_each(|t| drop(t.keep()));
                return Err(killed());
            }
        };
        // On a failure the temporaries written so far are removed as `temps` drops.
        temps.push(t.map_err(|e| failed(&path, e))?);
    }
    let out: Vec<ExportedFile> = fingerprints(files);
    let manifest = Manifest {
        schema_version: 1,
        files: out.clone(),
        removed: stale(files).map(str::to_string).collect(),
        temporaries: temps
            .iter()
            .map(|t| {
                t.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
            .collect(),
    };
    let bytes = serde_json::to_vec_pretty(&manifest).unwrap_or_default();
    let manifest_path = dir.join(MANIFEST);
    temporary(dir, &bytes)
        .and_then(|t| t.persist(&manifest_path).map_err(|e| e.error))
        .map_err(|e| failed(&manifest_path, e))?;
    // From here the manifest names the new set: a stop before the last rename leaves a directory
    // that `torn` reports.
    let mut renames = temps.into_iter().zip(files).enumerate();
    while let Some((i, (t, (name, _)))) = renames.next() {
        let path = dir.join(name);
        match hook(Stage::Rename(i)) {
            Ok(()) => {}
            Err(Stop::Fail(e)) => return Err(failed(&path, e)),
            Err(Stop::Kill) => {
                drop(t.keep());
                renames.for_each(|(_, (t, _))| drop(t.keep()));
                return Err(killed());
            }
        }
        t.persist(&path).map_err(|e| failed(&path, e.error))?;
    }
    for name in &manifest.removed {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_ok() {
            std::fs::remove_file(&path)
                .map_err(|e| ExportError::Failed(format!("{}: {e}", path.display())))?;
        }
    }
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(out)
}

/// A synced temporary in `dir` holding `bytes`, removed when dropped unless persisted.
fn temporary(dir: &Path, bytes: &[u8]) -> io::Result<tempfile::TempPath> {
    let mut b = tempfile::Builder::new();
    b.prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = b.tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    Ok(tmp.into_temp_path())
}

/// Removes this writer's temporaries from `dir` (best effort: one that cannot be removed is left).
fn remove_own_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if is_file && e.file_name().to_str().is_some_and(is_temporary) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// How a directory differs from the set its manifest names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Torn {
    pub dir: PathBuf,
    /// Files of the set that are missing or hold other bytes, and removed files still there.
    pub files: Vec<String>,
    /// Temporaries the stopped write left.
    pub temporaries: usize,
}

impl std::fmt::Display for Torn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The directory comes from the journal: shown on one line, bounded.
        let dir = self.dir.display().to_string();
        let dir = crate::text::sanitize_line(&dir);
        let dir: String = match dir.char_indices().nth(MAX_SHOWN_DIR) {
            Some((i, _)) => format!("{}…", &dir[..i]),
            None => dir.into_owned(),
        };
        write!(
            f,
            "the files in {dir} are not one set: {} {} not what its last write ({MANIFEST}) wrote — \
             that write stopped midway, or they were changed since",
            self.files.join(", "),
            if self.files.len() == 1 { "is" } else { "are" }
        )?;
        if self.temporaries > 0 {
            write!(f, " (and left {} temporary file(s))", self.temporaries)?;
        }
        Ok(())
    }
}

/// At most `max` bytes of `path` (one more tells a longer file), never through a link.
fn read_no_follow(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    let f = open_no_follow(path, OpenOptions::new().read(true))?;
    let mut bytes = Vec::new();
    f.take(max.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The manifest of `dir`: `Ok(None)` when there is none, `Err(())` when it is not one this writer
/// wrote (over 64 KiB, not its JSON, or naming anything but plain files of this directory).
fn manifest_of(dir: &Path) -> Result<Option<Manifest>, ()> {
    let bytes = match read_no_follow(&dir.join(MANIFEST), MAX_MANIFEST as u64) {
        Ok(b) => b,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(_) => return Err(()),
    };
    let plain = |n: &str| {
        !n.is_empty() && n.len() <= 64 && n != ".." && !n.contains(['/', '\\']) && n.is_ascii()
    };
    let m = (bytes.len() <= MAX_MANIFEST)
        .then(|| serde_json::from_slice::<Manifest>(&bytes).ok())
        .flatten()
        .filter(|m| {
            m.files.iter().map(|f| f.name.as_str()).all(plain)
                && m.removed.iter().map(String::as_str).all(plain)
                && m.temporaries.iter().all(|t| plain(t) && is_temporary(t))
        })
        .ok_or(())?;
    Ok(Some(m))
}

/// Whether `path` holds exactly the bytes `f` names.
fn holds(path: &Path, f: &ExportedFile) -> bool {
    read_no_follow(path, f.bytes).is_ok_and(|b| crate::digest::sha256_hex(&b) == f.sha256)
}

/// Finishes a write that stopped after its manifest: each file not yet in place whose temporary
/// is still there, whole, is renamed into place, and once every file is, the files the set
/// removes are removed. Returns how many files it put in place (0: nothing to finish, or nothing
/// it could — [`torn`] then says what is left).
pub fn recover(dir: &Path) -> usize {
    let Ok(Some(m)) = manifest_of(dir) else {
        return 0;
    };
    let mut renamed = 0;
    for (f, t) in m.files.iter().zip(&m.temporaries) {
        let path = dir.join(&f.name);
        let tmp = dir.join(t);
        if !holds(&path, f) && holds(&tmp, f) && std::fs::rename(&tmp, &path).is_ok() {
            renamed += 1;
        }
    }
    if m.files.iter().all(|f| holds(&dir.join(&f.name), f)) {
        for r in &m.removed {
            let _ = std::fs::remove_file(dir.join(r));
        }
    }
    if renamed > 0 {
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    renamed
}

/// The ways `dir` differs from its manifest (`None`: it holds exactly its last set, or no
/// manifest — nothing was written there as a set, or the first write stopped before any file was
/// replaced). A manifest this writer did not write counts as torn.
pub fn torn(dir: &Path) -> Option<Torn> {
    let mut files = Vec::new();
    match manifest_of(dir) {
        Ok(None) => return None,
        Ok(Some(m)) => {
            for f in &m.files {
                if !holds(&dir.join(&f.name), f) {
                    files.push(f.name.clone());
                }
            }
            for r in &m.removed {
                if std::fs::symlink_metadata(dir.join(r)).is_ok() {
                    files.push(r.clone());
                }
            }
        }
        Err(()) => files.push(MANIFEST.to_string()),
    }
    if files.is_empty() {
        return None;
    }
    let temporaries = std::fs::read_dir(dir)
        .map(|es| {
            es.flatten()
                .filter(|e| e.file_name().to_str().is_some_and(is_temporary))
                .count()
        })
        .unwrap_or(0);
    Some(Torn {
        dir: dir.to_path_buf(),
        files,
        temporaries,
    })
}
