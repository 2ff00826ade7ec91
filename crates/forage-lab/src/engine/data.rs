//! The runs and robots of one results folder, read back and indexed for
//! a report.

use super::results;
use super::table::{read_table, Table};
use crate::LabError;
use std::collections::BTreeMap;
use std::path::Path;

/// Runs and robots of one results folder.
pub struct Data {
    pub runs: Table,
    pub robots: Table,
    /// key -> per-robot foraging times by robot id.
    pub robot_times: BTreeMap<String, Vec<(u64, f64)>>,
}

impl Data {
    pub fn read(dir: &Path) -> Result<Data, LabError> {
        let runs = read_table(&dir.join(results::RUNS))?
            .ok_or_else(|| LabError::new(format!("{}: no runs.csv", dir.display())))?;
        let robots = read_table(&dir.join(results::ROBOTS))?.unwrap_or_default();
        let mut robot_times: BTreeMap<String, Vec<(u64, f64)>> = BTreeMap::new();
        if let (Some(k), Some(id), Some(t)) = (
            robots.col("key"),
            robots.col("robot"),
            robots.col("foraging_time_s"),
        ) {
            for r in &robots.rows {
                if let (Ok(i), Ok(x)) = (r[id].parse(), r[t].parse()) {
                    robot_times.entry(r[k].clone()).or_default().push((i, x));
                }
            }
        }
        Ok(Data {
            runs,
            robots,
            robot_times,
        })
    }

    /// Rows whose columns equal the given values (and whose replicate is
    /// at most `max_rep`, if given).
    pub fn select(&self, filter: &[(&str, &str)], max_rep: Option<u64>) -> Vec<&Vec<String>> {
        let cols: Vec<Option<usize>> = filter.iter().map(|(c, _)| self.runs.col(c)).collect();
        let rep = self.runs.col("rep");
        self.runs
            .rows
            .iter()
            .filter(|r| {
                filter
                    .iter()
                    .zip(&cols)
                    .all(|((_, v), c)| c.is_some_and(|c| r[c] == *v))
            })
            .filter(|r| match (max_rep, rep) {
                (Some(m), Some(c)) => r[c].parse::<u64>().is_ok_and(|x| x <= m),
                _ => true,
            })
            .collect()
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

/// A run's completion time as the analyses read it: when it `finished`
/// (every puck delivered), the time of the last delivery; when it did not,
/// the time it stopped (`end_time_s`), which the completion time is only
/// known to exceed (a censored observation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Completion {
    pub time: f64,
    pub finished: bool,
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

/// Row `r`'s completion time, finished or censored (see [`Completion`]);
/// None when a cell it needs is not a number. (Before schema version 3 an
/// unfinished run's `completion_time_s` held its end time.)
pub fn completion(runs: &Table, r: &[String]) -> Option<Completion> {
    let finished = finished(runs, r)?;
    let col = if finished {
        "completion_time_s"
    } else {
        "end_time_s"
    };
    let time = r[runs.col(col)?].parse().ok()?;
    Some(Completion { time, finished })
}
