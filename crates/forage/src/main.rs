//! `forage`: the command line (the `forage` library: `lib.rs`).

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(forage::main(std::env::args_os()))
}
