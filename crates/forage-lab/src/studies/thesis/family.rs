//! Every test of one seed set, with Holm's adjustment in the plan's two
//! families (the headline cell's tests; every test of the factor tables);
//! the verdicts on the two disjoint seed sets; the verdicts that differ
//! between them.

use super::cells::Labelled;
use super::e5::E5;
use super::teams::Experiment;
use super::verdict::{deciding_factor, settle, verdict_of, Decider, Verdict};
use crate::analysis::paired::Side;
use crate::analysis::stats;
use std::collections::BTreeMap;

/// The measure index of a cell's finishing test in [`Family::p_holm`].
pub const FINISHING: usize = 2;

/// Every test of one seed set, with Holm's adjustment in each family.
pub struct Family {
    pub teams: Vec<Experiment>,
    /// E5 per factor cell, in plan order.
    pub e5: Vec<E5>,
    /// Adjusted p by (experiment, cell, measure) over every test (the
    /// factor tables' family): measure 0 = Total's time test, 1 =
    /// completion's, [`FINISHING`] = the finishing test (one per cell:
    /// Total and completion share which runs finished).
    holm: BTreeMap<(usize, usize, usize), f64>,
    /// How many tests that correction covered.
    pub m: usize,
    /// Adjusted p by (experiment, measure) over the headline cell's tests
    /// only (the headline family), and how many.
    headline_holm: BTreeMap<(usize, usize), f64>,
    pub headline_m: usize,
    /// The headline cell's labels.
    pub headline: Vec<(String, String)>,
}

impl Family {
    pub fn new(teams: Vec<Experiment>, e5: Vec<E5>, headline: &[(String, String)]) -> Family {
        let mut hk = Vec::new();
        let mut hp = Vec::new();
        for (ei, e) in teams.iter().enumerate() {
            if let Some(c) = e.index_of(headline) {
                let c = &e.cells[c];
                for (mi, t) in [&c.total, &c.completion].into_iter().enumerate() {
                    hk.push((ei, mi));
                    hp.push(t.p());
                }
                hk.push((ei, FINISHING));
                hp.push(c.completion.cmp.finishing.p);
            }
        }
        let headline_m = hp.iter().filter(|p| !p.is_nan()).count();
        let headline_holm = hk.into_iter().zip(stats::holm(&hp)).collect();
        let mut keys = Vec::new();
        let mut ps = Vec::new();
        for (ei, e) in teams.iter().enumerate() {
            for (ci, c) in e.cells.iter().enumerate() {
                for (mi, t) in [&c.total, &c.completion].into_iter().enumerate() {
                    keys.push((ei, ci, mi));
                    ps.push(t.p());
                }
                keys.push((ei, ci, FINISHING));
                ps.push(c.completion.cmp.finishing.p);
            }
        }
        let adj = stats::holm(&ps);
        let m = ps.iter().filter(|p| !p.is_nan()).count();
        Family {
            teams,
            e5,
            holm: keys.into_iter().zip(adj).collect(),
            m,
            headline_holm,
            headline_m,
            headline: headline.to_vec(),
        }
    }

    /// The headline family's adjusted p of experiment `e` on a measure.
    pub fn p_headline(&self, e: usize, measure: usize) -> f64 {
        self.headline_holm.get(&(e, measure)).copied().unwrap_or(f64::NAN)
    }

    /// The headline verdict of experiment `e` on a measure (headline family).
    pub fn headline_verdict(&self, e: usize, measure: usize) -> Verdict {
        let Some(ci) = self.teams[e].index_of(&self.headline) else {
            return Verdict::Inconclusive;
        };
        let c = &self.teams[e].cells[ci];
        let t = if measure == 0 { &c.total } else { &c.completion };
        verdict_of(t, self.p_headline(e, measure))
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

    /// Which team of experiment `e` finishes more runs in the headline
    /// cell, by the headline family.
    pub fn headline_finishing(&self, e: usize) -> Side {
        let Some(ci) = self.teams[e].index_of(&self.headline) else {
            return Side::Neither;
        };
        self.teams[e].cells[ci]
            .completion
            .cmp
            .finishing_verdict(self.p_headline(e, FINISHING))
    }

    /// Which team of experiment `e` finishes more runs in `cell` (the
    /// first of its comparison: the dissertation's faster team), if either
    /// does significantly.
    pub fn finishing(&self, e: usize, cell: usize) -> Side {
        let c = &self.teams[e].cells[cell];
        c.completion
            .cmp
            .finishing_verdict(self.p_holm(e, cell, FINISHING))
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

/// The report's verdicts: every test on the two disjoint seed sets, and
/// the verdicts the stability rule lets stand.
pub struct Judged {
    /// Set A: replicates `a_reps` (the verdicts shown).
    pub full: Family,
    /// Set B: the replication on `b_reps` (None when the folder has no
    /// second set).
    pub half: Option<Family>,
    /// (first, last) replicate of each set, for E1-E4 and E5.
    pub a_reps: (u64, u64),
    pub b_reps: Option<(u64, u64)>,
    pub a_e5: (u64, u64),
    pub b_e5: Option<(u64, u64)>,
}

impl Judged {
    /// The settled verdict of experiment `e` (E1-E4) in `cell` (factor
    /// family).
    pub fn verdict(&self, e: usize, cell: usize, measure: usize) -> Verdict {
        let half = self.half.as_ref().and_then(|h| {
            let labels = &self.full.teams[e].cells[cell].labels;
            let he = h.teams.iter().position(|x| x.p.id == self.full.teams[e].p.id)?;
            let hc = h.teams[he].index_of(labels)?;
            Some(h.verdict(he, hc, measure))
        });
        settle(self.full.verdict(e, cell, measure), half)
    }

    /// The settled headline verdict of experiment `e` (headline family).
    pub fn headline_verdict(&self, e: usize, measure: usize) -> Verdict {
        let half = self.half.as_ref().and_then(|h| {
            let he = h.teams.iter().position(|x| x.p.id == self.full.teams[e].p.id)?;
            Some(h.headline_verdict(he, measure))
        });
        settle(self.full.headline_verdict(e, measure), half)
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
