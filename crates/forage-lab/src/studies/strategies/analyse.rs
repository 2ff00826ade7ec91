//! The numbers of `forage experiment strategies`: the comparison of every
//! block (as `forage compare`'s), the other measures' means per strategy,
//! and the interference curve G(N) per strategy on E5.

use crate::analysis::fmt::LEVEL;
use crate::analysis::paired::{self, Better, Obs, Paired};
use crate::analysis::stats::{self, Summary};
use crate::engine::table::Table;
use crate::studies::compare::{Analysis as Comparison, Block};

/// Everything the report shows.
pub struct Analysis {
    pub comparison: Comparison,
    /// The other measures present in the results: (column, header, digits).
    pub measures: Vec<(&'static str, &'static str, usize)>,
    /// Per block (in the comparison's order), per arm in ranking order:
    /// the arm and the mean of each of `measures` (None when the results
    /// have no block and arm columns).
    pub other: Vec<Option<Vec<ArmMeans>>>,
    pub interference: Vec<Interference>,
}

/// An arm and the mean of each of the other measures.
pub type ArmMeans = (String, Vec<f64>);

/// The other measures: (column, header, digits); `throughput` is
/// computed when the results have no `throughput_per_min`.
const OTHER: [(&str, &str, usize); 5] = [
    ("total_foraging_time_s", "Total (s)", 1),
    ("throughput", "Throughput (/min)", 2),
    ("interference_s", "Interference (s)", 1),
    ("conflicts", "Conflicts", 1),
    ("messages", "Messages", 0),
];

/// The analysis of a strategies folder's runs.
pub fn analyse(runs: &Table, comparison: Comparison) -> Analysis {
    let measures: Vec<(&'static str, &'static str, usize)> = OTHER
        .iter()
        .copied()
        .filter(|(c, _, _)| *c == "throughput" || runs.col(c).is_some())
        .collect();
    let other = comparison
        .blocks
        .iter()
        .map(|b| other_measures(runs, b, &measures))
        .collect();
    let interference = interference(runs, &comparison, 2002);
    Analysis {
        comparison,
        measures,
        other,
        interference,
    }
}

/// Per arm of a block (ranking order), the mean of each measure.
fn other_measures(runs: &Table, b: &Block, measures: &[(&str, &str, usize)]) -> Option<Vec<ArmMeans>> {
    let (Some(cb), Some(ca)) = (runs.col("block"), runs.col("arm")) else {
        return None;
    };
    let arms = b
        .ranking
        .iter()
        .map(|&ai| {
            let arm = &b.arms[ai].arm;
            let rows: Vec<&Vec<String>> = runs
                .rows
                .iter()
                .filter(|r| r[cb] == b.name && &r[ca] == arm)
                .collect();
            let means = measures
                .iter()
                .map(|(c, _, _)| {
                    let vals: Vec<f64> = if *c == "throughput" {
                        rows.iter().filter_map(|r| run_throughput(runs, r)).collect()
                    } else {
                        let i = runs.col(c).unwrap_or(0);
                        rows.iter().filter_map(|r| r[i].parse().ok()).collect()
                    };
                    stats::summary(&vals, LEVEL).mean
                })
                .collect();
            (arm.clone(), means)
        })
        .collect();
    Some(arms)
}

/// Deliveries per simulated minute of one run.
fn run_throughput(runs: &Table, r: &[String]) -> Option<f64> {
    if let Some(c) = runs.col("throughput_per_min") {
        return r[c].parse().ok();
    }
    let d: f64 = r[runs.col("delivered")?].parse().ok()?;
    let t: f64 = r[runs.col("end_time_s")?].parse().ok()?;
    (t > 0.0).then(|| d * 60.0 / t)
}

/// The group delivery rate of a finite mission: pucks delivered per
/// simulated minute until the last delivery (or the end, if unfinished).
fn group_rate(runs: &Table, r: &[String]) -> Option<f64> {
    let d: f64 = r[runs.col("delivered")?].parse().ok()?;
    let t = crate::engine::data::completion(runs, r)?.value;
    (t > 0.0).then(|| d * 60.0 / t)
}

