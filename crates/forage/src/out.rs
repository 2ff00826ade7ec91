//! Where the command line writes: the product on stdout, notes on stderr.
//!
//! Every command writes its product through [`print`] (or the `outln!`
//! macro), so a reader that closes the pipe early (`forage list | head -1`)
//! ends the command quietly with exit status 0 instead of a panic. Notes
//! (`note!`: progress lines, "wrote FILE") go to stderr and are silenced by
//! `-q`; errors and warnings are always shown. A closed stderr is ignored.
//! Output files go through [`write_file`], which follows
//! `forage_scenario::output`'s rules, and [`distinct`] refuses two outputs
//! of one command that lead to one file.

use crate::Failure;
use forage_scenario::output;
use std::io::{ErrorKind, IsTerminal, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

static QUIET: AtomicBool = AtomicBool::new(false);

/// `-q`: no notes and no progress bars on stderr.
pub fn set_quiet(q: bool) {
    QUIET.store(q, Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Whether a progress bar may be drawn: not quiet and stderr is a terminal.
pub fn progress_wanted() -> bool {
    !quiet() && std::io::stderr().is_terminal()
}

/// Writes `text` to stdout and flushes it. A closed pipe is
/// [`Failure::closed_pipe`]; a stdout closed from the start, and any other
/// write error, is a run-time failure.
pub fn print(text: &str) -> Result<(), Failure> {
    if !output::stdout_is_open() {
        return Err(Failure::runtime(output::STDOUT_CLOSED));
    }
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| {
            if e.kind() == ErrorKind::BrokenPipe {
                Failure::closed_pipe()
            } else {
                Failure::runtime(format!("cannot write to stdout: {e}"))
            }
        })
}

/// Writes a line to stderr, ignoring a closed stderr.
pub fn err_line(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// `outln!(...)`: one line of the command's product on stdout; evaluates
/// to `Result<(), Failure>` (use `?`).
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::out::print(&format!("{}\n", format_args!($($t)*)))
    };
}

/// `note!(...)`: an informational line on stderr, unless `-q`.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => {
        if !$crate::out::quiet() {
            $crate::out::err_line(&format!($($t)*));
        }
    };
}

/// `warn!(...)`: a `warning: ` line on stderr, shown even with `-q`.
#[macro_export]
macro_rules! warn {
    ($($t:tt)*) => {
        $crate::out::err_line(&format!("warning: {}", format_args!($($t)*)))
    };
}

/// Writes an output file by `forage_scenario::output`'s rules (atomic for
/// a file, in place for a device or FIFO, links followed); a failure is a
/// run-time failure naming the user's path.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    output::write(path, bytes).map_err(failed)
}

/// [`write_file`], with `-` meaning stdout (for an option that documents
/// it); a reader that closed stdout stops the command quietly, as in
/// [`print`].
pub fn write_file_or_stdout(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    output::write_or_stdout(path, bytes).map_err(failed)
}

fn failed(e: output::OutputError) -> Failure {
    if e.kind == ErrorKind::BrokenPipe && e.path == "-" {
        Failure::closed_pipe()
    } else {
        Failure::runtime(e.to_string())
    }
}

/// Refuses, before anything runs, outputs of one command that lead to one
/// file (`--record X --series X`, `./X` and `X`, a link and its target):
/// `outputs` are (option, path if given, whether `-` is stdout for it).
/// Bad input: exit 2.
pub fn distinct(outputs: &[(&str, Option<&Path>, bool)]) -> Result<(), Failure> {
    let given: Vec<output::Named<'_>> = outputs
        .iter()
        .filter_map(|&(option, path, dash_is_stdout)| {
            Some(output::Named {
                option,
                path: path?,
                dash_is_stdout,
            })
        })
        .collect();
    output::check_distinct(&given).map_err(|e| Failure::input(e.to_string()))
}
