//! `forage merge DIR... --out OUT`: combine shard folders.

use crate::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Shard folders written by `forage sweep --shard K/N` (or `experiment --shard`)
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the merged results
    #[arg(long)]
    out: PathBuf,
    /// Also write the merged tables as .parquet beside the CSVs
    #[arg(long)]
    parquet: bool,
}

pub fn run(a: Args) -> Result<(), Failure> {
    super::sweep::check_parquet(a.parquet, "--parquet")?;
    super::sweep::check_folder(&a.out)?;
    let failed = |e: forage_lab::LabError| Failure {
        message: e.to_string(),
        code: 1,
    };
    let _lock = super::sweep::lock_folder(&a.out)?;
    // The shards too: none may be read while a sweep still writes it.
    let mut _inputs = Vec::new();
    for d in &a.dirs {
        if std::fs::canonicalize(d).ok() == std::fs::canonicalize(&a.out).ok() {
            continue;
        }
        _inputs.push(forage_lab::engine::lock::FolderLock::take_input(d).map_err(failed)?);
    }
    let m = forage_lab::engine::exec::merge(&a.dirs, &a.out).map_err(failed)?;
    let study = forage_lab::studies::registry::find(&m.kind).map_err(failed)?;
    if study.report_on_run {
        study.report(&a.out).map_err(failed)?;
    }
    super::sweep::write_parquet(a.parquet, &a.out)?;
    note!(
        "{}: {} runs from {} folder(s)",
        a.out.display(),
        m.runs_done,
        a.dirs.len()
    );
    Ok(())
}
