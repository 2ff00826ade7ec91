//! A results folder's CSVs converted to Parquet (`forage sweep --parquet`).

use super::results;
use super::table::{read_table, Columns};
use crate::LabError;
use std::path::Path;

/// Writes `NAME.parquet` beside each `NAME.csv` of a results folder
/// (`runs`, `robots`, `robot_states`, `series`), types inferred per column.
pub fn folder_to_parquet(dir: &Path) -> Result<Vec<std::path::PathBuf>, LabError> {
    let mut written = Vec::new();
    for name in [
        results::RUNS,
        results::ROBOTS,
        results::ROBOT_STATES,
        results::SERIES,
    ] {
        let csv = dir.join(name);
        if let Some(t) = read_table(&csv)? {
            let out = csv.with_extension("parquet");
            Columns::from_table(&t).write_parquet(&out)?;
            written.push(out);
        }
    }
    Ok(written)
}
