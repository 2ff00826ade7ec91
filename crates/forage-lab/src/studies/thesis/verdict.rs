//! Verdicts: the paired, censoring-aware comparison of two teams run on
//! common seeds, the verdict a Holm-adjusted p gives, the stability rule (a
//! verdict stands only when the first half of the seeds gives it too) and
//! the factor that decides a verdict. A leaf of the thesis study: the
//! analyses of E1-E4 and E5 use it, [`super::family`] gathers them.

use super::cells::FACTORS;
use crate::analysis::fmt::{ALPHA, LEVEL};
use crate::analysis::stats::{self, Obs};
use std::collections::BTreeMap;

/// What our runs say about one of the dissertation's conclusions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Supported,
    Contradicted,
    Inconclusive,
    /// Supported, contradicted or not resolved at all the seeds, but not
    /// the same at the first half of them: the report does not count it
    /// either way.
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

/// "a is faster than b", tested on pairs of runs that share a seed.
#[derive(Clone, Debug)]
pub struct PairedTest {
    pub pairs: usize,
    /// Runs of each side that did not deliver every puck (censored).
    pub unfinished_a: usize,
    pub unfinished_b: usize,
    /// The paired t-test over the pairs where both finished: the mean
    /// difference a - b and its interval.
    pub t: stats::PairedT,
    /// Wilcoxon's signed-rank test (when every run finished).
    pub wilcoxon: Option<stats::Wilcoxon>,
    /// The censoring-aware sign test (always computed).
    pub sign: stats::SignTest,
    /// The test the verdict uses and its raw p: Wilcoxon when every run
    /// finished, the sign test otherwise.
    pub method: &'static str,
    pub p: f64,
    /// Whether the verdict test's direction is "a faster".
    pub a_faster: bool,
    /// Kaplan-Meier medians with 95% intervals (meaningful with censoring).
    pub km_a: (f64, f64, f64),
    pub km_b: (f64, f64, f64),
}

fn km(obs: &[Obs]) -> (f64, f64, f64) {
    let k = stats::kaplan_meier(obs);
    let (lo, hi) = k.median_ci(LEVEL);
    (k.median(), lo, hi)
}

/// Pairs `a` and `b` by replicate and tests "a faster".
pub fn paired_test(a: &[(u64, Obs)], b: &[(u64, Obs)]) -> PairedTest {
    let bm: BTreeMap<u64, Obs> = b.iter().copied().collect();
    let pairs: Vec<(Obs, Obs)> = a
        .iter()
        .filter_map(|(r, x)| bm.get(r).map(|y| (*x, *y)))
        .collect();
    let (pa, pb): (Vec<Obs>, Vec<Obs>) = pairs.iter().copied().unzip();
    let both: Vec<(f64, f64)> = pairs
        .iter()
        .filter(|(x, y)| x.finished && y.finished)
        .map(|(x, y)| (x.time, y.time))
        .collect();
    let (fa, fb): (Vec<f64>, Vec<f64>) = both.iter().copied().unzip();
    let censored = both.len() < pairs.len();
    let t = stats::paired_t(&fa, &fb);
    let sign = stats::paired_sign_test(&pa, &pb);
    let (wilcoxon, method, p, a_faster) = if censored {
        (
            None,
            "paired sign test (censoring-aware)",
            sign.p,
            sign.a_faster > sign.b_faster,
        )
    } else {
        let w = stats::wilcoxon(&fa, &fb);
        let n = w.n as f64;
        let a_faster = w.w_plus < n * (n + 1.0) / 4.0;
        let p = w.p;
        (Some(w), "Wilcoxon signed-rank", p, a_faster)
    };
    PairedTest {
        pairs: pairs.len(),
        unfinished_a: pa.iter().filter(|o| !o.finished).count(),
        unfinished_b: pb.iter().filter(|o| !o.finished).count(),
        t,
        wilcoxon,
        sign,
        method,
        p,
        a_faster,
        km_a: km(&pa),
        km_b: km(&pb),
    }
}

/// The verdict on "a faster" from a Holm-adjusted p.
pub fn verdict_of(t: &PairedTest, p_holm: f64) -> Verdict {
    if p_holm.is_nan() || p_holm >= ALPHA {
        Verdict::Inconclusive
    } else if t.a_faster {
        Verdict::Supported
    } else {
        Verdict::Contradicted
    }
}

/// The stability rule: a verdict stands only when the first half of the
/// seeds gives the same one; otherwise it is [`Verdict::Unstable`].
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
