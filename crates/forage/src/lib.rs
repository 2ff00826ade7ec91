//! `forage`: run, check and inspect multi-robot foraging missions.
//!
//! The command line is this library, so that one program serves the
//! `forage` binary (`main.rs`) and the Python wheel's `forage` command,
//! which calls [`main`] inside the interpreter (crates/forage-py).

#[macro_use]
mod out;
mod cmd;
mod table;

use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::sync::OnceLock;

/// The exit statuses, shown under `forage --help` and in the README.
const EXIT_CODES: &str = "\
Exit status:
  0  success (also when the reader of stdout closes it early, e.g. `| head`)
  1  run-time failure: a file or stdout cannot be written (also a stdout
     closed from the start, e.g. `>&-`), a run or a results folder fails
  2  bad input: a bad argument, scenario, sweep or replay file (the message
     names the file, line, column and field)";

#[derive(Parser)]
#[command(
    name = "forage",
    version,
    about = "Simulate dynamic task allocation in multi-robot multi-foraging",
    long_about = None,
    after_help = EXIT_CODES
)]
pub struct Cli {
    /// No notes or progress bars on stderr (errors and warnings still show)
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
    /// Lift the default size limits on scenarios (world size, robots, pucks,
    /// steps, memory) for a machine that can take more; the hard limits stay
    /// (docs/scenario-format.md, "Size limits")
    #[arg(long, global = true)]
    allow_large: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Run a mission and print per-robot foraging times and a mission summary
    Run(cmd::run::Args),
    /// Check scenario files and report every error found
    Validate(cmd::validate::Args),
    /// List the built-in scenarios
    List,
    /// Print a built-in scenario as TOML, to copy and edit
    Show(cmd::show::Args),
    /// Turn a MissionLab overlay file (.ovl) into a scenario
    Import(cmd::import::Args),
    /// Print the FSA of each robot group as Graphviz DOT
    Fsa(cmd::fsa::Args),
    /// Check a replay file (--record) and turn it into an HTML page (--html)
    View(cmd::view::Args),
    /// Serve the viewer on 127.0.0.1 and run the mission live, changeable while it runs
    Serve(cmd::serve::Args),
    /// Simulate the robots' bodies on ROS 2 topics over Zenoh, for `forage drive`
    Fleet(cmd::fleet::Args),
    /// Draw the world at a time as SVG or PNG, or an animated GIF
    Snapshot(cmd::snapshot::Args),
    /// Time the step on the scale scenarios: robot-steps/s, ns per robot-step, peak memory
    Bench(cmd::bench::Args),
    /// Run a parameter sweep (SWEEP.toml): parallel, resumable, shardable
    Sweep(cmd::sweep::Args),
    /// Combine the result folders of sweep shards
    Merge(cmd::merge::Args),
    /// Compare allocation strategies on one scenario: paired runs, a ranking with CIs, significant differences
    Compare(cmd::compare::Args),
    /// Run the dissertation's experiments (E1-E5) with statistics and plots
    Experiment(cmd::experiment::Args),
    /// Regenerate report.md and the plots of a results folder
    Report(cmd::report::Args),
    /// Print the JSON Schema of the scenario file, the sweep file or the report
    Schema(cmd::schema::Args),
    /// Print a shell completion script: bash, zsh, fish, elvish or powershell
    Completions(cmd::completions::Args),
}

/// A failure the user should see: the message, and the exit code
/// (see [`EXIT_CODES`]).
pub struct Failure {
    pub message: String,
    pub code: u8,
}

impl Failure {
    /// Bad input (an argument, or a scenario that does not parse, validate
    /// or build): exit 2.
    pub fn input(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            code: 2,
        }
    }

    /// Something failed while running (writing a file, a run, a results
    /// folder): exit 1.
    pub fn runtime(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            code: 1,
        }
    }

    /// The reader of stdout went away: stop quietly, exit 0.
    pub fn closed_pipe() -> Failure {
        Failure {
            message: String::new(),
            code: 0,
        }
    }
}

/// How to start this program again (`forage bench` runs each case in a
/// fresh process of its own): the binary itself unless an embedder said
/// otherwise with [`main_as`].
static MYSELF: OnceLock<Vec<OsString>> = OnceLock::new();

/// The command that starts this program: `[current_exe]`, or what
/// [`main_as`] was given (the Python wheel: `[python, -m, forage]`).
pub(crate) fn myself() -> Result<Vec<OsString>, Failure> {
    if let Some(m) = MYSELF.get() {
        return Ok(m.clone());
    }
    std::env::current_exe()
        .map(|p| vec![p.into_os_string()])
        .map_err(|e| Failure::runtime(format!("cannot find myself: {e}")))
}

/// [`main`] for a program that embeds the command line: `myself` is the
/// command that starts it again (e.g. `[python, -m, forage]`).
pub fn main_as<I, T>(myself: Vec<OsString>, args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let _ = MYSELF.set(myself);
    main(args)
}

/// Runs one command line (`args[0]` is the program's name) and returns its
/// exit status (see [`EXIT_CODES`]). Never exits the process: `--help`,
/// `--version` and argument errors print what clap prints and return its
/// status.
pub fn main<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version on stdout, errors on stderr, as clap's exit does.
            let _ = e.print();
            return e.exit_code().clamp(0, 255) as u8;
        }
    };
    forage_scenario::limits::set_allow_large(cli.allow_large);
    out::set_quiet(cli.quiet);
    forage_lab::engine::exec::set_analysis_progress(!cli.quiet);
    let result = match cli.command {
        Command::Run(a) => cmd::run::run(a),
        Command::Validate(a) => cmd::validate::run(a),
        Command::List => cmd::list::run(),
        Command::Show(a) => cmd::show::run(a),
        Command::Import(a) => cmd::import::run(a),
        Command::Fsa(a) => cmd::fsa::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Serve(a) => cmd::serve::run(a),
        Command::Fleet(a) => cmd::fleet::run(a),
        Command::Snapshot(a) => cmd::snapshot::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Merge(a) => cmd::merge::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Schema(a) => cmd::schema::run(a),
        Command::Completions(a) => cmd::completions::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(f) => {
            // Each source escapes the file text it quotes; this catches any
            // control character that slipped through (never the line breaks
            // between messages).
            let msg = forage_core::text::escape_but(f.message.trim_end(), Some('\n'));
            for line in msg.lines() {
                out::err_line(&format!("error: {line}"));
            }
            f.code
        }
    }
}
