//! One module per subcommand.

pub mod bench;
pub mod compare;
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

/// Builds the simulation; a world that cannot be built is bad input too.
pub fn build(origin: &str, sc: Scenario) -> Result<Simulation, Failure> {
    Simulation::new(sc).map_err(|e| Failure::input(format!("{origin}: {e}")))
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
