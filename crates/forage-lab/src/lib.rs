//! forage-lab: experiments on top of forage-core.
//!
//! - [`plan`]: sweep files (`[vary]` grid, `[zip]` pairs, `[set]` fixed
//!   overrides, `seeds`), the stable run keys, derived seeds and shards;
//! - [`exec`]: running a plan in parallel with resumable, append-only
//!   results, and merging shard folders;
//! - [`results`]: `runs.csv`, `robots.csv`, `manifest.json`;
//! - [`series`]: the time series as a table;
//! - [`export`]: typed tables as CSV or Parquet (`parquet` feature);
//! - [`stats`]: mean, sd, t intervals, Welch's test, bootstrap; paired t,
//!   Wilcoxon signed-rank, Holm, censored times (sign test, Kaplan-Meier,
//!   log-rank), argmin intervals and the G(N) team-size fit;
//! - [`thesis`]: the dissertation's chapter 4 (E1-E5) as a plan, and its
//!   report; [`report`] regenerates reports from a results folder;
//! - [`compare`]: `forage compare`, strategies side by side on one
//!   scenario, paired by replicate;
//! - [`strategies`]: `forage experiment strategies`, every strategy on
//!   E1-E5 and at scale, with the interference curve G(N);
//! - [`lerman`] and [`lerman_model`]: `forage experiment lerman` and the
//!   rate equations of Lerman et al. 2006;
//! - [`plot`]: SVG and PNG charts.

pub mod compare;
pub mod exec;
pub mod export;
pub mod lerman;
pub mod lerman_model;
pub mod plan;
pub mod plot;
pub mod report;
pub mod results;
pub mod series;
pub mod stats;
pub mod strategies;
pub mod thesis;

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
