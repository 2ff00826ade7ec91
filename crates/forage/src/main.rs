//! `forage`: the command line (the `forage` library: `lib.rs`).

fn main() -> std::process::ExitCode {
    forage_scenario::output::set_stdout_closed_at_start(stdout_closed_at_start::get());
    std::process::ExitCode::from(forage::main(std::env::args_os()))
}

/// Whether descriptor 1 was closed when the process started
/// (`forage run >&-`). Rust's runtime opens /dev/null on a closed standard
/// descriptor before `main`, after which the two cannot be told apart; an
/// ELF constructor runs before the runtime and looks first. Elsewhere than
/// Linux the answer is "no" and such output is lost as before.
mod stdout_closed_at_start {
    use std::sync::atomic::{AtomicBool, Ordering};

    static CLOSED: AtomicBool = AtomicBool::new(false);

    pub fn get() -> bool {
        CLOSED.load(Ordering::Relaxed)
    }

    #[cfg(target_os = "linux")]
    extern "C" fn look() {
        // SAFETY: fcntl(F_GETFD) only asks about the descriptor.
        let closed = unsafe { libc::fcntl(1, libc::F_GETFD) } == -1;
        CLOSED.store(closed, Ordering::Relaxed);
    }

    #[cfg(target_os = "linux")]
    #[used]
    #[link_section = ".init_array"]
    static LOOK: extern "C" fn() = look;
}
