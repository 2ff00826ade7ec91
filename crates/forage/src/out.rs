//! Where the command line writes: the product on stdout, notes on stderr.
//!
//! Every command writes its product through [`print`] (or the `outln!`
//! macro), so a reader that closes the pipe early (`forage list | head -1`)
//! ends the command quietly with exit status 0 instead of a panic. Notes
//! (`note!`: progress lines, "wrote FILE") go to stderr and are silenced by
//! `-q`; errors and warnings are always shown. A closed stderr is ignored.

use crate::Failure;
use std::io::{ErrorKind, IsTerminal, Write};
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
/// [`Failure::closed_pipe`]; any other write error is a run-time failure.
pub fn print(text: &str) -> Result<(), Failure> {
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
