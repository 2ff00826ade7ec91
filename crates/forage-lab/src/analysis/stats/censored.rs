//! Times that may be censored (runs that did not finish): the observation
//! of a run, Kaplan-Meier with its median and interval, and the log-rank
//! test.

use super::distributions::{normal_quantile, normal_two_sided_p};

/// One run of one arm as every analysis sees it: its replicate (the seed
/// it shares with the other arms), its measure and whether it finished.
/// For a time, `finished = false` means the run ended (at its time limit,
/// or stalled) without finishing: its true time is only known to exceed
/// `value` (censored). Measures that cannot be censored (a throughput, a
/// standard deviation) are `finished` always. The one observation type of
/// the lab: [`crate::analysis::paired`] compares two arms of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obs {
    pub rep: u64,
    pub value: f64,
    pub finished: bool,
}

impl Obs {
    /// A run that finished with measure `value`.
    pub fn finished(rep: u64, value: f64) -> Obs {
        Obs {
            rep,
            value,
            finished: true,
        }
    }

    /// A run that stopped at `value` without finishing.
    pub fn censored(rep: u64, value: f64) -> Obs {
        Obs {
            rep,
            value,
            finished: false,
        }
    }
}

/// The Kaplan-Meier estimate of the survival curve S(t) = P(time > t),
/// with Greenwood's variance terms.
#[derive(Clone, Debug, PartialEq)]
pub struct KaplanMeier {
    /// Number of observations and how many finished.
    pub n: usize,
    pub finished: usize,
    /// Distinct finishing times, ascending.
    pub times: Vec<f64>,
    /// S just after each of `times`.
    pub survival: Vec<f64>,
    /// Greenwood's cumulative sum d / (n (n - d)) at each of `times`.
    greenwood: Vec<f64>,
}

/// Estimates S(t) from possibly censored times. A run censored at the same
/// time as a finish is counted at risk at that time (the usual convention).
pub fn kaplan_meier(obs: &[Obs]) -> KaplanMeier {
    let mut sorted: Vec<Obs> = obs.iter().copied().filter(|o| !o.value.is_nan()).collect();
    sorted.sort_by(|x, y| x.value.total_cmp(&y.value));
    let mut km = KaplanMeier {
        n: sorted.len(),
        finished: sorted.iter().filter(|o| o.finished).count(),
        times: Vec::new(),
        survival: Vec::new(),
        greenwood: Vec::new(),
    };
    let (mut s, mut g) = (1.0, 0.0);
    let mut at_risk = sorted.len();
    let mut i = 0;
    while i < sorted.len() {
        let t = sorted[i].value;
        let mut j = i;
        let mut d = 0;
        while j < sorted.len() && sorted[j].value == t {
            d += usize::from(sorted[j].finished);
            j += 1;
        }
        if d > 0 {
            let (nf, df) = (at_risk as f64, d as f64);
            s *= 1.0 - df / nf;
            g += if at_risk > d {
                df / (nf * (nf - df))
            } else {
                f64::INFINITY
            };
            km.times.push(t);
            km.survival.push(s);
            km.greenwood.push(g);
        }
        at_risk -= j - i;
        i = j;
    }
    km
}

impl KaplanMeier {
    /// Pointwise `level` confidence band of S at each of `times`, by the
    /// log-log ("exponential Greenwood") transform, which stays in [0, 1]
    /// (SciPy's `ecdf(...).sf.confidence_interval(method="log-log")`).
    pub fn band(&self, level: f64) -> Vec<(f64, f64)> {
        let z = normal_quantile(0.5 + level / 2.0);
        self.survival
            .iter()
            .zip(&self.greenwood)
            .map(|(&s, &g)| {
                if s <= 0.0 || s >= 1.0 || !g.is_finite() {
                    return (0.0, if s > 0.0 { 1.0 } else { 0.0 });
                }
                let se = (g / (s.ln() * s.ln())).sqrt();
                let c = (-s.ln()).ln();
                ((-(c + z * se).exp()).exp(), (-(c - z * se).exp()).exp())
            })
            .collect()
    }

    /// The median time: the first time at which S falls to 1/2 or below;
    /// infinite when more than half never finished.
    pub fn median(&self) -> f64 {
        self.first_below(&self.survival)
    }

    /// A `level` confidence interval of the median (Brookmeyer and
    /// Crowley's construction on the log-log band): from the first time the
    /// band's lower edge reaches 1/2 to the first time its upper edge does.
    /// An infinite end means the data cannot bound the median there.
    pub fn median_ci(&self, level: f64) -> (f64, f64) {
        let band = self.band(level);
        let lo: Vec<f64> = band.iter().map(|b| b.0).collect();
        let hi: Vec<f64> = band.iter().map(|b| b.1).collect();
        (self.first_below(&lo), self.first_below(&hi))
    }

    fn first_below(&self, curve: &[f64]) -> f64 {
        self.times
            .iter()
            .zip(curve)
            // S is a product of fractions: allow for its rounding at exactly 1/2.
            .find(|(_, &s)| s <= 0.5 + 1e-12)
            .map_or(f64::INFINITY, |(t, _)| *t)
    }
}

/// The log-rank test of two samples of censored times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRank {
    /// (observed - expected finishes of a) / sqrt(variance): negative when
    /// a finishes fewer runs than expected under equal hazards, i.e. a is
    /// slower (SciPy's `logrank(a, b).statistic`).
    pub z: f64,
    /// Two-sided p-value (normal approximation).
    pub p: f64,
}