/// The interference analysis of one strategy: G(N) per team size, the
/// fit, and the test that the per-robot rate falls with N.
pub struct Interference {
    pub arm: String,
    /// (N, group rates per run, by replicate order).
    pub points: Vec<(u64, Vec<f64>)>,
    pub fit: Option<stats::GnFitCi>,
    /// Mean and t interval of G at each N.
    pub summaries: Vec<Summary>,
    /// The mean per-robot rate G(N)/N at the smallest and the largest N.
    pub first_rate: f64,
    pub last_rate: f64,
    /// The fitted G(N) on a fine grid of N from 1 to 12, to draw.
    pub fit_curve: Vec<(f64, f64)>,
    /// The per-robot rate at the smallest N against the largest, paired by
    /// replicate (every run counts: a rate is never censored), by the
    /// paired policy; Holm-adjusted over the strategies.
    pub falls: Paired,
    pub p_holm: f64,
}

/// G(N) for each strategy from the E5 blocks.
pub fn interference(runs: &Table, an: &Comparison, seed: u64) -> Vec<Interference> {
    let (Some(cb), Some(ca), Some(crep)) = (runs.col("block"), runs.col("arm"), runs.col("rep")) else {
        return Vec::new();
    };
    let e5: Vec<&Block> = an
        .blocks
        .iter()
        .filter(|b| b.name.starts_with("E5, ") && b.robots.is_some())
        .collect();
    let mut arms: Vec<String> = Vec::new();
    for b in &e5 {
        for a in &b.arms {
            if !arms.contains(&a.arm) {
                arms.push(a.arm.clone());
            }
        }
    }
    let mut out: Vec<Interference> = arms
        .iter()
        .map(|arm| {
            let mut points: Vec<(u64, Vec<f64>)> = Vec::new();
            for b in &e5 {
                let mut rows: Vec<(u64, f64)> = runs
                    .rows
                    .iter()
                    .filter(|r| r[cb] == b.name && &r[ca] == arm)
                    .filter_map(|r| Some((r[crep].parse().ok()?, group_rate(runs, r)?)))
                    .collect();
                rows.sort_by_key(|x| x.0);
                points.push((b.robots.unwrap_or(1), rows.into_iter().map(|x| x.1).collect()));
            }
            points.sort_by_key(|p| p.0);
            let groups: Vec<(f64, Vec<f64>)> = points.iter().map(|(n, g)| (*n as f64, g.clone())).collect();
            let equal = groups.windows(2).all(|w| w[0].1.len() == w[1].1.len());
            let how = if equal {
                stats::Resample::Paired
            } else {
                stats::Resample::Independent
            };
            let fit = stats::bootstrap_gn(&groups, how, 500, LEVEL, seed);
            let per_robot = |i: usize| -> Vec<f64> {
                points
                    .get(i)
                    .map_or(Vec::new(), |(n, g)| g.iter().map(|x| x / *n as f64).collect())
            };
            let last = points.len().saturating_sub(1);
            let (a, b) = (per_robot(0), per_robot(last));
            let as_obs = |v: &[f64]| -> Vec<Obs> {
                v.iter()
                    .enumerate()
                    .map(|(i, x)| Obs::finished(i as u64, *x))
                    .collect()
            };
            let falls = paired::compare(&as_obs(&a), &as_obs(&b), Better::Higher);
            let rate = |p: Option<&(u64, Vec<f64>)>| p.map_or(f64::NAN, |(n, g)| stats::mean(g) / *n as f64);
            let fit_curve = fit.as_ref().map_or(Vec::new(), |g| {
                (0..=44)
                    .map(|k| 1.0 + k as f64 * 0.25)
                    .map(|x| (x, g.fit.at(x)))
                    .collect()
            });
            Interference {
                arm: arm.clone(),
                summaries: points.iter().map(|p| stats::summary(&p.1, LEVEL)).collect(),
                first_rate: rate(points.first()),
                last_rate: rate(points.last()),
                fit_curve,
                points,
                fit,
                falls,
                p_holm: f64::NAN,
            }
        })
        .collect();
    let adj = stats::holm(&out.iter().map(|i| i.falls.time.p()).collect::<Vec<_>>());
    for (i, p) in out.iter_mut().zip(adj) {
        i.p_holm = p;
    }
    out
}
