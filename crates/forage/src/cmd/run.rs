//! `forage run`: one mission, printed as a table or as JSON.

use crate::{table, Failure};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in (see `forage list`)
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Override the scenario's seed
    #[arg(long)]
    seed: Option<u64>,
    /// Print the full report as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let mut sc = super::load(&a.scenario)?;
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    let mut sim = super::build(&a.scenario, sc)?;
    let report = sim.run();
    let text = if a.json {
        let mut s = serde_json::to_string_pretty(&report).map_err(|e| Failure {
            message: format!("cannot encode the report: {e}"),
            code: 1,
        })?;
        s.push('\n');
        s
    } else {
        table::report(sim.scenario(), &report)
    };
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let mut out = std::io::stdout().lock();
    // A closed pipe (e.g. `| head`) is not an error worth a message.
    let _ = out.write_all(text.as_bytes());
    Ok(())
}
