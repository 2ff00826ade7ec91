//! One module per subcommand.

pub mod bench;
pub mod fsa;
pub mod list;
pub mod run;
pub mod serve;
pub mod show;
pub mod snapshot;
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
