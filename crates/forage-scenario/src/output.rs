//! Writing a command's outputs, the one way every crate does it, so that an
//! output respects what is at its path:
//!
//! - a **regular file or a new path** is replaced atomically: the bytes go
//!   to a uniquely named temporary file in the same folder (`.NAME.tmp-PID-N`,
//!   the extension kept), which is flushed to disk (fsync) and renamed over
//!   the path, so a failed or interrupted write never leaves half a file
//!   and readers see the old file or the new one; a file that is replaced
//!   keeps its permissions;
//! - a **symbolic link** is followed and its target written that way (the
//!   link stays a link; a dangling link's target is created);
//! - a **device, FIFO or socket** (`/dev/null`, a named pipe, a terminal)
//!   is written directly, as the shell's `>` would; whatever is this
//!   process's own stdout or stderr (`--series /dev/stdout > log`) is
//!   written through that handle, so a rename never unlinks the shell's
//!   file and the command's other output never overwrites it;
//! - **`-`** is stdout, for the options that document it
//!   ([`write_or_stdout`]); elsewhere `-` is a file of that name.
//!
//! The temporary file is removed on every failure path (a full disk, a
//! write or fsync error, a failed rename), and every message names the
//! path the user gave, never the temporary file. [`check_distinct`] refuses,
//! before anything runs, one command's outputs that lead to one file (the
//! same path twice, `./X` and `X`, or a link and its target).

use forage_core::text::escape;
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output that could not be written: the path as the user gave it and
/// what went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputError {
    /// The path as given (never the temporary file).
    pub path: String,
    pub message: String,
    /// The operating system's error kind (`BrokenPipe` for a closed
    /// stdout, which a command may treat as a reader that stopped early).
    pub kind: io::ErrorKind,
}

impl OutputError {
    fn new(path: &Path, message: impl Into<String>) -> OutputError {
        OutputError {
            path: path.display().to_string(),
            message: message.into(),
            kind: io::ErrorKind::Other,
        }
    }

    fn io(path: &Path, doing: &str, e: &io::Error) -> OutputError {
        OutputError {
            path: path.display().to_string(),
            message: format!("{doing}: {e}"),
            kind: e.kind(),
        }
    }
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", escape(&self.path), escape(&self.message))
    }
}

impl std::error::Error for OutputError {}

/// Where a path leads once links are followed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Dest {
    /// `-` where it means stdout, or a path to what stdout is.
    Stdout,
    /// A path to what stderr is.
    Stderr,
    /// A device, FIFO or socket: written in place.
    Stream(PathBuf),
    /// A regular file or nothing yet: replaced or created atomically.
    File(PathBuf),
}

/// Symbolic links followed at most this many deep (Linux's own limit).
const MAX_LINKS: usize = 40;

/// `path` with every link of its last component followed: the path of
/// what is there (or will be created) and whether it exists. A link whose
/// target is relative is read from the link's folder.
fn follow(path: &Path) -> Result<(PathBuf, Option<fs::Metadata>), OutputError> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target =
                    fs::read_link(&p).map_err(|e| OutputError::io(path, "cannot read the link", &e))?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Ok(m) => return Ok((p, Some(m))),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok((p, None)),
            Err(e) => return Err(OutputError::io(path, "cannot look at it", &e)),
        }
    }
    Err(OutputError::new(
        path,
        format!("more than {MAX_LINKS} symbolic links in a row (a loop?)"),
    ))
}

/// Which of this process's stdout (1) and stderr (2) `m` is, if either.
#[cfg(unix)]
fn own_stdio(m: &fs::Metadata) -> Option<u8> {
    use std::os::fd::AsFd;
    use std::os::unix::fs::MetadataExt;
    let same = |fd: std::os::fd::BorrowedFd<'_>| {
        fd.try_clone_to_owned()
            .ok()
            .and_then(|fd| File::from(fd).metadata().ok())
            .is_some_and(|s| s.dev() == m.dev() && s.ino() == m.ino())
    };
    if same(io::stdout().as_fd()) {
        Some(1)
    } else if same(io::stderr().as_fd()) {
        Some(2)
    } else {
        None
    }
}

