//! One writer per results folder: a sweep, experiment, compare, merge or
//! report holds the folder's lock file for as long as it writes there, so
//! a second one started on the same folder is refused at once instead of
//! interleaving rows with the first (a fresh sweep and a `--resume` into
//! one folder once left 111-117 of 120 runs).
//!
//! The lock is the operating system's advisory lock on `.forage.lock`
//! (released by the kernel however the holder ends, `kill -9` included);
//! the file's text names the holder (its pid and command line) for the
//! message. A lock file whose lock is free but whose text names a process
//! was left by one that ended without cleaning up (killed): it is taken
//! over, and the caller is told so ([`FolderLock::took_over`]).

use crate::LabError;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The lock file's name in a results folder.
pub const LOCK: &str = ".forage.lock";

/// A held lock on a results folder; released (and its file removed) when
/// dropped, and the folder too when this lock made it and nothing was
/// written there (a command refused later leaves no empty folder behind).
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
    dir: PathBuf,
    made_dir: bool,
    stale: Option<String>,
}

impl FolderLock {
    /// Takes the lock of `dir` (creating the folder) for this process, or
    /// refuses with the folder and the holder's pid and command when
    /// another process holds it.
    pub fn take(dir: &Path) -> Result<FolderLock, LabError> {
        FolderLock::take_saying(dir, "wait for it to end, or choose another --out")
    }

    /// Takes the lock of a folder a command reads (`forage merge`'s
    /// shards), so it is not read while a sweep still writes it. `None`
    /// for a folder that does not exist (the read reports that) or that
    /// this process cannot write (no forage can then be writing it through
    /// this lock either: a colleague's read-only results).
    pub fn take_input(dir: &Path) -> Result<Option<FolderLock>, LabError> {
        if !dir.is_dir() {
            return Ok(None);
        }
        let probe = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(dir.join(LOCK));
        match probe {
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::ReadOnlyFilesystem
                ) =>
            {
                Ok(None)
            }
            _ => FolderLock::take_saying(dir, "merge it once that has finished").map(Some),
        }
    }

    fn take_saying(dir: &Path, advice: &str) -> Result<FolderLock, LabError> {
        let made_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| LabError::io(dir, e))?;
        let path = dir.join(LOCK);
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| LabError::io(&path, e))?;
            match fs4::FileExt::try_lock(&file) {
                Ok(()) => {}
                Err(fs4::TryLockError::WouldBlock) => {
                    let holder = holder(&mut file);
                    return Err(LabError::new(format!(
                        "{} is being written by another forage process ({}); {advice} (the lock is {})",
                        dir.display(),
                        holder.as_deref().unwrap_or("one that is just starting"),
                        path.display()
                    )));
                }
                Err(fs4::TryLockError::Error(e)) => return Err(LabError::io(&path, e)),
            }
            // A holder that ended between our open and our lock removed the
            // file we opened: our lock is on a file nobody else will open.
            if !same_file(&file, &path) {
                continue;
            }
            let stale = holder(&mut file);
            let me = format!(
                "pid {}: {}\n",
                std::process::id(),
                std::env::args().collect::<Vec<_>>().join(" ")
            );
            file.set_len(0)
                .and_then(|()| file.seek(SeekFrom::Start(0)))
                .and_then(|_| file.write_all(me.as_bytes()))
                .and_then(|()| file.flush())
                .map_err(|e| LabError::io(&path, e))?;
            return Ok(FolderLock {
                file,
                path,
                dir: dir.to_path_buf(),
                made_dir,
                stale,
            });
        }
    }

    /// The holder named by a lock file left behind by a process that
    /// ended without releasing it (killed), which this lock took over.
    pub fn took_over(&self) -> Option<&str> {
        self.stale.as_deref()
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still locked, so no other process can lock the
        // file and then see it vanish; the lock goes with the handle.
        let _ = std::fs::remove_file(&self.path);
        let _ = fs4::FileExt::unlock(&self.file);
        if self.made_dir {
            // Only if empty: removing a folder with files in it fails.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// The holder a lock file names ("pid N: command"), if it names one.
fn holder(file: &mut File) -> Option<String> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    Read::by_ref(file).take(4096).read_to_string(&mut text).ok()?;
    let line = text.lines().next()?.trim();
    (!line.is_empty()).then(|| forage_core::text::escape(line).into_owned())
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_is_refused_with_the_folder_and_the_holders_pid() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("results");
        let first = FolderLock::take(&dir).unwrap();
        assert_eq!(first.took_over(), None);
        let text = std::fs::read_to_string(dir.join(LOCK)).unwrap();
        assert!(
            text.starts_with(&format!("pid {}: ", std::process::id())),
            "{text}"
        );
        // The lock is per open file, so a second taker in this process is
        // refused exactly as another process would be.
        let e = FolderLock::take(&dir).unwrap_err().to_string();
        assert!(e.contains(&dir.display().to_string()), "{e}");
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        assert!(e.contains("another forage process"), "{e}");
        drop(first);
        assert!(!dir.join(LOCK).exists(), "the lock file goes with the lock");
        assert!(!dir.exists(), "the folder it made, still empty, goes too");
        // Free again: taken without a note.
        let again = FolderLock::take(&dir).unwrap();
        assert_eq!(again.took_over(), None);
        std::fs::write(dir.join("runs.csv"), "key\n").unwrap();
        drop(again);
        assert!(dir.join("runs.csv").exists(), "a folder with results stays");
    }

    #[test]
    fn a_folder_being_written_is_not_read_by_a_merge() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("shard");
        assert!(
            FolderLock::take_input(&dir).unwrap().is_none(),
            "no folder, nothing to lock"
        );
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("runs.csv"), "key\n").unwrap();
        let writer = FolderLock::take(&dir).unwrap();
        let e = FolderLock::take_input(&dir).unwrap_err().to_string();
        assert!(
            e.contains(&dir.display().to_string())
                && e.contains(&format!("pid {}", std::process::id()))
                && e.contains("merge it once that has finished"),
            "{e}"
        );
        drop(writer);
        let reader = FolderLock::take_input(&dir).unwrap().expect("a folder to lock");
        // While a merge reads it, a sweep cannot write it.
        assert!(FolderLock::take(&dir).is_err());
        drop(reader);
        assert!(dir.join("runs.csv").exists() && !dir.join(LOCK).exists());
    }

    #[test]
    fn a_lock_left_by_a_killed_process_is_taken_over_and_reported() {
        let tmp = tempfile::tempdir().unwrap();
        // A lock file whose lock no process holds, naming its old holder.
        std::fs::write(tmp.path().join(LOCK), "pid 4194305: forage sweep old.toml\n").unwrap();
        let lock = FolderLock::take(tmp.path()).unwrap();
        assert_eq!(lock.took_over(), Some("pid 4194305: forage sweep old.toml"));
        let text = std::fs::read_to_string(tmp.path().join(LOCK)).unwrap();
        assert!(
            text.starts_with(&format!("pid {}: ", std::process::id())),
            "{text}"
        );
        assert_eq!(
            text.lines().count(),
            1,
            "the old holder's text is replaced: {text}"
        );
        drop(lock);
        assert!(tmp.path().exists(), "a folder it did not make stays");
    }
}
