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
    super::sweep::check_parquet(a.parquet)?;
    super::sweep::check_folder(&a.out)?;
    let m = forage_lab::exec::merge(&a.dirs, &a.out).map_err(|e| Failure {
        message: e.to_string(),
        code: 1,
    })?;
    if m.kind != forage_lab::plan::Kind::Sweep {
        forage_lab::report::regenerate(&a.out).map_err(|e| Failure {
            message: e.to_string(),
            code: 1,
        })?;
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