#[cfg(not(unix))]
fn own_stdio(_: &fs::Metadata) -> Option<u8> {
    None
}

/// Where `path` leads: [`Dest::Stdout`] for `-` when `dash_is_stdout`, and
/// for whatever this process's stdout is (`/dev/stdout`, or the file the
/// shell redirected it to: written through the one handle, so the two
/// never overwrite each other), [`Dest::Stderr`] likewise, a stream for a
/// device, FIFO or socket, otherwise a file. A folder is an error.
pub fn dest(path: &Path, dash_is_stdout: bool) -> Result<Dest, OutputError> {
    if dash_is_stdout && path.as_os_str() == "-" {
        return Ok(Dest::Stdout);
    }
    if path.as_os_str().is_empty() {
        return Err(OutputError::new(path, "an empty path; give a file name"));
    }
    // The kernel follows every link (also /proc's, like /dev/stdout's
    // `pipe:[N]`, which no path names); only a regular file needs the
    // real path, for a temporary file beside it.
    let m = match fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            // A new path, or a dangling link: created where it points.
            return Ok(Dest::File(follow(path)?.0));
        }
        Err(e) => return Err(OutputError::io(path, "cannot look at it", &e)),
    };
    if m.is_dir() {
        return Err(OutputError::new(
            path,
            "is a folder; give a file name (e.g. a name inside it)",
        ));
    }
    Ok(match own_stdio(&m) {
        Some(1) => Dest::Stdout,
        Some(_) => Dest::Stderr,
        None if m.is_file() => Dest::File(follow(path)?.0),
        None => Dest::Stream(path.to_path_buf()),
    })
}

/// Writes `bytes` to `path` as the module's rules say (`-` is a file named
/// `-` here; see [`write_or_stdout`]).
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_dest(path, dest(path, false)?, bytes)
}

/// [`write`], with `-` meaning stdout: for an option that documents `-`.
pub fn write_or_stdout(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_dest(path, dest(path, true)?, bytes)
}

/// The message for output to a standard output that was closed before the
/// program started.
pub const STDOUT_CLOSED: &str =
    "cannot write to stdout: it was closed when forage started (e.g. `>&-`), so the output would be lost; redirect it to a file or /dev/null instead";

static STDOUT_CLOSED_AT_START: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Tells this module that descriptor 1 was closed when the process
/// started (`forage run >&-`). Rust's runtime opens /dev/null there before
/// `main`, so only code that runs earlier can see it: the `forage`
/// binary checks from an ELF constructor and says so here.
pub fn set_stdout_closed_at_start(closed: bool) {
    STDOUT_CLOSED_AT_START.store(closed, std::sync::atomic::Ordering::Relaxed);
}

/// Whether standard output may be written: false when it was closed at
/// the start (see [`set_stdout_closed_at_start`]), where the product would
/// vanish into the runtime's /dev/null with exit status 0. A reader that
/// goes away later shows as a broken pipe instead.
pub fn stdout_is_open() -> bool {
    !STDOUT_CLOSED_AT_START.load(std::sync::atomic::Ordering::Relaxed)
}

fn write_dest(given: &Path, dest: Dest, bytes: &[u8]) -> Result<(), OutputError> {
    match dest {
        Dest::Stdout => {
            if !stdout_is_open() {
                return Err(OutputError::new(given, STDOUT_CLOSED));
            }
            let mut out = io::stdout().lock();
            out.write_all(bytes)
                .and_then(|()| out.flush())
                .map_err(|e| OutputError::io(given, "cannot write to stdout", &e))
        }
        Dest::Stderr => {
            let mut out = io::stderr().lock();
            out.write_all(bytes)
                .and_then(|()| out.flush())
                .map_err(|e| OutputError::io(given, "cannot write to stderr", &e))
        }
        Dest::Stream(target) => write_stream(given, &target, bytes),
        Dest::File(target) => {
            let tmp = Temp::create(given, &target)?;
            tmp.fill(bytes)?;
            tmp.commit()
        }
    }
}

