//! `forage validate`: parse, validate and trial-build scenario files.

use crate::Failure;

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
                println!(
                    "{name}: ok ({} robots, {} pucks, {} homes, {} events)",
                    w.robots.len(),
                    w.pucks.len(),
                    w.homes.len(),
                    sim.scenario().events.len()
                );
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
