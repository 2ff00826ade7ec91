//! One module per subcommand.

pub mod bench;
pub mod experiment;
pub mod fsa;
pub mod list;
pub mod merge;
pub mod report;
pub mod run;
pub mod serve;
pub mod show;
pub mod snapshot;
pub mod sweep;
pub mod validate;
pub mod view;

use crate::Failure;
use forage_core::{Scenario, Simulation};

/// Loads a scenario by path or built-in name; returns it with the name to
/// show in messages.
pub fn load(name_or_path: &str) -> Result<Scenario, Failure> {
    forage_scenario::load(name_or_path)
        .map(|(sc, _)| sc)
        .map_err(|d| Failure::input(d.to_string()))
}

/// Builds the simulation; a world that cannot be built is bad input too,
/// reported at the section of the file responsible (FILE:LINE:COLUMN).
pub fn build(origin: &str, sc: Scenario) -> Result<Simulation, Failure> {
    Simulation::new(sc).map_err(|e| {
        let text = forage_scenario::source_text(origin).unwrap_or_default();
        // Named as `load` names it: the path, or NAME.toml for a built-in.
        let file = match forage_scenario::builtin(origin) {
            Some(b) if !std::path::Path::new(origin).exists() => format!("{}.toml", b.name),
            _ => origin.to_string(),
        };
        Failure::input(forage_scenario::build_diagnostic(&text, &file, &e).to_string())
    })
}

/// Applies `--threads` (default: every core).
pub fn set_threads(sim: &mut Simulation, threads: Option<usize>) -> Result<(), Failure> {
    let n = match threads {
        Some(0) => return Err(Failure::input("--threads must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    sim.set_threads(n).map_err(|e| Failure { message: e, code: 1 })
}