/// Writes through a path rather than bytes, for a library that insists on
/// writing a file itself (the plotting library's PNG encoder): `produce`
/// is given a temporary file's path (in the output's folder, with the
/// output's extension) to write, then it is put in place as [`write`]
/// would. `produce`'s error is reported against `path`.
pub fn write_with(path: &Path, produce: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), OutputError> {
    match dest(path, false)? {
        Dest::File(target) => {
            let tmp = Temp::create(path, &target)?;
            produce(&tmp.path).map_err(|m| OutputError::new(path, m))?;
            tmp.sync()?;
            tmp.commit()
        }
        Dest::Stream(target) => {
            // A device's folder is no place for a temporary file: make it
            // in the system's temporary folder, then copy it in.
            let name = target.file_name().unwrap_or("out".as_ref());
            let tmp = Temp::create(path, &std::env::temp_dir().join(name))?;
            produce(&tmp.path).map_err(|m| OutputError::new(path, m))?;
            let bytes =
                fs::read(&tmp.path).map_err(|e| OutputError::io(path, "cannot read what was written", &e))?;
            drop(tmp);
            write_stream(path, &target, &bytes)
        }
        Dest::Stdout | Dest::Stderr => Err(OutputError::new(
            path,
            "is this command's stdout or stderr, where this output cannot go; give a file",
        )),
    }
}

fn write_stream(given: &Path, target: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut f = OpenOptions::new()
        .write(true)
        .open(target)
        .map_err(|e| OutputError::io(given, "cannot open it for writing", &e))?;
    f.write_all(bytes)
        .and_then(|()| f.flush())
        .map_err(|e| OutputError::io(given, "cannot write", &e))
}

/// Counts temporary files made by this process: with the pid, a name no
/// other writer (thread or process) uses at the same time.
static TEMPS: AtomicU64 = AtomicU64::new(0);

/// A temporary file beside the output; removed when dropped unless
/// committed.
struct Temp<'a> {
    given: &'a Path,
    target: PathBuf,
    path: PathBuf,
    file: Option<File>,
    committed: bool,
}

impl<'a> Temp<'a> {
    fn create(given: &'a Path, target: &Path) -> Result<Temp<'a>, OutputError> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| OutputError::new(given, "not a file name"))?
            .to_string_lossy()
            .into_owned();
        let (stem, ext) = match name.rsplit_once('.') {
            Some((s, e)) if !s.is_empty() => (s.to_string(), format!(".{e}")),
            _ => (name.clone(), String::new()),
        };
        let pid = std::process::id();
        // A file left by a crashed writer with this pid could hold a name:
        // create_new never opens it, and the next number is tried.
        for _ in 0..100 {
            let n = TEMPS.fetch_add(1, Ordering::Relaxed);
            let path = dir.join(format!(".{stem}.tmp-{pid}-{n}{ext}"));
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(file) => {
                    let tmp = Temp {
                        given,
                        target: target.to_path_buf(),
                        path,
                        file: Some(file),
                        committed: false,
                    };
                    // A replaced file keeps its permissions.
                    if let Ok(m) = fs::metadata(target) {
                        let _ = fs::set_permissions(&tmp.path, m.permissions());
                    }
                    return Ok(tmp);
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(OutputError::io(given, "cannot write", &e)),
            }
        }
        Err(OutputError::new(
            given,
            format!("cannot write: no free temporary name in {}", dir.display()),
        ))
    }

    fn fill(&self, bytes: &[u8]) -> Result<(), OutputError> {
        let mut f = self.file.as_ref().expect("open until committed");
        f.write_all(bytes)
            .and_then(|()| f.sync_all())
            .map_err(|e| OutputError::io(self.given, "cannot write", &e))
    }

    /// Flushes what another writer put in the file to disk.
    fn sync(&self) -> Result<(), OutputError> {
        File::open(&self.path)
            .and_then(|f| f.sync_all())
            .map_err(|e| OutputError::io(self.given, "cannot write", &e))
    }

    fn commit(mut self) -> Result<(), OutputError> {
        self.file = None;
        fs::rename(&self.path, &self.target).map_err(|e| OutputError::io(self.given, "cannot write", &e))?;
        self.committed = true;
        // The rename itself reaches the disk when the folder is flushed;
        // some file systems cannot flush a folder, and the file is in
        // place either way.
        if let Some(dir) = self.target.parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(())
    }
}

