//! `forage report DIR`: regenerate report.md and the plots from a results
//! folder, by the study its manifest names, and print what the study's
//! command prints (a ranking, the verdicts).

use crate::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A results folder (from `sweep`, `compare`, `experiment` or `merge`)
    dir: PathBuf,
}

pub fn run(a: Args) -> Result<(), Failure> {
    // Not while another forage writes the folder (a missing folder is the
    // report's own error, not made here).
    let _lock = if a.dir.is_dir() {
        Some(super::sweep::lock_folder(&a.dir)?)
    } else {
        None
    };
    let r = forage_lab::studies::regenerate(&a.dir).map_err(|e| Failure {
        message: e.to_string(),
        code: 1,
    })?;
    crate::out::print(&r.terminal)?;
    note!("{}", a.dir.join("report.md").display());
    Ok(())
}
