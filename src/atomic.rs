//! Safe file writes: atomic saves (a temporary file beside the target, fsync, rename over the target,
//! fsync the directory — a crash leaves the old file or the new one, never half of one), writes and
//! opens that never follow a symbolic link, and the clean-up of temporaries an interrupted save left.
//!
//! A save never writes through a symbolic link either: the temporary is created new (`O_EXCL`, a
//! random name) and `rename` replaces the target's directory entry — a link there is replaced, the
//! file it pointed to is left alone.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::Path;

/// How the temporaries of [`write_atomic`] are named: `.pddl-forge-XXXXXX.tmp`.
pub const TEMP_PREFIX: &str = ".pddl-forge-";
pub const TEMP_SUFFIX: &str = ".tmp";

/// Creates `dir` and its parents; a file where a directory must be is named (the OS says only
/// "File exists", naming nothing).
pub fn create_dirs(dir: &Path) -> io::Result<()> {
    if let Some(file) = dir
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && fs::metadata(a).is_ok_and(|m| !m.is_dir()))
    {
        return Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!("{} is a file, not a directory", file.display()),
        ));
    }
    fs::create_dir_all(dir)
}

/// Writes `bytes` to `path` atomically, creating parent directories as needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    create_dirs(dir)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    // Make the rename itself durable. Directories cannot be fsynced on every platform; ignore that case.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Opens `path` with `options`, refusing when its last component is a symbolic link (`O_NOFOLLOW`):
/// nothing is then created or truncated, and the error says why (callers add the path).
pub fn open_no_follow(path: &Path, options: &mut OpenOptions) -> io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    #[cfg(not(unix))]
    if is_symlink(path) {
        return Err(link_refused());
    }
    match options.open(path) {
        Ok(f) => Ok(f),
        Err(e) if is_link_refusal(&e) || is_symlink(path) => Err(link_refused()),
        Err(e) => Err(e),
    }
}

/// Creates the directory `dir` (and its parents) for session files, refusing when `dir` itself is a
/// symbolic link: files written inside it would otherwise land wherever the link points.
pub fn create_dir_no_follow(dir: &Path) -> io::Result<()> {
    if is_symlink(dir) {
        return Err(link_refused());
    }
    create_dirs(dir)?;
    if is_symlink(dir) {
        return Err(link_refused());
    }
    Ok(())
}

fn link_refused() -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        "refused: a symbolic link (pddl-forge never writes session files through one; remove it \
         or use another directory)",
    )
}

fn is_link_refusal(e: &io::Error) -> bool {
    #[cfg(unix)]
    {
        e.raw_os_error() == Some(libc::ELOOP)
    }
    #[cfg(not(unix))]
    {
        let _ = e;
        false
    }
}

fn is_symlink(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
}

/// Writes `bytes` to `path` (created or truncated), never through a symbolic link. Errors name the
/// path.
pub fn write_no_follow(path: &Path, bytes: &[u8]) -> io::Result<()> {
    open_no_follow(
        path,
        OpenOptions::new().write(true).create(true).truncate(true),
    )
    .and_then(|mut f| f.write_all(bytes))
    .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}

/// True for the name of a temporary [`write_atomic`] makes.
pub fn is_temporary(name: &str) -> bool {
    name.len() > TEMP_PREFIX.len() + TEMP_SUFFIX.len()
        && name.starts_with(TEMP_PREFIX)
        && name.ends_with(TEMP_SUFFIX)
}

/// Removes the temporaries an interrupted [`write_atomic`] left in `dir` (not in its subdirectories;
/// a directory of that name is left alone). Only call it while no save into `dir` can be running —
/// for a session directory, while holding its lock. Returns how many were removed.
pub fn remove_temporaries(dir: &Path) -> io::Result<usize> {
    let mut removed = 0;
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir || !entry.file_name().to_str().is_some_and(is_temporary) {
            continue;
        }
        let path = entry.path();
        match fs::remove_file(&path) {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(io::Error::new(e.kind(), format!("{}: {e}", path.display()))),
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn replaces_content_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/model.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(names(p.parent().unwrap()), ["model.json"]);
    }

    #[cfg(unix)]
    #[test]
    fn an_atomic_save_replaces_a_link_and_leaves_its_target_alone() {
        let dir = tempfile::tempdir().unwrap();
        let outside = dir.path().join("outside.txt");
        fs::write(&outside, "keep me").unwrap();
        let p = dir.path().join("model.json");
        std::os::unix::fs::symlink(&outside, &p).unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(fs::read_to_string(&outside).unwrap(), "keep me");
        assert!(!fs::symlink_metadata(&p).unwrap().file_type().is_symlink());
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
    }

    #[cfg(unix)]
    #[test]
    fn a_no_follow_write_refuses_a_link_and_changes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let outside = dir.path().join("outside.txt");
        fs::write(&outside, "keep me").unwrap();
        let p = dir.path().join("domain.pddl");
        std::os::unix::fs::symlink(&outside, &p).unwrap();
        let err = write_no_follow(&p, b"(define)").unwrap_err();
        assert!(err.to_string().contains("a symbolic link"), "{err}");
        assert!(err.to_string().contains("domain.pddl"), "{err}");
        assert_eq!(fs::read_to_string(&outside).unwrap(), "keep me");
        // A dangling link is refused too (it would otherwise create the file it names).
        let dangling = dir.path().join("problem.pddl");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
        assert!(write_no_follow(&dangling, b"x").is_err());
        assert!(!dir.path().join("nowhere").exists());
        // A plain file is written and rewritten.
        let plain = dir.path().join("plain.pddl");
        write_no_follow(&plain, b"long text").unwrap();
        write_no_follow(&plain, b"short").unwrap();
        assert_eq!(fs::read_to_string(&plain).unwrap(), "short");
    }

    #[test]
    fn removes_only_the_temporaries_of_an_interrupted_save() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // What a save killed between creating and renaming its temporary leaves behind.
        let tmp = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(TEMP_SUFFIX)
            .tempfile_in(d)
            .unwrap();
        tmp.keep().unwrap();
        fs::write(d.join("model.json"), "{}").unwrap();
        fs::write(d.join(".pddl-forge-.tmp"), "not ours: no random part").unwrap();
        fs::write(d.join("notes.tmp"), "the user's").unwrap();
        fs::create_dir(d.join(".pddl-forge-dir.tmp")).unwrap();
        assert_eq!(remove_temporaries(d).unwrap(), 1);
        assert_eq!(
            names(d),
            [
                ".pddl-forge-.tmp",
                ".pddl-forge-dir.tmp",
                "model.json",
                "notes.tmp"
            ]
        );
        assert_eq!(remove_temporaries(d).unwrap(), 0);
    }
}
