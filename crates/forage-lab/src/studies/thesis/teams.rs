//! E1-E4: homogeneous against heterogeneous teams in every factor cell,
//! paired by seed, on Total and on completion time; the reproduction's cell
//! in detail beside the dissertation's table.

use super::cells::{cells, Labelled};
use super::obs;
use super::published::{Published, PUBLISHED};
use super::verdict::{paired_test, PairedTest};
use crate::analysis::fmt::LEVEL;
use crate::analysis::stats::{self, Summary};
use crate::engine::data::Data;

/// One factor cell of an experiment.
pub struct CellResult {
    /// The factor labels (layout, sensing, stop, claims).
    pub labels: Vec<(String, String)>,
    /// Runs per team.
    pub runs: (usize, usize),
    /// "The dissertation's faster team is faster", on Total and on completion time.
    pub total: PairedTest,
    pub completion: PairedTest,
    /// Mean Total of each team (homogeneous, heterogeneous), every run.
    pub mean_total: (f64, f64),
    /// Mean Total and mean completion time of each team over its finished
    /// runs only (NaN when none finished), and how many finished.
    pub finished_total: (f64, f64),
    pub finished_completion: (f64, f64),
    pub finished: (usize, usize),
    /// Total / (robots x completion time), mean over finished runs of
    /// each team: 1 when every robot works until the last delivery.
    pub spread: (f64, f64),
    /// Both teams in detail (homogeneous, heterogeneous).
    pub detail: [TeamDetail; 2],
}

/// One team of a cell, every seed of the set: each robot's foraging time
/// (one per robot of the dissertation's table), Total, the completion time
/// of the runs that finished, and the share of pucks delivered.
pub struct TeamDetail {
    pub robots: Vec<Summary>,
    pub total: Summary,
    pub completion_finished: Summary,
    /// Pucks delivered over pucks, summed over the runs.
    pub delivered: f64,
}

impl Labelled for CellResult {
    fn labels(&self) -> &[(String, String)] {
        &self.labels
    }
}

/// One of E1-E4 over every cell in the data.
pub struct Experiment {
    pub p: &'static Published,
    pub cells: Vec<CellResult>,
}

impl Experiment {
    /// The index of the cell with these labels.
    pub fn index_of(&self, labels: &[(String, String)]) -> Option<usize> {
        self.cells.iter().position(|c| c.is_cell(labels))
    }
}

/// The filter of a cell's rows for a team.
fn filter<'a>(p: &'a Published, labels: &'a [(String, String)], team: &'a str) -> Vec<(&'a str, &'a str)> {
    let mut f = vec![("experiment", p.id), ("team", team)];
    f.extend(labels.iter().map(|(k, v)| (k.as_str(), v.as_str())));
    f
}

/// The cells present in the data, in plan order.
fn cells_in(data: &Data, id: &str) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = Vec::new();
    for c in cells(false) {
        let labels = c.owned_labels();
        let mut f = vec![("experiment", id)];
        f.extend(labels.iter().map(|(k, v)| (k.as_str(), v.as_str())));
        if !data.select(&f, None).is_empty() {
            out.push(labels);
        }
    }
    out
}

/// Every E1-E4 comparison of the data (replicates in `reps`, all: None).
pub fn analyse(data: &Data, reps: Option<(u64, u64)>) -> Vec<Experiment> {
    let mut out = Vec::new();
    for p in &PUBLISHED {
        let mut cells = Vec::new();
        for labels in cells_in(data, p.id) {
            let rows = |team: &str| data.select_reps(&filter(p, &labels, team), reps);
            let (hom, het) = (rows("homogeneous"), rows("heterogeneous"));
            let (a, b) = if p.hom_faster { (&hom, &het) } else { (&het, &hom) };
            let total = paired_test(
                &obs(data, a, "total_foraging_time_s"),
                &obs(data, b, "total_foraging_time_s"),
            );
            let completion = paired_test(
                &obs(data, a, "completion_time_s"),
                &obs(data, b, "completion_time_s"),
            );
            let spread = |rows: &[&Vec<String>]| {
                let t = obs(data, rows, "total_foraging_time_s");
                let c = obs(data, rows, "completion_time_s");
                let n = data.values(rows, "robots");
                let v: Vec<f64> = t
                    .iter()
                    .zip(&c)
                    .zip(&n)
                    .filter(|((t, _), _)| t.finished)
                    .map(|((t, c), n)| t.value / (n * c.value))
                    .collect();
                stats::mean(&v)
            };
            let finished_mean = |rows: &[&Vec<String>], col: &str| {
                let v: Vec<f64> = obs(data, rows, col)
                    .iter()
                    .filter(|o| o.finished)
                    .map(|o| o.value)
                    .collect();
                (stats::mean(&v), v.len())
            };
            let (ht, hn) = finished_mean(&hom, "total_foraging_time_s");
            let (et, en) = finished_mean(&het, "total_foraging_time_s");
            let detail =
                [(&hom, p.hom), (&het, p.het)].map(|(rows, published)| team_detail(data, rows, published));
            cells.push(CellResult {
                detail,
                labels,
                runs: (hom.len(), het.len()),
                finished_total: (ht, et),
                finished_completion: (
                    finished_mean(&hom, "completion_time_s").0,
                    finished_mean(&het, "completion_time_s").0,
                ),
                finished: (hn, en),
                mean_total: (
                    stats::mean(&data.values(&hom, "total_foraging_time_s")),
                    stats::mean(&data.values(&het, "total_foraging_time_s")),
                ),
                spread: (spread(&hom), spread(&het)),
                total,
                completion,
            });
        }
        if !cells.is_empty() {
            out.push(Experiment { p, cells });
        }
    }
    out
}

/// One team of a cell in detail, over the given runs.
fn team_detail(data: &Data, rows: &[&Vec<String>], published: &[f64]) -> TeamDetail {
    let robots = (0..published.len())
        .map(|i| stats::summary(&data.robot_values(rows, i as u64), LEVEL))
        .collect();
    let fin: Vec<f64> = obs(data, rows, "completion_time_s")
        .iter()
        .filter(|o| o.finished)
        .map(|o| o.value)
        .collect();
    let delivered: f64 = data.values(rows, "delivered").iter().sum();
    let pucks: f64 = data.values(rows, "pucks").iter().sum();
    TeamDetail {
        robots,
        total: stats::summary(&data.values(rows, "total_foraging_time_s"), LEVEL),
        completion_finished: stats::summary(&fin, LEVEL),
        delivered: delivered / pucks,
    }
}
