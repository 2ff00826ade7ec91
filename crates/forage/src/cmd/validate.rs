//! `forage validate`: parse, validate and trial-build scenario files.

use crate::table::count;
use crate::Failure;
use forage_core::scenario::Change;

#[derive(clap::Args)]
pub struct Args {
    /// Scenario files (or built-in names) to check
    #[arg(required = true)]
    scenarios: Vec<String>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let mut errors = Vec::new();
    for name in &a.scenarios {
        match super::load(name).and_then(|sc| super::build(name, sc)) {
            Ok(sim) => {
                let w = sim.world();
                // Pucks that events add later count too, shown apart.
                let later: usize = sim
                    .scenario()
                    .events
                    .iter()
                    .map(|e| match &e.change {
                        Change::AddPucks(g) => g.count(),
                        _ => 0,
                    })
                    .sum();
                let pucks = if later > 0 {
                    format!("{} + {later} added by events", count(w.pucks.len(), "puck"))
                } else {
                    count(w.pucks.len(), "puck")
                };
                outln!(
                    "{name}: ok ({}, {pucks}, {}, {})",
                    count(w.robots.len(), "robot"),
                    count(w.homes.len(), "home"),
                    count(sim.scenario().events.len(), "event")
                )?;
            }
            Err(f) => errors.push(f.message),
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Failure::input(errors.join("\n")))
    }
}
