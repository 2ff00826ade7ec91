//! `forage import FILE.ovl`: a MissionLab overlay as a forage scenario.

use crate::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The MissionLab overlay file (.ovl)
    file: PathBuf,
    /// Write the scenario here instead of printing it
    #[arg(short, long)]
    out: Option<PathBuf>,
    /// Robots in the team (an overlay does not describe the team)
    #[arg(long, default_value_t = 3)]
    robots: usize,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let origin = a.file.display().to_string();
    let text = std::fs::read_to_string(&a.file)
        .map_err(|e| Failure::input(format!("{origin}: cannot read the overlay: {e}")))?;
    if a.robots == 0 {
        return Err(Failure::input("--robots must be at least 1"));
    }
    let name = a
        .file
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or("imported")
        .to_string();
    let opts = forage_scenario::overlay::ImportOptions {
        name,
        robots: a.robots,
    };
    let toml =
        forage_scenario::overlay::import(&text, &origin, &opts).map_err(|e| Failure::input(e.join("\n")))?;
    // What is written must be a valid scenario: check it before writing.
    forage_scenario::parse_str(&toml, &format!("{origin} (imported)")).map_err(|e| {
        Failure::input(format!(
            "{origin}: the overlay imports as an invalid scenario:\n{e}"
        ))
    })?;
    match &a.out {
        None => crate::out::print(&toml),
        Some(p) => crate::out::write_file(p, toml.as_bytes()),
    }
}
