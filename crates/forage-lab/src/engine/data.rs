//! The runs and robots of one results folder, read back and indexed for
//! a report.

use super::results;
use super::table::{read_columns, read_table, Table};
use crate::analysis::stats::Obs;
use crate::LabError;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// Runs and robots of one results folder.
pub struct Data {
    pub runs: Table,
    /// key -> per-robot foraging times by robot id.
    pub robot_times: BTreeMap<String, Vec<(u64, f64)>>,
    /// Row indices of `runs` by the values of a set of columns, one index
    /// per set of filter columns, each built by the first select that
    /// needs it: a report selects hundreds of cells from some 10^5 rows,
    /// and a scan per select took seconds.
    index: Mutex<BTreeMap<Vec<usize>, Arc<RowIndex>>>,
}

/// Values of some columns (in the filter's order) -> the rows holding
/// them, in file order.
type RowIndex = BTreeMap<Vec<String>, Vec<usize>>;

impl Data {
    pub fn read(dir: &Path) -> Result<Data, LabError> {
        // robots.csv is the largest file; only three of its columns are read.
        let (runs, robots) = rayon::join(
            || read_table(&dir.join(results::RUNS)),
            || read_columns(&dir.join(results::ROBOTS), &["key", "robot", "foraging_time_s"]),
        );
        let runs = runs?.ok_or_else(|| LabError::new(format!("{}: no runs.csv", dir.display())))?;
        Ok(Data::new(runs, robots?.unwrap_or_default()))
    }

    fn new(runs: Table, robots: Table) -> Data {
        let mut robot_times: BTreeMap<String, Vec<(u64, f64)>> = BTreeMap::new();
        if let (Some(k), Some(id), Some(t)) = (
            robots.col("key"),
            robots.col("robot"),
            robots.col("foraging_time_s"),
        ) {
            // A run's robots are consecutive rows: one map look-up per run.
            let mut rows = robots.rows.iter().peekable();
            while let Some(first) = rows.next() {
                let key = &first[k];
                let mut times = Vec::new();
                let mut push = |r: &Vec<String>| {
                    if let (Ok(i), Ok(x)) = (r[id].parse(), r[t].parse()) {
                        times.push((i, x));
                    }
                };
                push(first);
                while let Some(r) = rows.next_if(|r| r[k] == *key) {
                    push(r);
                }
                if !times.is_empty() {
                    robot_times.entry(key.clone()).or_default().extend(times);
                }
            }
        }
        Data {
            runs,
            robot_times,
            index: Mutex::new(BTreeMap::new()),
        }
    }

    /// Rows whose columns equal the given values (and whose replicate is
    /// at most `max_rep`, if given).
    pub fn select(&self, filter: &[(&str, &str)], max_rep: Option<u64>) -> Vec<&Vec<String>> {
        self.select_reps(filter, max_rep.map(|m| (1, m)))
    }

    /// Rows whose columns equal the given values (and whose replicate lies
    /// in `reps` = (first, last), if given), in file order.
    pub fn select_reps(&self, filter: &[(&str, &str)], reps: Option<(u64, u64)>) -> Vec<&Vec<String>> {
        let Some(cols) = filter
            .iter()
            .map(|(c, _)| self.runs.col(c))
            .collect::<Option<Vec<usize>>>()
        else {
            return Vec::new();
        };
        let index = self.index_of(cols);
        let values: Vec<String> = filter.iter().map(|(_, v)| v.to_string()).collect();
        let Some(rows) = index.get(&values) else {
            return Vec::new();
        };
        let rep = self.runs.col("rep");
        rows.iter()
            .map(|&i| &self.runs.rows[i])
            .filter(|r| match (reps, rep) {
                (Some((lo, hi)), Some(c)) => r[c].parse::<u64>().is_ok_and(|x| (lo..=hi).contains(&x)),
                _ => true,
            })
            .collect()
    }

    /// The index of `runs` by these columns, built on first use.
    fn index_of(&self, cols: Vec<usize>) -> Arc<RowIndex> {
        // A poisoned lock only means another select panicked; the map
        // itself is whole (an index is inserted complete).
        let mut all = self.index.lock().unwrap_or_else(|e| e.into_inner());
        all.entry(cols)
            .or_insert_with_key(|cols| {
                let mut ix = RowIndex::new();
                for (i, r) in self.runs.rows.iter().enumerate() {
                    let key: Vec<String> = cols.iter().map(|&c| r[c].clone()).collect();
                    ix.entry(key).or_default().push(i);
                }
                Arc::new(ix)
            })
            .clone()
    }

    /// The largest replicate number.
    pub fn max_rep(&self) -> u64 {
        let Some(c) = self.runs.col("rep") else { return 0 };
        self.runs
            .rows
            .iter()
            .filter_map(|r| r[c].parse::<u64>().ok())
            .max()
            .unwrap_or(0)
    }

    /// A numeric column of some rows.
    pub fn values(&self, rows: &[&Vec<String>], col: &str) -> Vec<f64> {
        match self.runs.col(col) {
            Some(c) => rows.iter().filter_map(|r| r[c].parse().ok()).collect(),
            None => Vec::new(),
        }
    }

    /// Per-robot foraging times (robot id `i`) over some rows.
    pub fn robot_values(&self, rows: &[&Vec<String>], i: u64) -> Vec<f64> {
        let Some(k) = self.runs.col("key") else {
            return Vec::new();
        };
        rows.iter()
            .filter_map(|r| self.robot_times.get(&r[k]))
            .filter_map(|ts| ts.iter().find(|(id, _)| *id == i).map(|(_, t)| *t))
            .collect()
    }
}

/// Whether row `r` of `runs.csv` finished. Folders written before schema
/// version 3 have no `finished` column: there a run finished when it ended
/// `all_delivered`.
pub fn finished(runs: &Table, r: &[String]) -> Option<bool> {
    match runs.col("finished") {
        Some(c) => match r[c].as_str() {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        },
        None => Some(r[runs.col("end_reason")?] == "all_delivered"),
    }
}

/// Row `r`'s completion time as the analyses read it, as the lab's one
/// observation type: when the run `finished` (every puck delivered), the
/// time of the last delivery; when it did not, the time it stopped
/// (`end_time_s`), which the completion time is only known to exceed (a
/// censored observation). None when a cell it needs is missing or not a
/// number. (Before schema version 3 an unfinished run's
/// `completion_time_s` held its end time; this reads both.)
pub fn completion(runs: &Table, r: &[String]) -> Option<Obs> {
    obs(runs, r, "completion_time_s")
}

/// Column `col` of row `r` as an observation of its replicate: the
/// completion time through [`completion`]'s rule, any other column as
/// written, marked with whether the run finished.
pub fn obs(runs: &Table, r: &[String], col: &str) -> Option<Obs> {
    let finished = finished(runs, r)?;
    let col = if col == "completion_time_s" && !finished {
        "end_time_s"
    } else {
        col
    };
    Some(Obs {
        rep: r[runs.col("rep")?].parse().ok()?,
        value: r[runs.col(col)?].parse().ok()?,
        finished,
    })
}
