//! E5: team size (Table 4.10): completion time and Total with intervals,
//! the optimum's position by bootstrap, and the fitted team-performance
//! curve G(N) = aN / (1 + b(N-1) + c(N-1)^2) with its optimum N_opt, in
//! every factor cell.

use super::cells::{cells, Labelled};
use super::obs;
use super::verdict::Verdict;
use crate::analysis::fmt::LEVEL;
use crate::analysis::paired::Obs;
use crate::analysis::stats::{self, Resample, Summary};
use crate::engine::data::{self, Data};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// E5's analysis in one factor cell.
pub struct E5 {
    /// The factor labels (layout, sensing, stop, claims).
    pub labels: Vec<(String, String)>,
    pub sizes: Vec<u64>,
    pub completion: Vec<Vec<Obs>>,
    pub total: Vec<Vec<f64>>,
    pub interference: Vec<Vec<f64>>,
    pub proximity: Vec<Vec<f64>>,
    /// Team throughput per run: pucks delivered / completion time (1/s).
    pub throughput: Vec<Vec<f64>>,
    pub argmin: Option<stats::ArgminCi>,
    pub argmin_total: Option<stats::ArgminCi>,
    pub fit: Option<stats::GnFitCi>,
    pub verdict: Verdict,
    /// How often one run per size of the dissertation's 3-8 (as in Table
    /// 4.10) puts its smallest completion time, and its smallest Total, at
    /// the claimed size 6, over [`SINGLE_RUN_DRAWS`] draws of our runs.
    pub single_run_at_claim: Option<(f64, f64)>,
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

/// Draws of one run per size for [`E5::single_run_at_claim`].
pub const SINGLE_RUN_DRAWS: usize = 20_000;

/// E5 in every factor cell of the data, in plan order (replicates in
/// `reps`, all: None).
pub fn analyse(data: &Data, reps: Option<(u64, u64)>) -> Vec<E5> {
    analyse_with(data, reps, &|| {})
}

/// [`analyse`], calling `tick` after each cell (a progress bar).
pub fn analyse_with(data: &Data, reps: Option<(u64, u64)>, tick: &(dyn Fn() + Sync)) -> Vec<E5> {
    // Cells are independent and each bootstrap has its own fixed seed, so
    // a parallel pass (collected in plan order) gives the same report.
    cells(false)
        .par_iter()
        .filter_map(|c| {
            let r = analyse_cell(data, c.owned_labels(), reps);
            tick();
            r
        })
        .collect()
}

/// E5 in one factor cell, None when the data has no run of it.
pub fn analyse_cell(data: &Data, labels: Vec<(String, String)>, reps: Option<(u64, u64)>) -> Option<E5> {
    let plan = &super::plan::get().e5;
    let resamples = plan.resamples;
    let mut f = vec![("experiment", "E5")];
    f.extend(labels.iter().map(|(k, v)| (k.as_str(), v.as_str())));
    let rows = data.select_reps(&f, reps);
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
    let completion: Vec<Vec<Obs>> = by.values().map(|r| obs(data, r, "completion_time_s")).collect();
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
                    Some(d / data::completion(&data.runs, row)?.value)
                })
                .collect()
        })
        .collect();
    // Same seeds at every size: resample replicates jointly when every
    // size has the same replicates.
    let reps: Vec<Vec<u64>> = completion
        .iter()
        .map(|v| v.iter().map(|o| o.rep).collect())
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
        .map(|v| v.iter().map(|o| o.value).collect())
        .collect();
    let argmin = stats::bootstrap_argmin_ci(&times, how, resamples, LEVEL, 55);
    let argmin_total = stats::bootstrap_argmin_ci(&total, how, resamples, LEVEL, 56);
    let groups: Vec<(f64, Vec<f64>)> = sizes
        .iter()
        .map(|&n| n as f64)
        .zip(throughput.iter().cloned())
        .collect();
    let fit = stats::bootstrap_gn(&groups, how, resamples, LEVEL, 57);
    // A run that stalled or expired did not forage the mission: its
    // throughput (pucks over time) is not the team's G(N), so a cell with
    // any unfinished run gets no verdict either way. Otherwise the claim
    // (an optimum near 6 among 3-8) is supported when N_opt's interval
    // holds 6 and lies within 3-8, contradicted when it excludes 6.
    let censored = completion.iter().flatten().any(|o| !o.finished);
    let (claim, [lo, hi]) = (plan.claim as f64, plan.claim_sizes.map(|x| x as f64));
    let verdict = match &fit {
        _ if censored => Verdict::Inconclusive,
        Some(f) if f.n_opt_lo <= claim && claim <= f.n_opt_hi && lo <= f.n_opt_lo && f.n_opt_hi <= hi => {
            Verdict::Supported
        }
        Some(f) if f.n_opt_hi < claim || f.n_opt_lo > claim => Verdict::Contradicted,
        _ => Verdict::Inconclusive,
    };
    let single_run_at_claim = {
        let at = |n: u64| sizes.iter().position(|&x| x == n);
        let idx: Option<Vec<usize>> = (plan.claim_sizes[0]..=plan.claim_sizes[1]).map(at).collect();
        let claim_at = (plan.claim - plan.claim_sizes[0]) as usize;
        idx.map(|idx| {
            let pick = |v: &[Vec<f64>], seed| {
                let groups: Vec<Vec<f64>> = idx.iter().map(|&i| v[i].clone()).collect();
                single_run_argmin_share(&groups, claim_at, seed)
            };
            (pick(&times, 58), pick(&total, 59))
        })
    };
    let rows = (0..sizes.len())
        .map(|i| {
            let obs: &[Obs] = &completion[i];
            let times: Vec<f64> = obs.iter().map(|o| o.value).collect();
            SizeRow {
                completion: stats::summary(&times, LEVEL),
                km_median: stats::kaplan_meier(obs).median(),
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
        single_run_at_claim,
    })
}

/// The share of [`SINGLE_RUN_DRAWS`] draws of one value per group (each
/// group on its own, uniformly) whose smallest value is group `at`'s.
pub fn single_run_argmin_share(groups: &[Vec<f64>], at: usize, seed: u64) -> f64 {
    use rand::{RngExt, SeedableRng};
    if groups.iter().any(|g| g.is_empty()) || at >= groups.len() {
        return f64::NAN;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut hits = 0usize;
    for _ in 0..SINGLE_RUN_DRAWS {
        let mut best = (f64::INFINITY, usize::MAX);
        for (i, g) in groups.iter().enumerate() {
            let x = g[rng.random_range(0..g.len())];
            if x < best.0 {
                best = (x, i);
            }
        }
        hits += usize::from(best.1 == at);
    }
    hits as f64 / SINGLE_RUN_DRAWS as f64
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
        let un = self.completion.iter().flatten().filter(|o| !o.finished).count();
        (un, all)
    }
}
