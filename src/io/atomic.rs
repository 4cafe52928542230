//! Crash-safe output: single files written under a temporary name and renamed into place, and
//! directories of outputs staged under a hidden name and committed together.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync, rename.
///
/// Readers see either the old content or the new, never a partial file. On error the
/// temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = hidden_sibling(path, "tmp")?;
    let file = File::options().write(true).create_new(true).open(&tmp)?;
    let result = fill(file, bytes).and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        // Best effort: the original error is the one worth reporting.
        let _ = fs::remove_file(&tmp);
    }
    result?;
    sync_dir(parent_dir(path))
}

/// A directory of outputs that appears all at once.
///
/// Files go into a hidden staging directory beside `final_dir` (same parent, so same file
/// system). [`commit`](Self::commit) then applies one rule:
/// - `final_dir` does not exist: the staging directory is renamed to it, so every file appears
///   at the same instant;
/// - `final_dir` exists (e.g. from an earlier run): it is never removed or replaced; the staged
///   files are moved into it one by one, each atomically replacing a file of the same name, and
///   files not written this time are kept.
///
/// Dropping without a successful commit removes the staging directory and what it still holds.
/// The staging directory is locked while this value lives; staging directories of `final_dir`
/// that nobody holds (left by a run that was killed) are removed by the next `create`.
#[derive(Debug)]
pub struct OutputDir {
    final_dir: PathBuf,
    staging: PathBuf,
    committed: bool,
    /// The lock on the staging directory (released when dropped, or when the process dies).
    _lock: File,
}

impl OutputDir {
    /// Creates the staging directory, and any missing parents of `final_dir`.
    pub fn create(final_dir: &Path) -> io::Result<Self> {
        if final_dir.metadata().is_ok_and(|m| !m.is_dir()) {
            return Err(io::Error::new(
                io::ErrorKind::NotADirectory,
                format!("{} exists and is not a directory", final_dir.display()),
            ));
        }
        let staging = hidden_sibling(final_dir, "staging")?;
        fs::create_dir_all(parent_dir(final_dir))?;
        remove_stale_staging(final_dir);
        // Made and locked under a name the cleanup does not look at, then given its own: a
        // staging directory is never seen unlocked while its run lives.
        let unlocked = hidden_sibling(final_dir, "new")?;
        fs::create_dir(&unlocked)?;
        let lock = File::open(&unlocked)?;
        lock.lock()?;
        fs::rename(&unlocked, &staging)?;
        Ok(Self {
            final_dir: final_dir.to_path_buf(),
            staging,
            committed: false,
            _lock: lock,
        })
    }

    /// Path at which to write `name` (a plain file name) inside the staging directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes (or overwrites) the staged file `name` in the staged subdirectory `dir` (both
    /// plain names), creating the subdirectory.
    pub fn write_in(&self, dir: &str, name: &str, bytes: &[u8]) -> io::Result<()> {
        plain(dir)?;
        plain(name)?;
        let sub = self.staging.join(dir);
        if !sub.is_dir() {
            fs::create_dir(&sub)?;
        }
        fill(File::create(sub.join(name))?, bytes)
    }

    /// Writes (or overwrites) the staged file `name`, which must be a plain file name.
    pub fn write(&self, name: &str, bytes: &[u8]) -> io::Result<()> {
        plain(name)?;
        fill(File::create(self.path(name))?, bytes)
    }

    /// Publishes the staged files under `final_dir` (see the type docs for the rule) and
    /// returns that path. If another process creates `final_dir` meanwhile, this may fail.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        sync_dir(&self.staging)?;
        if self.final_dir.exists() {
            merge_into(&self.staging, &self.final_dir)?;
        } else {
            fs::rename(&self.staging, &self.final_dir)?;
        }
        self.committed = true;
        sync_dir(parent_dir(&self.final_dir))?;
        Ok(self.final_dir.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: nothing useful can be done with an error during drop.
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// Removes the staging directories of `final_dir` that no live process holds (best effort).
fn remove_stale_staging(final_dir: &Path) {
    let Some(name) = final_dir.file_name() else {
        return;
    };
    let prefix = format!(".{}.staging.", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(parent_dir(final_dir)) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let stale = entry.file_name().to_string_lossy().starts_with(&prefix)
            && entry.file_type().is_ok_and(|t| t.is_dir())
            && File::open(&path).is_ok_and(|f| f.try_lock().is_ok());
        if stale {
            let _ = fs::remove_dir_all(&path);
        }
    }
}

/// Moves every entry of `from` into the existing directory `to`, each file atomically replacing
/// one of the same name, subdirectories merged the same way; then removes `from`.
fn merge_into(from: &Path, to: &Path) -> io::Result<()> {
    for entry in fs::read_dir(from)? {
        let entry = entry?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if entry.file_type()?.is_dir() && dst.is_dir() {
            merge_into(&src, &dst)?;
        } else {
            fs::rename(&src, &dst)?;
        }
    }
    sync_dir(to)?;
    fs::remove_dir(from)
}

/// Checks that `name` is a plain file name (no separator, not `.` or `..`).
fn plain(name: &str) -> io::Result<()> {
    let mut components = Path::new(name).components();
    if matches!(
        (components.next(), components.next()),
        (Some(Component::Normal(_)), None)
    ) {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{name:?} is not a plain file name"),
        ))
    }
}