/// The log-rank test (Mantel's hypergeometric variance) of a against b.
pub fn logrank(a: &[Obs], b: &[Obs]) -> LogRank {
    let mut all: Vec<(f64, bool, bool)> = a
        .iter()
        .map(|o| (o.value, o.finished, true))
        .chain(b.iter().map(|o| (o.value, o.finished, false)))
        .filter(|o| !o.0.is_nan())
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut na, mut n) = (all.iter().filter(|o| o.2).count() as f64, all.len() as f64);
    let (mut o_minus_e, mut var) = (0.0, 0.0);
    let mut i = 0;
    while i < all.len() {
        let t = all[i].0;
        let mut j = i;
        let (mut d, mut da, mut leave_a) = (0.0, 0.0, 0.0);
        while j < all.len() && all[j].0 == t {
            if all[j].1 {
                d += 1.0;
                if all[j].2 {
                    da += 1.0;
                }
            }
            if all[j].2 {
                leave_a += 1.0;
            }
            j += 1;
        }
        if d > 0.0 {
            o_minus_e += da - d * na / n;
            if n > 1.0 {
                var += d * (na / n) * (1.0 - na / n) * (n - d) / (n - 1.0);
            }
        }
        na -= leave_a;
        n -= (j - i) as f64;
        i = j;
    }
    if var <= 0.0 {
        return LogRank {
            z: f64::NAN,
            p: f64::NAN,
        };
    }
    let z = o_minus_e / var.sqrt();
    LogRank {
        z,
        p: normal_two_sided_p(z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fmt::LEVEL;
    use crate::analysis::stats::close;

    fn obs(ts: &[f64], finished: &[u8]) -> Vec<Obs> {
        ts.iter()
            .zip(finished)
            .enumerate()
            .map(|(i, (&value, &e))| Obs {
                rep: i as u64,
                value,
                finished: e == 1,
            })
            .collect()
    }

    const T1: [f64; 12] = [3., 5., 5., 8., 10., 12., 12., 15., 18., 20., 20., 20.];
    const E1: [u8; 12] = [1, 1, 0, 1, 1, 1, 0, 1, 1, 0, 0, 0];

    #[test]
    fn kaplan_meier_hand_worked_and_scipy_band() {
        let km = kaplan_meier(&obs(&T1, &E1));
        // By hand: at risk 12, 11, 9, 8, 7, 5, 4 at the finishing times.
        let s = [
            11. / 12.,
            10. / 12.,
            80. / 108.,
            70. / 108.,
            60. / 108.,
            48. / 108.,
            36. / 108.,
        ];
        assert_eq!(km.times, vec![3., 5., 8., 10., 12., 15., 18.]);
        for (x, y) in km.survival.iter().zip(s) {
            close(*x, y, 1e-15);
        }
        assert_eq!((km.n, km.finished), (12, 7));
        // scipy.stats.ecdf(CensoredData(...)).sf.confidence_interval(LEVEL, method="log-log") with LEVEL = the lab's level
        let lo = [
            0.5389771805707412,
            0.4817149421953787,
            0.39067612760778186,
            0.3096622270171607,
            0.23690020773318007,
            0.151409822296475,
            0.08486087400580417,
        ];
        let hi = [
            0.987825565400458,
            0.9555093657280649,
            0.9086238694040617,
            0.851797512335439,
            0.7867014663875915,
            0.7058499692798322,
            0.6130623337263243,
        ];
        for (b, (l, h)) in km.band(LEVEL).iter().zip(lo.iter().zip(hi)) {
            close(b.0, *l, 1e-12);
            close(b.1, h, 1e-12);
        }
        // Median: S first <= 1/2 at 15 (0.444). CI: the lower band reaches
        // 1/2 at 5 (0.482); the upper band never does -> unbounded.
        close(km.median(), 15.0, 0.0);
        assert_eq!(km.median_ci(LEVEL), (5.0, f64::INFINITY));
        // More than half unfinished: no median.
        let km = kaplan_meier(&obs(&[1., 2., 3.], &[1, 0, 0]));
        assert!(km.median().is_infinite());
    }

    #[test]
    fn logrank_matches_scipy() {
        // scipy.stats.logrank(x, y) with x = CensoredData(T1, E1), y below:
        // statistic -1.2777449685667772, p = 0.2013393638961658
        let x = obs(&T1, &E1);
        let y = obs(
            &[2., 3., 3., 4., 6., 7., 9., 9., 11., 14., 20., 20.],
            &[1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 0, 0],
        );
        let r = logrank(&x, &y);
        close(r.z, -1.2777449685667772, 1e-12);
        close(r.p, 0.2013393638961658, 1e-12);
        close(logrank(&y, &x).z, 1.2777449685667783, 1e-12);
    }

    mod props {
        use super::super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn kaplan_meier_without_censoring_is_the_empirical_survival(
                ts in prop::collection::vec(0u32..50, 1..40),
            ) {
                let obs: Vec<Obs> = ts.iter().enumerate().map(|(i, &t)| Obs::finished(i as u64, t as f64)).collect();
                let km = kaplan_meier(&obs);
                for (t, s) in km.times.iter().zip(&km.survival) {
                    let above = ts.iter().filter(|&&x| x as f64 > *t).count() as f64;
                    prop_assert!((s - above / ts.len() as f64).abs() < 1e-12);
                }
                // And the median is the empirical one (first t with at most half above).
                let mut sorted = ts.clone();
                sorted.sort();
                let n = ts.len();
                let m = sorted.iter().find(|&&t| sorted.iter().filter(|&&x| x > t).count() * 2 <= n).unwrap();
                prop_assert_eq!(km.median(), *m as f64);
            }
        }
    }
}
