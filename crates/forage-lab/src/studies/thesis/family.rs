//! Every test of one report, with Holm's adjustment across all of them;
//! the verdicts at all the seeds and at the first half; the verdicts that
//! flip between two seed counts.

use super::cells::Labelled;
use super::e5::E5;
use super::teams::Experiment;
use super::verdict::{deciding_factor, settle, verdict_of, Decider, Verdict};
use crate::analysis::stats;
use std::collections::BTreeMap;

/// Every test of one report, with Holm's adjustment across all of them.
pub struct Family {
    pub teams: Vec<Experiment>,
    /// E5 per factor cell, in plan order.
    pub e5: Vec<E5>,
    /// Adjusted p by (experiment, cell, measure): measure 0 = Total, 1 = completion.
    holm: BTreeMap<(usize, usize, usize), f64>,
    /// How many tests the correction covered.
    pub m: usize,
}

impl Family {
    pub fn new(teams: Vec<Experiment>, e5: Vec<E5>) -> Family {
        let mut keys = Vec::new();
        let mut ps = Vec::new();
        for (ei, e) in teams.iter().enumerate() {
            for (ci, c) in e.cells.iter().enumerate() {
                for (mi, t) in [&c.total, &c.completion].into_iter().enumerate() {
                    keys.push((ei, ci, mi));
                    ps.push(t.p);
                }
            }
        }
        let adj = stats::holm(&ps);
        let m = ps.iter().filter(|p| !p.is_nan()).count();
        Family {
            teams,
            e5,
            holm: keys.into_iter().zip(adj).collect(),
            m,
        }
    }

    pub fn p_holm(&self, e: usize, cell: usize, measure: usize) -> f64 {
        self.holm.get(&(e, cell, measure)).copied().unwrap_or(f64::NAN)
    }

    /// The verdict of experiment `e` in cell `cell` on a measure, from
    /// these seeds alone.
    pub fn verdict(&self, e: usize, cell: usize, measure: usize) -> Verdict {
        let c = &self.teams[e].cells[cell];
        let t = if measure == 0 { &c.total } else { &c.completion };
        verdict_of(t, self.p_holm(e, cell, measure))
    }

    /// Every verdict of the family, keyed by (experiment, cell text,
    /// measure), E5's under measure "fit".
    fn keyed(&self) -> BTreeMap<(String, String, &'static str), Verdict> {
        let mut out = BTreeMap::new();
        for (ei, e) in self.teams.iter().enumerate() {
            for (ci, c) in e.cells.iter().enumerate() {
                for (m, name) in [(0, "Total"), (1, "completion")] {
                    out.insert((e.p.id.to_string(), c.cell_text(), name), self.verdict(ei, ci, m));
                }
            }
        }
        for e in &self.e5 {
            out.insert(("E5".to_string(), e.cell_text(), "fit"), e.verdict);
        }
        out
    }
}

/// One verdict that differs between two seed counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Flip {
    pub experiment: String,
    pub cell: String,
    pub measure: &'static str,
    pub fewer: Verdict,
    pub more: Verdict,
}

/// The verdicts of `fewer` that `more` (the same report on more seeds)
/// changes, and how many verdicts were compared.
pub fn flips(fewer: &Family, more: &Family) -> (Vec<Flip>, usize) {
    let a = fewer.keyed();
    let b = more.keyed();
    let mut out = Vec::new();
    for (k, vb) in &b {
        let va = a.get(k).copied().unwrap_or(Verdict::Inconclusive);
        if va != *vb {
            out.push(Flip {
                experiment: k.0.clone(),
                cell: k.1.clone(),
                measure: k.2,
                fewer: va,
                more: *vb,
            });
        }
    }
    (out, b.len())
}

/// The report's verdicts: every test at all the seeds, at the first half
/// of them, and the verdicts the stability rule lets stand.
pub struct Judged {
    pub full: Family,
    /// The same tests on replicates 1..=half_reps (None below 4 seeds).
    pub half: Option<Family>,
    pub max_rep: u64,
    pub half_reps: u64,
}

impl Judged {
    /// The settled verdict of experiment `e` (E1-E4) in `cell`.
    pub fn verdict(&self, e: usize, cell: usize, measure: usize) -> Verdict {
        let half = self.half.as_ref().and_then(|h| {
            (h.teams.len() == self.full.teams.len() && cell < h.teams[e].cells.len())
                .then(|| h.verdict(e, cell, measure))
        });
        settle(self.full.verdict(e, cell, measure), half)
    }

    /// The settled E5 verdict of cell `i` (of `full.e5`).
    pub fn e5_verdict(&self, i: usize) -> Verdict {
        let f = &self.full.e5[i];
        let half = self
            .half
            .as_ref()
            .and_then(|h| h.e5.iter().find(|x| x.labels == f.labels))
            .map(|x| x.verdict);
        settle(f.verdict, half)
    }

    pub fn p_holm(&self, e: usize, cell: usize, measure: usize) -> f64 {
        self.full.p_holm(e, cell, measure)
    }

    /// The factor that decides the settled verdicts of experiment `e` on
    /// measure `m` over its cells.
    pub fn decider(&self, e: usize, m: usize) -> Option<Decider> {
        let ex = &self.full.teams[e];
        let cells: Vec<(&[(String, String)], Verdict)> = (0..ex.cells.len())
            .map(|c| (ex.cells[c].labels.as_slice(), self.verdict(e, c, m)))
            .collect();
        deciding_factor(&cells)
    }
}
