//! The one policy for comparing two arms run on common seeds (replicate r
//! of arm a and replicate r of arm b saw the same world), used by every
//! study: `forage compare`, the strategies experiment, the Lerman
//! experiment's comparisons and the thesis verdicts.
//!
//! Every comparison gives two verdicts, each from its own test, because a
//! run that stalls is a failure, not a slow run:
//!
//! - **finishing**: whether one arm finishes (delivers every puck) in more
//!   runs than the other. Only the pairs where exactly one arm finished
//!   carry information; McNemar's exact test is the two-sided binomial test
//!   of "a alone finished" among those discordant pairs at probability 1/2.
//!   No discordant pair: no test (p is NaN, and the verdict says both arms
//!   finished the same runs).
//! - **time**: whether one arm is faster (or, for a throughput, delivers
//!   more), on the pairs where both finished: the Wilcoxon signed-rank test
//!   of the paired differences (exact for small samples, chosen as SciPy's
//!   `wilcoxon` does, see [`stats::wilcoxon`]), with the mean difference
//!   and its t-based interval at [`LEVEL`] on the same pairs. A time verdict
//!   never comes from the stall counts: a run that did not finish has no
//!   time to compare. When few pairs both finished, the time verdict rests
//!   on few pairs and [`Paired::stalls_in_words`] says so.
//!
//! Measures that cannot be censored (a throughput, a spread) have every run
//! finished: their finishing test does not exist and the time test is the
//! whole comparison. A study gathers the p-values of every comparison it
//! reports into one family and corrects them with Holm's method
//! ([`stats::holm`]); the verdicts read the corrected p at [`ALPHA`].

pub use super::stats::Obs;

use super::fmt::{ALPHA, LEVEL};
use super::stats::{self, PairedT, Wilcoxon};
use std::collections::BTreeMap;

/// Which direction of a measure is better.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// A time: lower is better.
    Lower,
    /// A throughput: higher is better.
    Higher,
}

/// Which arm a verdict favours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    A,
    B,
    /// No significant difference (or no test).
    Neither,
}

/// The finishing half of a comparison: who finished in each pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finishing {
    /// Pairs where only a finished / only b finished (the discordant pairs).
    pub only_a: usize,
    pub only_b: usize,
    /// Pairs where both finished / neither did.
    pub both: usize,
    pub neither: usize,
    /// McNemar's exact two-sided p; NaN when no pair is discordant.
    pub p: f64,
}

/// The time half of a comparison, on the pairs where both arms finished.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Time {
    /// Pairs where both finished.
    pub n: usize,
    /// Pairs where a was better / b was better / they were equal.
    pub a_better: usize,
    pub b_better: usize,
    pub ties: usize,
    /// The mean of a - b and its t interval at [`LEVEL`].
    pub t: PairedT,
    /// The Wilcoxon signed-rank test of a - b; its p is the time test's.
    pub wilcoxon: Wilcoxon,
}

impl Time {
    /// The raw p of the time test (NaN when no pair of finished runs differs).
    pub fn p(&self) -> f64 {
        self.wilcoxon.p
    }
}

/// Two arms compared on their common replicates (see the module's policy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paired {
    /// Replicates both arms ran.
    pub pairs: usize,
    pub better: Better,
    /// Runs of a / of b among the pairs that did not finish.
    pub unfinished_a: usize,
    pub unfinished_b: usize,
    pub finishing: Finishing,
    pub time: Time,
}

/// Pairs `a` and `b` by replicate (replicates only one arm ran are left
/// out) and compares them by the policy.
pub fn compare(a: &[Obs], b: &[Obs], better: Better) -> Paired {
    let bm: BTreeMap<u64, &Obs> = b.iter().map(|o| (o.rep, o)).collect();
    let pairs: Vec<(&Obs, &Obs)> = a.iter().filter_map(|x| bm.get(&x.rep).map(|y| (x, *y))).collect();
    let count = |f: &dyn Fn(&Obs, &Obs) -> bool| pairs.iter().filter(|(x, y)| f(x, y)).count();
    let only_a = count(&|x, y| x.finished && !y.finished);
    let only_b = count(&|x, y| !x.finished && y.finished);
    let finishing = Finishing {
        only_a,
        only_b,
        both: count(&|x, y| x.finished && y.finished),
        neither: count(&|x, y| !x.finished && !y.finished),
        p: if only_a + only_b == 0 {
            f64::NAN
        } else {
            stats::sign_test_p(only_a, only_a + only_b)
        },
    };
    let (fa, fb): (Vec<f64>, Vec<f64>) = pairs
        .iter()
        .filter(|(x, y)| x.finished && y.finished)
        .map(|(x, y)| (x.value, y.value))
        .unzip();
    let a_wins = |x: f64, y: f64| match better {
        Better::Lower => x < y,
        Better::Higher => x > y,
    };
    let a_better = fa.iter().zip(&fb).filter(|(x, y)| a_wins(**x, **y)).count();
    let b_better = fa.iter().zip(&fb).filter(|(x, y)| a_wins(**y, **x)).count();
    let time = Time {
        n: fa.len(),
        a_better,
        b_better,
        ties: fa.len() - a_better - b_better,
        t: stats::paired_t(&fa, &fb, LEVEL),
        wilcoxon: stats::wilcoxon(&fa, &fb),
    };
    Paired {
        pairs: pairs.len(),
        better,
        unfinished_a: pairs.iter().filter(|(x, _)| !x.finished).count(),
        unfinished_b: pairs.iter().filter(|(_, y)| !y.finished).count(),
        finishing,
        time,
    }
}