/// Hidden sibling of `path` unique within this process: `.{name}.{tag}.{pid}.{counter}`.
fn hidden_sibling(path: &Path, tag: &str) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} has no file name", path.display()),
        )
    })?;
    let mut hidden = OsString::from(".");
    hidden.push(name);
    hidden.push(format!(
        ".{tag}.{}.{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    Ok(path.with_file_name(hidden))
}

/// The directory containing `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Writes all of `bytes` and flushes them to disk.
fn fill(mut file: File, bytes: &[u8]) -> io::Result<()> {
    file.write_all(bytes)?;
    file.sync_all()
}

/// Makes entries created or renamed in `dir` durable (a no-op where directories cannot be opened).
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sorted entry names of `dir`.
    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn write_atomic_round_trips_and_leaves_no_temp() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("out.csv");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second, longer");
        assert_eq!(entries(tmp.path()), ["out.csv"]);
    }

    #[test]
    fn write_atomic_failure_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("a_dir");
        fs::create_dir(&target).unwrap();
        assert!(write_atomic(&target, b"x").is_err());
        assert!(write_atomic(&tmp.path().join("missing/out"), b"x").is_err());
        assert_eq!(entries(tmp.path()), ["a_dir"]);
        assert!(entries(&target).is_empty());
    }

    #[test]
    fn concurrent_writers_use_distinct_temp_names() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("shared.txt");
        let payloads: Vec<Vec<u8>> = (0..8).map(|i| vec![b'a' + i; 10_000]).collect();
        std::thread::scope(|s| {
            for bytes in &payloads {
                let path = &path;
                s.spawn(move || {
                    for _ in 0..20 {
                        write_atomic(path, bytes).unwrap();
                    }
                });
            }
        });
        assert!(payloads.contains(&fs::read(&path).unwrap()));
        assert_eq!(entries(tmp.path()), ["shared.txt"]);
    }

    #[test]
    fn output_dir_appears_only_on_commit() {
        let tmp = tempfile::tempdir().unwrap();
        let final_dir = tmp.path().join("nested/run");
        let out = OutputDir::create(&final_dir).unwrap();
        out.write("a.txt", b"alpha").unwrap();
        fs::write(out.path("b.txt"), b"beta").unwrap();
        assert!(!final_dir.exists());
        let staged = entries(&tmp.path().join("nested"));
        assert_eq!(staged.len(), 1);
        assert!(staged[0].starts_with(".run.staging."));

        assert_eq!(out.commit().unwrap(), final_dir);
        assert_eq!(entries(&tmp.path().join("nested")), ["run"]);
        assert_eq!(entries(&final_dir), ["a.txt", "b.txt"]);
        assert_eq!(fs::read(final_dir.join("a.txt")).unwrap(), b"alpha");
        assert_eq!(fs::read(final_dir.join("b.txt")).unwrap(), b"beta");
    }

    /// Creating an output directory removes a staging directory nobody holds (a killed run's)
    /// and keeps one that a live run holds.
    #[test]
    fn stale_staging_is_removed_live_is_kept() {
        let tmp = tempfile::tempdir().unwrap();
        let final_dir = tmp.path().join("run");
        let stale = tmp.path().join(".run.staging.999999.7");
        fs::create_dir(&stale).unwrap();
        fs::write(stale.join("half.csv"), b"x").unwrap();
        let live = OutputDir::create(&final_dir).unwrap();
        assert!(!stale.exists());
        let second = OutputDir::create(&final_dir).unwrap();
        assert_eq!(entries(tmp.path()).len(), 2, "both live stagings kept");
        live.commit().unwrap();
        drop(second);
        assert_eq!(entries(tmp.path()), ["run"]);
    }

    #[test]
    fn output_dir_dropped_without_commit_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let out = OutputDir::create(&tmp.path().join("run")).unwrap();
        out.write("a.txt", b"alpha").unwrap();
        drop(out);
        assert!(entries(tmp.path()).is_empty());
    }

    #[test]
    fn commit_into_existing_dir_replaces_files_and_keeps_others() {
        let tmp = tempfile::tempdir().unwrap();
        let final_dir = tmp.path().join("run");
        fs::create_dir(&final_dir).unwrap();
        fs::write(final_dir.join("old.txt"), b"kept").unwrap();
        fs::write(final_dir.join("a.txt"), b"stale").unwrap();

        let out = OutputDir::create(&final_dir).unwrap();
        out.write("a.txt", b"fresh").unwrap();
        out.write("b.txt", b"new").unwrap();
        assert_eq!(fs::read(final_dir.join("a.txt")).unwrap(), b"stale");
        out.commit().unwrap();

        assert_eq!(entries(tmp.path()), ["run"]);
        assert_eq!(entries(&final_dir), ["a.txt", "b.txt", "old.txt"]);
        assert_eq!(fs::read(final_dir.join("a.txt")).unwrap(), b"fresh");
        assert_eq!(fs::read(final_dir.join("old.txt")).unwrap(), b"kept");
    }

    #[test]
    fn output_dir_rejects_bad_names_and_file_targets() {
        let tmp = tempfile::tempdir().unwrap();
        let out = OutputDir::create(&tmp.path().join("run")).unwrap();
        for name in ["", ".", "..", "../escape", "sub/file", "/abs"] {
            let err = out.write(name, b"x").unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput, "{name:?}");
        }
        drop(out);
        assert!(entries(tmp.path()).is_empty());

        let file = tmp.path().join("plain");
        fs::write(&file, b"x").unwrap();
        let err = OutputDir::create(&file).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::NotADirectory);
    }
}
