//! One writer per output directory: an advisory lock (the operating system's `flock`, through
//! `std::fs::File::try_lock`) held on DIR/.magswim.lock for the lifetime of a run, and released
//! by the system if the process dies. The file names its holder.
use crate::error::InputError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;

/// The lock file inside a locked directory.
pub const LOCK_FILE: &str = ".magswim.lock";

/// A held lock on an output directory; released when dropped.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

impl DirLock {
    /// Creates `dir` if needed and locks it for this process. While another process holds it,
    /// the request is refused as bad input naming `field` and the holder (exit code 2).
    pub fn acquire(dir: &Path, field: &str) -> Result<DirLock, InputError> {
        let cannot = |e: std::io::Error| {
            InputError::invalid(field, format!("cannot write {}: {e}", dir.display()))
        };
        std::fs::create_dir_all(dir).map_err(cannot)?;
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(dir.join(LOCK_FILE))
            .map_err(cannot)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                return Err(InputError::invalid(
                    field,
                    format!(
                        "{} is in use by another run ({}); wait for it or choose another directory",
                        dir.display(),
                        holder.trim()
                    ),
                ));
            }
            Err(TryLockError::Error(e)) => return Err(cannot(e)),
        }
        let since = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let command: Vec<String> = std::env::args().collect();
        let holder = format!(
            "pid {}, since unix time {since}: {}",
            std::process::id(),
            command.join(" ")
        );
        file.set_len(0).map_err(cannot)?;
        file.rewind().map_err(cannot)?;
        file.write_all(holder.as_bytes()).map_err(cannot)?;
        Ok(DirLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second lock on a held directory is refused and names the holder; once the first is
    /// dropped the directory can be locked again.
    #[test]
    fn one_holder_at_a_time() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let first = DirLock::acquire(&dir, "--out").unwrap();
        let e = DirLock::acquire(&dir, "--out").unwrap_err().to_string();
        assert!(
            e.starts_with("--out") && e.contains(&format!("pid {}", std::process::id())),
            "{e}"
        );
        drop(first);
        DirLock::acquire(&dir, "--out").unwrap();
    }
}
