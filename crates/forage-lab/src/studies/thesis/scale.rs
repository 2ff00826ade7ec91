//! forage's seconds against the dissertation's, per experiment, on the
//! runs that finished (a stalled or expired run's times say nothing about
//! how long the mission takes).

use super::cells::Labelled;
use super::family::Family;
use super::published::PUBLISHED_E5;
use crate::analysis::stats;

/// One ratio of E1-E4: a team's mean over its finished runs (headline
/// cell) against the dissertation's single run.
pub struct ScaleRow {
    pub experiment: &'static str,
    /// `Total`, or completion against the dissertation's last robot.
    pub what: &'static str,
    pub team: &'static str,
    pub finished: usize,
    pub runs: usize,
    pub ours: f64,
    pub theirs: f64,
    pub ratio: f64,
}

/// E5's ratio: the mean over sizes 3-8 of the per-size ratio against Table
/// 4.10's "Total Time", read as completion time and as Total.
pub struct E5Scale {
    pub what: &'static str,
    pub finished: usize,
    pub runs: usize,
    pub ratio: f64,
}

/// Every ratio of the time-scale table.
pub struct TimeScale {
    pub rows: Vec<ScaleRow>,
    pub e5: Vec<E5Scale>,
}

impl TimeScale {
    /// The finite ratios of E1-E4.
    pub fn ratios(&self) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.ratio)
            .filter(|r| r.is_finite())
            .collect()
    }
}

/// The ratios in the cell of `f` with the labels `cell`.
pub fn time_scale(f: &Family, cell: &[(String, String)]) -> TimeScale {
    let mut rows = Vec::new();
    for e in &f.teams {
        let Some(mi) = e.index_of(cell) else { continue };
        let c = &e.cells[mi];
        let last = |xs: &[f64]| xs.iter().cloned().fold(0.0, f64::max);
        for (team, n, runs, ours, theirs, ours_c, theirs_c) in [
            (
                "homogeneous",
                c.finished.0,
                c.runs.0,
                c.finished_total.0,
                e.p.hom_total,
                c.finished_completion.0,
                last(e.p.hom),
            ),
            (
                "heterogeneous",
                c.finished.1,
                c.runs.1,
                c.finished_total.1,
                e.p.het_total,
                c.finished_completion.1,
                last(e.p.het),
            ),
        ] {
            for (what, o, t) in [
                ("Total", ours, theirs),
                ("completion (dissertation: its last robot)", ours_c, theirs_c),
            ] {
                rows.push(ScaleRow {
                    experiment: e.p.id,
                    what,
                    team,
                    finished: n,
                    runs,
                    ours: o,
                    theirs: t,
                    ratio: o / t,
                });
            }
        }
    }
    let mut e5s = Vec::new();
    if let Some(e5) = f.e5.iter().find(|e| e.is_cell(cell)) {
        // Table 4.10's "Total Time": read as completion time and as Total
        // (its 6-robot value, 174.4 s, is neither E4's Total, 468.9 s, nor
        // E4's last robot, 96.0 s, in the same world).
        for (what, total) in [("completion", false), ("Total", true)] {
            let (mut rs, mut n, mut all) = (Vec::new(), 0, 0);
            for (size, t) in PUBLISHED_E5 {
                if let Some(i) = e5.sizes.iter().position(|&x| x == size) {
                    let times: Vec<f64> = e5.completion[i]
                        .iter()
                        .zip(&e5.total[i])
                        .filter(|(o, _)| o.finished)
                        .map(|(o, tot)| if total { *tot } else { o.value })
                        .collect();
                    n += times.len();
                    all += e5.completion[i].len();
                    if !times.is_empty() {
                        rs.push(stats::mean(&times) / t);
                    }
                }
            }
            if !rs.is_empty() {
                e5s.push(E5Scale {
                    what,
                    finished: n,
                    runs: all,
                    ratio: stats::mean(&rs),
                });
            }
        }
    }
    TimeScale { rows, e5: e5s }
}
