//! forage-lab: experiments on top of forage-core, in three rooms whose
//! arrows point down only (studies -> analysis -> engine):
//!
//! - [`engine`]: plans (configurations x replicates, stable keys, derived
//!   seeds, shards), running them in parallel with resumable, append-only
//!   results, merging shard folders, the results folder's files
//!   (`runs.csv`, `robots.csv`, `robot_states.csv`, `series.csv`,
//!   `manifest.json`) and typed tables as CSV or Parquet. It knows no study
//!   by name;
//! - [`analysis`]: the statistics, the paired-comparison policy, report
//!   formatting and plots;
//! - [`studies`]: one module per study behind the [`studies::Study`]
//!   trait -- sweep files, `forage compare`, `forage experiment
//!   strategies`, `lerman` and `thesis` -- and the registry that maps a
//!   results folder's `kind` to its study.

pub mod analysis;
pub mod engine;
pub mod studies;

use std::fmt;
use std::path::Path;

/// A failure with a message for the user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabError(pub String);

impl LabError {
    pub fn new(m: impl Into<String>) -> LabError {
        LabError(m.into())
    }
    pub fn io(path: &Path, e: std::io::Error) -> LabError {
        LabError(format!("{}: {e}", path.display()))
    }
}

impl fmt::Display for LabError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Messages quote sweep files and paths; lines are the messages' own.
        f.write_str(&forage_core::text::escape_but(&self.0, Some('\n')))
    }
}

impl std::error::Error for LabError {}

impl From<forage_scenario::output::OutputError> for LabError {
    fn from(e: forage_scenario::output::OutputError) -> LabError {
        LabError(format!("{}: {}", e.path, e.message))
    }
}

impl From<forage_scenario::Diagnostics> for LabError {
    fn from(d: forage_scenario::Diagnostics) -> LabError {
        LabError(d.to_string())
    }
}