fn side(p_holm: f64, a_ahead: bool, b_ahead: bool) -> Side {
    if p_holm.is_nan() || p_holm >= ALPHA {
        Side::Neither
    } else if a_ahead {
        Side::A
    } else if b_ahead {
        Side::B
    } else {
        Side::Neither
    }
}

impl Paired {
    /// Whether a is ahead on time: the signed ranks lean its way (W+ below
    /// its expectation n(n+1)/4 for a time, above it for a throughput).
    pub fn a_ahead_on_time(&self) -> bool {
        let w = &self.time.wilcoxon;
        let half = (w.n * (w.n + 1)) as f64 / 4.0;
        w.n > 0
            && match self.better {
                Better::Lower => w.w_plus < half,
                Better::Higher => w.w_plus > half,
            }
    }

    fn b_ahead_on_time(&self) -> bool {
        let w = &self.time.wilcoxon;
        let half = (w.n * (w.n + 1)) as f64 / 4.0;
        w.n > 0
            && match self.better {
                Better::Lower => w.w_plus > half,
                Better::Higher => w.w_plus < half,
            }
    }

    /// The finishing verdict from its Holm-adjusted p.
    pub fn finishing_verdict(&self, p_holm: f64) -> Side {
        let f = &self.finishing;
        side(p_holm, f.only_a > f.only_b, f.only_b > f.only_a)
    }

    /// The time verdict from its Holm-adjusted p.
    pub fn time_verdict(&self, p_holm: f64) -> Side {
        side(p_holm, self.a_ahead_on_time(), self.b_ahead_on_time())
    }

    /// The same comparison seen from b.
    pub fn swapped(&self) -> Paired {
        let f = &self.finishing;
        let t = &self.time;
        let mut w = t.wilcoxon;
        w.w_plus = (w.n * (w.n + 1)) as f64 / 2.0 - w.w_plus;
        w.z = -w.z;
        Paired {
            unfinished_a: self.unfinished_b,
            unfinished_b: self.unfinished_a,
            finishing: Finishing {
                only_a: f.only_b,
                only_b: f.only_a,
                ..*f
            },
            time: Time {
                a_better: t.b_better,
                b_better: t.a_better,
                t: PairedT {
                    diff: -t.t.diff,
                    t: -t.t.t,
                    ci_lo: -t.t.ci_hi,
                    ci_hi: -t.t.ci_lo,
                    ..t.t
                },
                wilcoxon: w,
                ..*t
            },
            ..*self
        }
    }

