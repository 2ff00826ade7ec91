//! Verdicts: the comparison of two teams run on common seeds (the lab's
//! paired policy, [`crate::analysis::paired`]), the verdict a Holm-adjusted
//! p of its time test gives, the stability rule (a
//! verdict stands only when the first half of the seeds gives it too) and
//! the factor that decides a verdict. A leaf of the thesis study: the
//! analyses of E1-E4 and E5 use it, [`super::family`] gathers them.

use super::cells::FACTORS;
use crate::analysis::fmt::LEVEL;
use crate::analysis::paired::{self, Better, Obs, Paired, Side};
use crate::analysis::stats;

/// What our runs say about one of the dissertation's conclusions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Supported,
    Contradicted,
    Inconclusive,
    /// Supported, contradicted or not resolved on the first seed set, but
    /// not the same on the second, disjoint one: the report does not count
    /// it either way.
    Unstable,
}

impl Verdict {
    /// The verdict's name.
    pub fn plain(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "not resolved",
            Verdict::Unstable => "unstable",
        }
    }
}

/// "a is faster than b", tested on pairs of runs that share a seed by the
/// lab's paired policy ([`paired`]): a finishing test and a time test.
#[derive(Clone, Debug)]
pub struct PairedTest {
    pub cmp: Paired,
    /// Kaplan-Meier medians with their intervals at [`LEVEL`] (meaningful
    /// with censoring).
    pub km_a: (f64, f64, f64),
    pub km_b: (f64, f64, f64),
}

impl PairedTest {
    /// The raw p of the time test, the one the dissertation's claims
    /// ("a is faster") are judged on.
    pub fn p(&self) -> f64 {
        self.cmp.time.p()
    }
}

fn km(obs: &[Obs]) -> (f64, f64, f64) {
    let k = stats::kaplan_meier(obs);
    let (lo, hi) = k.median_ci(LEVEL);
    (k.median(), lo, hi)
}

/// Pairs `a` and `b` by replicate and tests "a faster".
pub fn paired_test(a: &[Obs], b: &[Obs]) -> PairedTest {
    let cmp = paired::compare(a, b, Better::Lower);
    let in_pairs = |x: &[Obs], y: &[Obs]| -> Vec<Obs> {
        x.iter()
            .filter(|o| y.iter().any(|p| p.rep == o.rep))
            .copied()
            .collect()
    };
    PairedTest {
        cmp,
        km_a: km(&in_pairs(a, b)),
        km_b: km(&in_pairs(b, a)),
    }
}

/// The verdict on "a faster" from the time test's Holm-adjusted p.
pub fn verdict_of(t: &PairedTest, p_holm: f64) -> Verdict {
    match t.cmp.time_verdict(p_holm) {
        Side::A => Verdict::Supported,
        Side::B => Verdict::Contradicted,
        Side::Neither => Verdict::Inconclusive,
    }
}

/// The stability rule: a verdict stands only when the second, disjoint
/// seed set gives the same one; otherwise it is [`Verdict::Unstable`].
pub fn settle(full: Verdict, half: Option<Verdict>) -> Verdict {
    match half {
        Some(h) if h != full => Verdict::Unstable,
        _ => full,
    }
}

/// Which factor's level best predicts a verdict: for each factor, the share
/// of cells supported at each of its levels; the factor with the largest
/// gap decides.
pub struct Decider {
    pub factor: &'static str,
    /// (level, cells supported, cells).
    pub levels: Vec<(String, usize, usize)>,
}

/// The deciding factor over cells given as (factor labels, verdict).
pub fn deciding_factor(cells: &[(&[(String, String)], Verdict)]) -> Option<Decider> {
    let mut best: Option<(f64, Decider)> = None;
    for factor in FACTORS {
        let mut levels: Vec<(String, usize, usize)> = Vec::new();
        for (labels, v) in cells {
            let l = labels
                .iter()
                .find(|(k, _)| k == factor)
                .map_or("", |(_, v)| v.as_str())
                .to_string();
            let sup = usize::from(*v == Verdict::Supported);
            match levels.iter_mut().find(|x| x.0 == l) {
                Some(x) => {
                    x.1 += sup;
                    x.2 += 1;
                }
                None => levels.push((l, sup, 1)),
            }
        }
        if levels.len() < 2 {
            continue;
        }
        let shares: Vec<f64> = levels.iter().map(|(_, s, n)| *s as f64 / *n as f64).collect();
        let gap =
            shares.iter().cloned().fold(f64::MIN, f64::max) - shares.iter().cloned().fold(f64::MAX, f64::min);
        if gap > 0.0 && best.as_ref().is_none_or(|b| gap > b.0) {
            best = Some((gap, Decider { factor, levels }));
        }
    }
    best.map(|b| b.1)
}
