//! E5: team size (Table 4.10): completion time and Total with intervals,
//! the optimum's position by bootstrap, and the fitted team-performance
//! curve G(N) = aN / (1 + b(N-1) + c(N-1)^2) with its optimum N_opt, in
//! every factor cell.

use super::cells::{cells, Labelled};
use super::obs;
use super::verdict::Verdict;
use crate::analysis::fmt::LEVEL;
use crate::analysis::stats::{self, Obs, Resample, Summary};
use crate::engine::data::{self, Data};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// E5's analysis in one factor cell.
pub struct E5 {
    /// The factor labels (layout, sensing, stop, claims).
    pub labels: Vec<(String, String)>,
    pub sizes: Vec<u64>,
    pub completion: Vec<Vec<(u64, Obs)>>,
    pub total: Vec<Vec<f64>>,
    pub interference: Vec<Vec<f64>>,
    pub proximity: Vec<Vec<f64>>,
    /// Team throughput per run: pucks delivered / completion time (1/s).
    pub throughput: Vec<Vec<f64>>,
    pub argmin: Option<stats::ArgminCi>,
    pub argmin_total: Option<stats::ArgminCi>,
    pub fit: Option<stats::GnFitCi>,
    pub verdict: Verdict,
    /// Per team size, in `sizes` order: the summaries a report shows.
    pub rows: Vec<SizeRow>,
}

/// One team size of a cell.
pub struct SizeRow {
    /// Completion time of every run (an unfinished run at its end time).
    pub completion: Summary,
    /// The Kaplan-Meier median of the completion time.
    pub km_median: f64,
    pub total: Summary,
    pub interference: Summary,
    pub proximity: f64,
    /// Pucks per simulated minute.
    pub throughput_per_min: f64,
    pub unfinished: usize,
}

/// Bootstrap resamples for the argmin and N_opt intervals.
pub const RESAMPLES: usize = 1000;

/// E5 in every factor cell of the data, in plan order (replicates up to
/// `max_rep`).
pub fn analyse(data: &Data, max_rep: Option<u64>) -> Vec<E5> {
    // Cells are independent and each bootstrap has its own fixed seed, so
    // a parallel pass (collected in plan order) gives the same report.
    cells(false)
        .par_iter()
        .filter_map(|c| {
            let labels: Vec<(String, String)> = c
                .labels()
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect();
            analyse_cell(data, labels, max_rep)
        })
        .collect()
}

/// E5 in one factor cell, None when the data has no run of it.
pub fn analyse_cell(data: &Data, labels: Vec<(String, String)>, max_rep: Option<u64>) -> Option<E5> {
    let mut f = vec![("experiment", "E5")];
    f.extend(labels.iter().map(|(k, v)| (k.as_str(), v.as_str())));
    let rows = data.select(&f, max_rep);
    if rows.is_empty() {
        return None;
    }
    let mut by: BTreeMap<u64, Vec<&Vec<String>>> = BTreeMap::new();
    let c = data.runs.col("robots.count")?;
    for r in rows {
        if let Ok(n) = r[c].parse::<u64>() {
            by.entry(n).or_default().push(r);
        }
    }
    let sizes: Vec<u64> = by.keys().copied().collect();
    let completion: Vec<Vec<(u64, Obs)>> = by.values().map(|r| obs(data, r, "completion_time_s")).collect();
    let total: Vec<Vec<f64>> = by
        .values()
        .map(|r| data.values(r, "total_foraging_time_s"))
        .collect();
    let interference: Vec<Vec<f64>> = by.values().map(|r| data.values(r, "interference_s")).collect();
    let proximity: Vec<Vec<f64>> = by.values().map(|r| data.values(r, "proximity_s")).collect();
    let throughput: Vec<Vec<f64>> = by
        .values()
        .map(|r| {
            // Deliveries per second until the last delivery (or the end,
            // for a run that did not finish).
            r.iter()
                .filter_map(|row| {
                    let d: f64 = row[data.runs.col("delivered")?].parse().ok()?;
                    Some(d / data::completion(&data.runs, row)?.time)
                })
                .collect()
        })
        .collect();
    // Same seeds at every size: resample replicates jointly when every
    // size has the same replicates.
    let reps: Vec<Vec<u64>> = completion
        .iter()
        .map(|v| v.iter().map(|o| o.0).collect())
        .collect();
    let how = if reps.windows(2).all(|w| w[0] == w[1]) {
        Resample::Paired
    } else {
        Resample::Independent
    };
    // Unfinished runs enter at their end time, a lower bound (the report
    // counts them).
    let times: Vec<Vec<f64>> = completion
        .iter()
        .map(|v| v.iter().map(|o| o.1.time).collect())
        .collect();
    let argmin = stats::bootstrap_argmin_ci(&times, how, RESAMPLES, LEVEL, 55);
    let argmin_total = stats::bootstrap_argmin_ci(&total, how, RESAMPLES, LEVEL, 56);
    let groups: Vec<(f64, Vec<f64>)> = sizes
        .iter()
        .map(|&n| n as f64)
        .zip(throughput.iter().cloned())
        .collect();
    let fit = stats::bootstrap_gn(&groups, how, RESAMPLES, LEVEL, 57);
    let (lo, hi) = (
        sizes.first().copied().unwrap_or(0) as f64,
        sizes.last().copied().unwrap_or(0) as f64,
    );
    // A run that stalled or expired did not forage the mission: its
    // throughput (pucks over time) is not the team's G(N), so a cell with
    // any unfinished run gets no verdict either way.
    let censored = completion.iter().flatten().any(|o| !o.1.finished);
    let verdict = match &fit {
        _ if censored => Verdict::Inconclusive,
        Some(f) if sizes.len() >= 3 && f.n_opt_lo > lo && f.n_opt_hi < hi => Verdict::Supported,
        Some(f) if sizes.len() >= 3 && f.n_opt_lo >= hi => Verdict::Contradicted,
        _ => Verdict::Inconclusive,
    };
    let rows = (0..sizes.len())
        .map(|i| {
            let obs: Vec<Obs> = completion[i].iter().map(|o| o.1).collect();
            let times: Vec<f64> = obs.iter().map(|o| o.time).collect();
            SizeRow {
                completion: stats::summary(&times, LEVEL),
                km_median: stats::kaplan_meier(&obs).median(),
                total: stats::summary(&total[i], LEVEL),
                interference: stats::summary(&interference[i], LEVEL),
                proximity: stats::mean(&proximity[i]),
                throughput_per_min: 60.0 * stats::mean(&throughput[i]),
                unfinished: obs.iter().filter(|o| !o.finished).count(),
            }
        })
        .collect();
    Some(E5 {
        rows,
        labels,
        sizes,
        completion,
        total,
        interference,
        proximity,
        throughput,
        argmin,
        argmin_total,
        fit,
        verdict,
    })
}

impl Labelled for E5 {
    fn labels(&self) -> &[(String, String)] {
        &self.labels
    }
}

impl E5 {
    /// Runs that did not deliver every puck, over every team size.
    pub fn unfinished(&self) -> (usize, usize) {
        let all: usize = self.completion.iter().map(|v| v.len()).sum();
        let un = self.completion.iter().flatten().filter(|o| !o.1.finished).count();
        (un, all)
    }
}
