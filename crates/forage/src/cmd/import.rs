//! `forage import FILE.ovl`: a MissionLab overlay as a forage scenario.

use crate::Failure;
use forage_scenario::overlay::{Boundaries, ImportOptions};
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
    /// The passage point (PP or SP) the robots start at
    #[arg(long, default_value = "StartPlace")]
    start: String,
    /// What BOUNDARY lines become: `walls`, or `drawn` (left out, as
    /// MissionLab's robots do not sense them)
    #[arg(long, default_value = "walls", value_parser = ["walls", "drawn"])]
    boundaries: String,
    /// The robots' radius in metres (forage's default is 0.7; MissionLab's
    /// robots have no body, and indoor overlays have doors 1.5 m wide)
    #[arg(long)]
    robot_radius: Option<f64>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let origin = a.file.display().to_string();
    let bytes = std::fs::read(&a.file)
        .map_err(|e| Failure::input(format!("{origin}: cannot read the overlay: {e}")))?;
    // MissionLab reads bytes; a byte that is not UTF-8 becomes U+FFFD,
    // which the reader skips with a warning (in a comment, silently).
    let text = String::from_utf8_lossy(&bytes);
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
    if let Some(r) = a.robot_radius {
        if !(r.is_finite() && r > 0.0) {
            return Err(Failure::input(format!(
                "--robot-radius must be a number of metres greater than 0, got {r}"
            )));
        }
    }
    let opts = ImportOptions {
        robot_radius: a.robot_radius,
        start: a.start.clone(),
        boundaries: if a.boundaries == "drawn" {
            Boundaries::Drawn
        } else {
            Boundaries::Walls
        },
        ..ImportOptions::new(name, a.robots)
    };
    let imported =
        forage_scenario::overlay::import(&text, &origin, &opts).map_err(|e| Failure::input(e.join("\n")))?;
    for w in &imported.warnings {
        warn!("{w}");
    }
    match &a.out {
        None => crate::out::print(&imported.toml),
        Some(p) => {
            crate::out::write_file(p, imported.toml.as_bytes())?;
            let skipped: usize = imported.counts.iter().sum();
            note!(
                "wrote {} ({} bytes; {} warning{} covering {skipped} construct{})",
                p.display(),
                imported.toml.len(),
                imported.warnings.len(),
                if imported.warnings.len() == 1 { "" } else { "s" },
                if skipped == 1 { "" } else { "s" }
            );
            Ok(())
        }
    }
}
