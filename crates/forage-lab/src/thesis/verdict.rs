//! Shared verdict machinery: the paired, censoring-aware comparison of two
//! teams run on common seeds, Holm's correction across every test of the
//! report, the summary table and the stability check.

use super::e5::E5;
use super::table::pfmt;
use super::teams::Experiment;
use crate::stats::{self, Obs};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// What our runs say about one of the dissertation's conclusions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Supported,
    Contradicted,
    Inconclusive,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Supported => "**supported**",
            Verdict::Contradicted => "**contradicted**",
            Verdict::Inconclusive => "**not resolved**",
        }
    }

    pub fn plain(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "not resolved",
        }
    }
}

/// One line per conclusion, for the summary and the CLI.
pub struct Finding {
    pub claim: String,
    pub verdict: Verdict,
    pub evidence: String,
}

/// The family-wise level of every test.
pub const ALPHA: f64 = 0.05;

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
    let (lo, hi) = k.median_ci(0.95);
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

/// Every test of one report, with Holm's adjustment across all of them.
pub struct Family {
    pub teams: Vec<Experiment>,
    pub e5: Option<E5>,
    /// Adjusted p by (experiment, cell, measure): measure 0 = Total, 1 = completion.
    holm: BTreeMap<(usize, usize, usize), f64>,
    /// How many tests the correction covered.
    pub m: usize,
}

impl Family {
    pub fn new(teams: Vec<Experiment>, e5: Option<E5>) -> Family {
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

    /// The verdict of experiment `e` in cell `cell` on a measure.
    pub fn verdict(&self, e: usize, cell: usize, measure: usize) -> Verdict {
        let c = &self.teams[e].cells[cell];
        let t = if measure == 0 { &c.total } else { &c.completion };
        verdict_of(t, self.p_holm(e, cell, measure))
    }
}

/// The summary: the dissertation's conclusions in the reproduction's cell,
/// how many factor cells agree, and the deciding factor.
pub fn summary(full: &Family, half: Option<&Family>, max_rep: u64, half_reps: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Summary: the dissertation's conclusions\n");
    let _ = writeln!(
        s,
        "Verdicts in the reproduction's cell (layout `{}`, sensing {} m, stop rule `{}`, claims `{}`: see \"Rules and choices\"), paired tests with Holm's correction across the report's {} tests, {} seeds per configuration. \"Cells\" counts the factor cells (of {}) in which the conclusion is supported on Total.\n",
        super::MAIN.layout.name(),
        super::MAIN.sensing,
        super::MAIN.stop.name(),
        super::MAIN.claims,
        full.m,
        max_rep,
        full.teams.first().map_or(0, |e| e.cells.len())
    );
    let _ = writeln!(s, "| | Conclusion | On Total | On completion time | Cells supported (Total) | Decided by | Stable (seeds {half_reps} vs {max_rep}) |");
    let _ = writeln!(s, "|---|---|---|---|---:|---|---|");
    for (ei, e) in full.teams.iter().enumerate() {
        let Some(mi) = e.main_index() else { continue };
        let vt = full.verdict(ei, mi, 0);
        let vc = full.verdict(ei, mi, 1);
        let n_sup = (0..e.cells.len())
            .filter(|&c| full.verdict(ei, c, 0) == Verdict::Supported)
            .count();
        let dec = super::teams::deciding_factor(full, ei, 0);
        let stable = match half {
            Some(h) if h.teams.len() == full.teams.len() => {
                let same = (0..e.cells.len()).all(|c| {
                    (0..2)
                        .all(|m| c < h.teams[ei].cells.len() && h.verdict(ei, c, m) == full.verdict(ei, c, m))
                });
                if same {
                    "yes".to_string()
                } else {
                    let flips = (0..e.cells.len())
                        .flat_map(|c| (0..2).map(move |m| (c, m)))
                        .filter(|&(c, m)| {
                            c >= h.teams[ei].cells.len() || h.verdict(ei, c, m) != full.verdict(ei, c, m)
                        })
                        .count();
                    format!("no ({flips} of {} verdicts flip)", 2 * e.cells.len())
                }
            }
            _ => "—".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} (p = {}) | {} (p = {}) | {n_sup}/{} | {} | {stable} |",
            e.p.id,
            e.claim(),
            vt.word(),
            pfmt(full.p_holm(ei, mi, 0)),
            vc.word(),
            pfmt(full.p_holm(ei, mi, 1)),
            e.cells.len(),
            dec.map_or("—".to_string(), |d| d.text()),
        );
    }
    if let Some(e5) = &full.e5 {
        let stable = match half.and_then(|h| h.e5.as_ref()) {
            Some(h) if h.verdict == e5.verdict => "yes".to_string(),
            Some(h) => format!("no ({} at {half_reps} seeds)", h.verdict.plain()),
            None => "—".to_string(),
        };
        let _ = writeln!(
            s,
            "| E5 | an interior optimum team size (6 of 3-8) | {} | {} | — | — | {stable} |",
            e5.verdict_text_total(),
            e5.verdict_text(),
        );
    }
    let _ = writeln!(
        s,
        "\n*supported*: the difference has the dissertation's sign and Holm-adjusted p < {ALPHA}; *contradicted*: the opposite sign with adjusted p < {ALPHA}; *not resolved*: adjusted p >= {ALPHA}. For E5, *supported* needs the bootstrap 95% interval of the fitted optimum N_opt to lie strictly inside the range of team sizes run.\n"
    );
    s
}

/// The stability check: every verdict at the first half of the seeds and
/// at all of them.
pub fn stability(full: &Family, half: Option<&Family>, max_rep: u64, half_reps: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Stability: {half_reps} seeds against {max_rep}\n");
    let Some(h) = half else {
        let _ = writeln!(s, "Too few seeds for the check (it needs at least 4).\n");
        return s;
    };
    let (mut same, mut total) = (0, 0);
    let mut flips = Vec::new();
    for (ei, e) in full.teams.iter().enumerate() {
        for (ci, c) in e.cells.iter().enumerate() {
            for m in 0..2 {
                total += 1;
                let a = h
                    .teams
                    .get(ei)
                    .and_then(|x| x.cells.get(ci))
                    .map(|_| h.verdict(ei, ci, m));
                let b = full.verdict(ei, ci, m);
                if a == Some(b) {
                    same += 1;
                } else {
                    flips.push(format!(
                        "{} {} ({}): {} at {half_reps} seeds, {} at {max_rep}",
                        e.p.id,
                        c.cell_text(),
                        if m == 0 { "Total" } else { "completion" },
                        a.map_or("—", |v| v.plain()),
                        b.plain()
                    ));
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "Each verdict of the report recomputed from replicates 1-{half_reps} only (Holm's correction again across the same tests): {same} of {total} E1-E4 verdicts are the same at {half_reps} and {max_rep} seeds.\n"
    );
    for f in &flips {
        let _ = writeln!(s, "- {f}");
    }
    if !flips.is_empty() {
        let _ = writeln!(s);
    }
    if let (Some(a), Some(b)) = (h.e5.as_ref(), full.e5.as_ref()) {
        let _ = writeln!(
            s,
            "E5: {} at {half_reps} seeds, {} at {max_rep}.\n",
            a.verdict_text(),
            b.verdict_text()
        );
    }
    s
}