    /// A sentence when an arm failed to finish in most of the pairs (more
    /// than half): the time verdict then rests on the few pairs where both
    /// finished, and a reader should see that beside it. None otherwise.
    pub fn stalls_in_words(&self, a: &str, b: &str) -> Option<String> {
        let n = self.pairs;
        let most = |k: usize| 2 * k > n;
        let who: Vec<String> = [(a, self.unfinished_a), (b, self.unfinished_b)]
            .iter()
            .filter(|(_, k)| most(*k))
            .map(|(name, k)| format!("{name} did not finish {k} of {n} runs"))
            .collect();
        if who.is_empty() {
            return None;
        }
        let on = match self.time.n {
            0 => "no pair where both finished, so time is not compared".to_string(),
            1 => "time is compared on the 1 pair where both finished".to_string(),
            k => format!("time is compared on the {k} pairs where both finished"),
        };
        Some(format!("{}; {on}", who.join(" and ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(xs: &[(f64, bool)]) -> Vec<Obs> {
        xs.iter()
            .enumerate()
            .map(|(i, &(value, finished))| Obs {
                rep: i as u64 + 1,
                value,
                finished,
            })
            .collect()
    }

    /// Issue 19's "failure apart from speed": a built cell where team a
    /// stalls in 8 of 12 runs and is faster in the other 4. The time
    /// verdict follows the finished pairs (a faster), the finishing verdict
    /// follows the stalls (b finishes more).
    ///
    /// Reference values, computed independently with SciPy 1.17 in a
    /// venv (numpy 2):
    /// - McNemar's exact test on the discordant pairs (8 where only b
    ///   finished, 0 where only a did):
    ///   `scipy.stats.binomtest(0, 8, 0.5).pvalue` = 0.0078125, equal to the
    ///   textbook `2 * scipy.stats.binom.cdf(0, 8, 0.5)`;
    /// - Wilcoxon on the 4 pairs where both finished, differences a - b =
    ///   (-20, -35, -12, -41): `scipy.stats.wilcoxon([100, 90, 110, 95],
    ///   [120, 125, 122, 136])` -> statistic 0, p = 0.125 (exact);
    /// - `r = scipy.stats.ttest_rel(...)` on the same pairs: mean -27,
    ///   p = 0.027155580213027324, `r.confidence_interval()` (its default
    ///   level, the lab's) = (-48.22956475360763, -5.770435246392367).
    #[test]
    fn stalls_are_judged_apart_from_speed() {
        let mut a = vec![(100.0, true), (90.0, true), (110.0, true), (95.0, true)];
        let mut b = vec![(120.0, true), (125.0, true), (122.0, true), (136.0, true)];
        for k in 0..8 {
            // a stalls early (censored at its stall time), b finishes late.
            a.push((40.0 + k as f64, false));
            b.push((150.0 + k as f64, true));
        }
        let c = compare(&arm(&a), &arm(&b), Better::Lower);
        assert_eq!(c.pairs, 12);
        assert_eq!((c.unfinished_a, c.unfinished_b), (8, 0));
        let f = c.finishing;
        assert_eq!((f.only_a, f.only_b, f.both, f.neither), (0, 8, 4, 0));
        assert!((f.p - 0.0078125).abs() < 1e-15, "{}", f.p);
        let t = c.time;
        assert_eq!((t.n, t.a_better, t.b_better, t.ties), (4, 4, 0, 0));
        assert!((t.p() - 0.125).abs() < 1e-15, "{}", t.p());
        assert_eq!(t.wilcoxon.statistic, 0.0);
        assert!((t.t.diff + 27.0).abs() < 1e-12);
        assert!((t.t.p - 0.027155580213027324).abs() < 1e-12, "{}", t.t.p);
        assert!((t.t.ci_lo + 48.22956475360763).abs() < 1e-9, "{}", t.t.ci_lo);
        assert!((t.t.ci_hi + 5.770435246392367).abs() < 1e-9, "{}", t.t.ci_hi);
        // Verdicts at raw p: finishing for b; time leans a, but the exact
        // Wilcoxon p of 4 pairs is at least 0.125, and the stalls do not
        // turn it into a time verdict either way (the paired t would have
        // said p = 0.027: the policy's test is the signed-rank one).
        assert_eq!(c.finishing_verdict(f.p), Side::B);
        assert!(c.a_ahead_on_time());
        assert_eq!(c.time_verdict(t.p()), Side::Neither);
        let words = c.stalls_in_words("alliance", "max_priority").unwrap();
        assert_eq!(
            words,
            "alliance did not finish 8 of 12 runs; time is compared on the 4 pairs where both finished"
        );
    }

    /// The same cell with more finished pairs: now the time verdict is
    /// significant and goes to a while the finishing verdict goes to b.
    /// a stalls in 9 of 16 runs and is faster in the 7 others.
    ///
    /// SciPy 1.17: `wilcoxon(a7, b7)` for the 7 both-finished pairs below
    /// (all differences negative, distinct) -> statistic 0,
    /// p = 0.015625 = 2 / 2^7 (exact); `binomtest(0, 9).pvalue` =
    /// 0.00390625.
    #[test]
    fn a_stalling_team_can_win_on_time_and_lose_on_finishing() {
        let fast = [100.0, 101.0, 97.0, 105.0, 99.0, 103.0, 98.0];
        let slow = [110.0, 113.0, 111.0, 121.0, 116.0, 122.0, 118.0];
        let mut a: Vec<(f64, bool)> = fast.iter().map(|&x| (x, true)).collect();
        let mut b: Vec<(f64, bool)> = slow.iter().map(|&x| (x, true)).collect();
        for k in 0..9 {
            a.push((30.0 + k as f64, false));
            b.push((140.0, true));
        }
        let c = compare(&arm(&a), &arm(&b), Better::Lower);
        assert!((c.finishing.p - 0.00390625).abs() < 1e-15);
        assert!((c.time.p() - 0.015625).abs() < 1e-15);
        assert_eq!(c.finishing_verdict(c.finishing.p), Side::B);
        assert_eq!(c.time_verdict(c.time.p()), Side::A);
        // From b's side the verdicts swap and the p-values stay.
        let s = c.swapped();
        assert_eq!(s.finishing_verdict(c.finishing.p), Side::A);
        assert_eq!(s.time_verdict(c.time.p()), Side::B);
        let back = compare(&arm(&b), &arm(&a), Better::Lower);
        assert_eq!(back.finishing, s.finishing); // p is a number here: == holds
        assert_eq!(
            (back.time.a_better, back.time.b_better),
            (s.time.a_better, s.time.b_better)
        );
        assert!((back.time.t.diff - s.time.t.diff).abs() < 1e-12);
        assert!((back.time.wilcoxon.w_plus - s.time.wilcoxon.w_plus).abs() < 1e-12);
    }

    /// Every run finished: no finishing test; for a throughput higher is
    /// better; replicates one arm lacks are not paired.
    #[test]
    fn without_censoring_only_time_is_tested() {
        let hi = arm(&[(5.0, true), (6.0, true), (7.0, true)]);
        let lo = arm(&[(4.0, true), (4.5, true), (6.0, true)]);
        let c = compare(&hi, &lo, Better::Higher);
        assert!(c.finishing.p.is_nan());
        assert_eq!(c.finishing_verdict(c.finishing.p), Side::Neither);
        assert_eq!((c.time.a_better, c.time.b_better), (3, 0));
        assert!(c.a_ahead_on_time() && c.time.t.diff > 0.0);
        assert_eq!(c.stalls_in_words("a", "b"), None);
        let c = compare(&hi[..2], &lo, Better::Higher);
        assert_eq!(c.pairs, 2);
        // Neither finished anywhere: nothing to test at all.
        let none = arm(&[(9.0, false), (9.0, false)]);
        let c = compare(&none, &none, Better::Lower);
        assert!(c.finishing.p.is_nan() && c.time.p().is_nan());
        assert_eq!(
            c.stalls_in_words("x", "y").unwrap(),
            "x did not finish 2 of 2 runs and y did not finish 2 of 2 runs; no pair where both finished, so time is not compared"
        );
    }

    mod props {
        use super::super::*;
        use proptest::prelude::*;

        proptest! {
            /// The time half sees only the pairs where both finished: its
            /// numbers are those of the plain tests on them, whatever the
            /// unfinished runs' recorded times.
            #[test]
            fn time_is_the_test_of_the_finished_pairs(
                runs in prop::collection::vec((0u32..500, any::<bool>(), 0u32..500, any::<bool>()), 1..40),
                junk in 0.0f64..1e6,
            ) {
                let a: Vec<Obs> = runs.iter().enumerate().map(|(i, r)| Obs { rep: i as u64, value: if r.1 { r.0 as f64 } else { junk }, finished: r.1 }).collect();
                let b: Vec<Obs> = runs.iter().enumerate().map(|(i, r)| Obs { rep: i as u64, value: if r.3 { r.2 as f64 } else { junk }, finished: r.3 }).collect();
                let c = compare(&a, &b, Better::Lower);
                let (fa, fb): (Vec<f64>, Vec<f64>) = runs.iter().filter(|r| r.1 && r.3).map(|r| (r.0 as f64, r.2 as f64)).unzip();
                let w = stats::wilcoxon(&fa, &fb);
                prop_assert!(c.time.p().is_nan() && w.p.is_nan() || c.time.p() == w.p);
                prop_assert_eq!(c.time.n, fa.len());
                let f = c.finishing;
                prop_assert_eq!(f.only_a + f.only_b + f.both + f.neither, runs.len());
                prop_assert_eq!(f.only_b + f.neither, c.unfinished_a);
                // Swapping the arms mirrors every count and keeps every p.
                let s = compare(&b, &a, Better::Lower);
                let (x, y) = (s.finishing, c.swapped().finishing);
                prop_assert_eq!((x.only_a, x.only_b, x.both, x.neither), (y.only_a, y.only_b, y.both, y.neither));
                prop_assert!(x.p.is_nan() && y.p.is_nan() || x.p == y.p);
                prop_assert!(s.time.p().is_nan() && c.time.p().is_nan() || (s.time.p() - c.time.p()).abs() < 1e-12);
                prop_assert_eq!(s.time_verdict(0.0), c.swapped().time_verdict(0.0));
            }
        }
    }
}
