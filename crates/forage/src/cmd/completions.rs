//! `forage completions SHELL`: a completion script for the shell, from the
//! same clap definition as the command line itself.

use crate::Failure;
use clap::CommandFactory;
use clap_complete::Shell;

#[derive(clap::Args)]
pub struct Args {
    /// The shell to complete for
    shell: Shell,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut crate::Cli::command(), "forage", &mut buf);
    crate::out::print(&String::from_utf8_lossy(&buf))
}
