//! `forage report DIR`: regenerate report.md and the plots from a results folder.

use crate::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A results folder (from `sweep`, `experiment` or `merge`)
    dir: PathBuf,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let findings = forage_lab::report::regenerate(&a.dir).map_err(|e| Failure {
        message: e.to_string(),
        code: 1,
    })?;
    super::experiment::print_findings(&findings)?;
    note!("{}", a.dir.join("report.md").display());
    Ok(())
}