impl Drop for Temp<'_> {
    fn drop(&mut self) {
        if !self.committed {
            self.file = None;
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// What makes two outputs one: the same file on disk, or, for a path not
/// there yet, the same folder and name.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Identity {
    Stdout,
    #[cfg(unix)]
    Inode(u64, u64),
    Path(PathBuf),
}

fn identity(path: &Path, dash_is_stdout: bool) -> Result<Identity, OutputError> {
    if dash_is_stdout && path.as_os_str() == "-" {
        return Ok(Identity::Stdout);
    }
    if let Ok(m) = fs::metadata(path) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            return Ok(Identity::Inode(m.dev(), m.ino()));
        }
        #[cfg(not(unix))]
        if let Ok(p) = fs::canonicalize(path) {
            let _ = m;
            return Ok(Identity::Path(p));
        }
    }
    // Not there yet: its folder made absolute (links followed where it
    // exists), plus the name.
    let (target, _) = follow(path)?;
    let name = target.file_name().map(PathBuf::from).unwrap_or_default();
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let dir = fs::canonicalize(&dir).unwrap_or_else(|_| absolute(&dir));
    Ok(Identity::Path(dir.join(name)))
}

/// `p` made absolute without touching the disk, `.` and `..` folded.
fn absolute(p: &Path) -> PathBuf {
    let base = if p.is_absolute() {
        PathBuf::new()
    } else {
        std::env::current_dir().unwrap_or_default()
    };
    let mut out = base;
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// One output of a command, for [`check_distinct`]: what names it (e.g.
/// `--record`), its path, and whether `-` means stdout for it.
#[derive(Clone, Copy, Debug)]
pub struct Named<'a> {
    pub option: &'a str,
    pub path: &'a Path,
    pub dash_is_stdout: bool,
}

/// Refuses outputs of one command that lead to one file, before anything
/// runs (two `-` that mean stdout are one output too). The message names
/// both options and both paths.
pub fn check_distinct(outputs: &[Named<'_>]) -> Result<(), OutputError> {
    let mut seen: Vec<(Named<'_>, Identity)> = Vec::new();
    for &out in outputs {
        let id = identity(out.path, out.dash_is_stdout)?;
        if let Some((first, _)) = seen.iter().find(|(_, i)| *i == id) {
            if id == Identity::Stdout {
                return Err(OutputError::new(
                    out.path,
                    format!(
                        "{} and {} both write to stdout; give one of them a file",
                        first.option, out.option
                    ),
                ));
            }
            let how = if first.path.as_os_str() == out.path.as_os_str() {
                format!("{} and {} both name it", first.option, out.option)
            } else {
                format!(
                    "{} ({}) and {} lead to one file",
                    first.option,
                    first.path.display(),
                    out.option
                )
            };
            return Err(OutputError::new(
                out.path,
                format!("{how}, so one output would replace the other; give each output its own file"),
            ));
        }
        seen.push((out, id));
    }
    Ok(())
}
