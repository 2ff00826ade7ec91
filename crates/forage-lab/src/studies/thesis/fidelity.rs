//! Which cell looks most like the dissertation's runs: the fidelity score
//! the plan declares (`[fidelity]` in plan.toml), computed from every run
//! of a cell against Tables 4.6-4.9, whatever the cell's verdicts. The
//! most faithful cell is the report's headline.

use super::cells::{cells, Labelled};
use super::published::{Published, PUBLISHED};
use crate::analysis::stats;
use crate::engine::data::Data;

/// One team of one experiment in a cell, against its table.
#[derive(Clone, Debug)]
pub struct TeamFit {
    pub experiment: &'static str,
    pub team: &'static str,
    pub runs: usize,
    /// Median over runs of shortest / longest robot foraging time; the
    /// table's.
    pub spread: (f64, f64),
    /// Median over runs of Total / (N x longest); the table's.
    pub usage: (f64, f64),
    /// Spearman's rho between the mean foraging time per robot and the
    /// table's per-robot times.
    pub rho: f64,
    /// Pucks delivered over pucks, every run.
    pub delivered: f64,
    /// (spread + usage + order) / 3 for this table.
    pub score: f64,
}

/// One cell's fidelity.
#[derive(Clone, Debug)]
pub struct CellFit {
    pub labels: Vec<(String, String)>,
    pub teams: Vec<TeamFit>,
    /// The mean of the tables' scores: smaller is more faithful.
    pub score: f64,
    /// Pucks delivered over pucks over every E1-E4 run of the cell.
    pub delivered: f64,
}

impl Labelled for CellFit {
    fn labels(&self) -> &[(String, String)] {
        &self.labels
    }
}

/// Every cell of the data with E1-E4 runs, most faithful first (ties in
/// plan order), on replicates in `reps`.
pub fn rank(data: &Data, reps: Option<(u64, u64)>) -> Vec<CellFit> {
    let mut out: Vec<CellFit> = cells(false)
        .iter()
        .filter_map(|c| cell_fit(data, c.owned_labels(), reps))
        .collect();
    // A stable sort keeps plan order among equal scores; NaN scores last.
    out.sort_by(|a, b| match (a.score.is_nan(), b.score.is_nan()) {
        (false, false) => a.score.total_cmp(&b.score),
        (x, y) => x.cmp(&y),
    });
    out
}

fn cell_fit(data: &Data, labels: Vec<(String, String)>, reps: Option<(u64, u64)>) -> Option<CellFit> {
    let key = data.runs.col("key")?;
    let mut teams = Vec::new();
    let (mut delivered, mut pucks) = (0.0, 0.0);
    for p in &PUBLISHED {
        for (team, table) in [("homogeneous", p.hom), ("heterogeneous", p.het)] {
            let mut f = vec![("experiment", p.id), ("team", team)];
            f.extend(labels.iter().map(|(k, v)| (k.as_str(), v.as_str())));
            let rows = data.select_reps(&f, reps);
            if rows.is_empty() {
                continue;
            }
            let d: f64 = data.values(&rows, "delivered").iter().sum();
            let n: f64 = data.values(&rows, "pucks").iter().sum();
            delivered += d;
            pucks += n;
            let per_run: Vec<Vec<f64>> = rows
                .iter()
                .filter_map(|r| data.robot_times.get(&r[key]))
                .map(|ts| {
                    let mut ts = ts.clone();
                    ts.sort_by_key(|x| x.0);
                    ts.into_iter().map(|x| x.1).collect()
                })
                .filter(|ts: &Vec<f64>| ts.len() == table.len())
                .collect();
            teams.push(team_fit(p, team, table, &per_run, d / n));
        }
    }
    if teams.is_empty() {
        return None;
    }
    let score = stats::mean(&teams.iter().map(|t| t.score).collect::<Vec<_>>());
    Some(CellFit {
        labels,
        teams,
        score,
        delivered: delivered / pucks,
    })
}

/// shortest / longest and Total / (N x longest) of one run's robots.
pub fn shape(times: &[f64]) -> (f64, f64) {
    let lo = times.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = times.iter().cloned().fold(0.0, f64::max);
    let total: f64 = times.iter().sum();
    (lo / hi, total / (times.len() as f64 * hi))
}

fn team_fit(p: &Published, team: &'static str, table: &[f64], runs: &[Vec<f64>], delivered: f64) -> TeamFit {
    let theirs = shape(table);
    let shapes: Vec<(f64, f64)> = runs
        .iter()
        .map(|t| shape(t))
        .filter(|s| s.0.is_finite())
        .collect();
    let med = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        stats::percentile(&v, 0.5)
    };
    let spread = med(shapes.iter().map(|s| s.0).collect());
    let usage = med(shapes.iter().map(|s| s.1).collect());
    let means: Vec<f64> = (0..table.len())
        .map(|i| stats::mean(&runs.iter().map(|t| t[i]).collect::<Vec<_>>()))
        .collect();
    let rho = spearman(&means, table);
    let score = ((spread / theirs.0).ln().abs() + (usage / theirs.1).ln().abs() + (1.0 - rho) / 2.0) / 3.0;
    TeamFit {
        experiment: p.id,
        team,
        runs: runs.len(),
        spread: (spread, theirs.0),
        usage: (usage, theirs.1),
        rho,
        delivered,
        score,
    }
}

/// Spearman's rank correlation (average ranks for ties); 0 when either
/// side is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let (rx, _) = stats::mid_ranks(x);
    let (ry, _) = stats::mid_ranks(y);
    let (mx, my) = (stats::mean(&rx), stats::mean(&ry));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if sxx == 0.0 || syy == 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_4_9s_shape_is_the_issues() {
        // Table 4.9's homogeneous team: 51.06 / 96.03 = 0.53, Total 468.93 /
        // (6 x 96.03) = 0.81.
        let (s, u) = shape(PUBLISHED[3].hom);
        assert!((s - 51.06 / 96.03).abs() < 1e-12 && (s - 0.53).abs() < 0.005);
        assert!((u - 468.93 / (6.0 * 96.03)).abs() < 1e-3 && (u - 0.81).abs() < 0.005);
    }

    #[test]
    fn spearman_matches_scipy() {
        // scipy.stats.spearmanr([1, 2, 3, 4, 5], [5, 6, 7, 8, 7]) = 0.8207826816681233
        let r = spearman(&[1.0, 2.0, 3.0, 4.0, 5.0], &[5.0, 6.0, 7.0, 8.0, 7.0]);
        assert!((r - 0.8207826816681233).abs() < 1e-12, "{r}");
        assert_eq!(spearman(&[1.0, 2.0], &[3.0, 3.0]), 0.0);
        assert!((spearman(&[1.0, 2.0, 3.0], &[9.0, 5.0, 1.0]) + 1.0).abs() < 1e-12);
    }

    /// A team that matches its table exactly scores 0; one whose robots all
    /// work equally long scores by how far the table is from even.
    #[test]
    fn a_team_like_its_table_scores_zero() {
        let p = &PUBLISHED[3];
        let f = team_fit(p, "homogeneous", p.hom, &[p.hom.to_vec(), p.hom.to_vec()], 1.0);
        assert!(f.score.abs() < 1e-12, "{f:?}");
        let even = vec![80.0; 6];
        let g = team_fit(p, "homogeneous", p.hom, &[even], 1.0);
        let (s, u) = shape(p.hom);
        let want = ((1.0 / s).ln() + (1.0 / u).ln() + 0.5) / 3.0;
        assert!((g.score - want).abs() < 1e-12, "{g:?}");
    }
}
