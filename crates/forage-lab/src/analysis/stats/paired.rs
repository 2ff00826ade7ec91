//! Paired tests (common random numbers: a[i] and b[i] ran on the same
//! seed): the paired t-test, the Wilcoxon signed-rank test, the exact sign
//! (binomial) test, and Holm's correction over a family of tests.

use super::describe::{mean, sd};
use super::distributions::{ln_gamma, normal_two_sided_p, t_cdf, t_quantile};

/// Student's paired t-test of mean(a - b), pairing a[i] with b[i].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairedT {
    /// Number of pairs.
    pub n: usize,
    /// mean(a - b).
    pub diff: f64,
    /// Standard deviation of the differences.
    pub sd: f64,
    pub t: f64,
    /// n - 1.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// The `level` interval of the mean difference.
    pub ci_lo: f64,
    pub ci_hi: f64,
}

/// The paired t-test (SciPy's `ttest_rel`) with a `level`
/// interval of the mean difference. NaN fields when the samples differ in
/// length or have fewer than 2 pairs; differences with zero spread give
/// p = 1 if their mean is 0, and p = 0 otherwise.
pub fn paired_t(a: &[f64], b: &[f64], level: f64) -> PairedT {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let n = d.len();
    let (diff, s) = (mean(&d), sd(&d));
    let nan = PairedT {
        n,
        diff,
        sd: s,
        t: f64::NAN,
        df: f64::NAN,
        p: f64::NAN,
        ci_lo: f64::NAN,
        ci_hi: f64::NAN,
    };
    if a.len() != b.len() || n < 2 {
        return nan;
    }
    let df = (n - 1) as f64;
    if s == 0.0 {
        return PairedT {
            t: if diff == 0.0 {
                0.0
            } else {
                diff.signum() * f64::INFINITY
            },
            df,
            p: if diff == 0.0 { 1.0 } else { 0.0 },
            ci_lo: diff,
            ci_hi: diff,
            ..nan
        };
    }
    let se = s / (n as f64).sqrt();
    let t = diff / se;
    let h = t_quantile(0.5 + level / 2.0, df) * se;
    PairedT {
        t,
        df,
        p: (2.0 * t_cdf(-t.abs(), df)).min(1.0),
        ci_lo: diff - h,
        ci_hi: diff + h,
        ..nan
    }
}

/// How the Wilcoxon signed-rank p-value was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WilcoxonMethod {
    /// The exact distribution of the statistic over all 2^n sign flips
    /// (conditional on the ranks when there are ties or zeros).
    Exact,
    /// The normal approximation with the tie correction of the variance.
    Normal,
}

/// The Wilcoxon signed-rank test of the differences a[i] - b[i].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wilcoxon {
    /// Pairs with a non-zero difference (zero differences are dropped,
    /// Wilcoxon's own convention and SciPy's default `zero_method`).
    pub n: usize,
    /// Pairs with a zero difference.
    pub zeros: usize,
    /// Sum of the ranks of the positive differences (a larger than b).
    pub w_plus: f64,
    /// min(W+, W-), the statistic SciPy reports.
    pub statistic: f64,
    /// Standardised W+ under the normal approximation (NaN if no pairs).
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
    pub method: WilcoxonMethod,
}

/// Mid-ranks (1-based) of `xs`, ties sharing the mean of their positions,
/// and the sizes of the tie groups.
pub fn mid_ranks(xs: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut idx: Vec<usize> = (0..xs.len()).collect();
    idx.sort_by(|&i, &j| xs[i].total_cmp(&xs[j]));
    let mut ranks = vec![0.0; xs.len()];
    let mut ties = Vec::new();
    let mut i = 0;
    while i < idx.len() {
        let mut j = i + 1;
        while j < idx.len() && xs[idx[j]] == xs[idx[i]] {
            j += 1;
        }
        let r = (i + 1 + j) as f64 / 2.0;
        for &k in &idx[i..j] {
            ranks[k] = r;
        }
        ties.push(j - i);
        i = j;
    }
    (ranks, ties)
}

/// The Wilcoxon signed-rank test, choosing the method as SciPy 1.17's
/// `wilcoxon(a, b)` does (`method="auto"`, no continuity correction):
/// more than 50 pairs -> normal approximation; otherwise exact when there
/// are no ties and no zeros, exact conditional on the ranks for up to 13
/// pairs with ties or zeros (SciPy's deterministic permutation test), and
/// the normal approximation beyond. NaN p when the lengths differ or no
/// pair differs.
pub fn wilcoxon(a: &[f64], b: &[f64]) -> Wilcoxon {
    let pairs = a.len().min(b.len());
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let nonzero: Vec<f64> = d.iter().copied().filter(|&x| x != 0.0).collect();
    let zeros = pairs - nonzero.len();
    let n = nonzero.len();
    let mut out = Wilcoxon {
        n,
        zeros,
        w_plus: 0.0,
        statistic: f64::NAN,
        z: f64::NAN,
        p: f64::NAN,
        method: WilcoxonMethod::Normal,
    };
    if a.len() != b.len() || n == 0 {
        return out;
    }
    let abs: Vec<f64> = nonzero.iter().map(|x| x.abs()).collect();
    let (ranks, ties) = mid_ranks(&abs);
    let w_plus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(x, _)| **x > 0.0)
        .map(|(_, r)| r)
        .sum();
    let total = (n * (n + 1)) as f64 / 2.0;
    out.w_plus = w_plus;
    out.statistic = w_plus.min(total - w_plus);
    let nf = n as f64;
    let tie_term: f64 = ties.iter().map(|&t| (t * t * t - t) as f64).sum();
    let se = ((nf * (nf + 1.0) * (2.0 * nf + 1.0) - tie_term / 2.0) / 24.0).sqrt();
    out.z = (w_plus - nf * (nf + 1.0) / 4.0) / se;
    let has_ties = ties.iter().any(|&t| t > 1);
    let exact = pairs <= 50 && (!(has_ties || zeros > 0) || pairs <= 13);
    if exact {
        out.method = WilcoxonMethod::Exact;
        out.p = signed_rank_exact_p(&ranks, w_plus);
    } else {
        out.method = WilcoxonMethod::Normal;
        out.p = if se > 0.0 { normal_two_sided_p(out.z) } else { 1.0 };
    }
    out
}

/// Exact two-sided p of a signed-rank sum: 2 min(P(W+ <= w), P(W+ >= w))
/// over the 2^n equally likely sign assignments of `ranks` (mid-ranks are
/// multiples of 1/2, so doubled ranks index an integer count table).
fn signed_rank_exact_p(ranks: &[f64], w_plus: f64) -> f64 {
    let r2: Vec<usize> = ranks.iter().map(|r| (2.0 * r).round() as usize).collect();
    let max: usize = r2.iter().sum();
    let mut counts = vec![0.0f64; max + 1];
    counts[0] = 1.0;
    let mut reach = 0;
    for &r in &r2 {
        for s in (0..=reach).rev() {
            if counts[s] != 0.0 {
                counts[s + r] += counts[s];
            }
        }
        reach += r;
    }
    let all: f64 = counts.iter().sum();
    let w2 = (2.0 * w_plus).round() as usize;
    let le: f64 = counts[..=w2.min(max)].iter().sum::<f64>() / all;
    let ge: f64 = counts[w2.min(max + 1)..].iter().sum::<f64>() / all;
    (2.0 * le.min(ge)).min(1.0)
}

/// Holm's step-down adjustment of `p` for family-wise error: the i-th
/// smallest of m p-values becomes max over j <= i of min(1, (m - j + 1) p_(j)).
/// Returned in the input order; NaN entries stay NaN and do not count in m.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    idx.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let m = idx.len();
    let mut out = vec![f64::NAN; p.len()];
    let mut running = 0.0f64;
    for (k, &i) in idx.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// Exact two-sided binomial test of `k` successes in `n` trials at
/// probability 1/2 (SciPy's `binomtest(k, n)`); 1 for n = 0.
pub fn sign_test_p(k: usize, n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let lo = k.min(n - k);
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    let ln_choose =
        |i: usize| ln_gamma(n as f64 + 1.0) - ln_gamma(i as f64 + 1.0) - ln_gamma((n - i) as f64 + 1.0);
    let tail: f64 = (0..=lo).map(|i| (ln_choose(i) + ln_half_n).exp()).sum();
    if 2 * lo == n {
        1.0
    } else {
        (2.0 * tail).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fmt::LEVEL;
    use crate::analysis::stats::close;

    // Reference values below come from SciPy 1.17.1 (numpy 2), computed
    // offline; each test names the call.

    const PA: [f64; 10] = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
    const PB: [f64; 10] = [28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7];
    #[test]
    fn paired_t_matches_scipy() {
        // r = scipy.stats.ttest_rel(PA, PB); r.confidence_interval()
        let t = paired_t(&PA, &PB, LEVEL);
        assert_eq!(t.n, 10);
        close(t.t, -1.914159745544682, 1e-10);
        close(t.df, 9.0, 0.0);
        close(t.p, 0.08787453227292077, 1e-10);
        close(t.ci_lo, -6.85085720913284, 1e-9);
        close(t.ci_hi, 0.5708572091328388, 1e-9);
        assert!(paired_t(&PA, &PB[..9], LEVEL).p.is_nan());
        assert_eq!(paired_t(&[1.0, 2.0], &[0.0, 1.0], LEVEL).p, 0.0);
        assert_eq!(paired_t(&[1.0, 2.0], &[1.0, 2.0], LEVEL).p, 1.0);
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is a datum, not pi
    fn wilcoxon_exact_matches_scipy() {
        // scipy.stats.wilcoxon(PA, PB): statistic 10, p = 0.083984375 (exact)
        let w = wilcoxon(&PA, &PB);
        assert_eq!(w.method, WilcoxonMethod::Exact);
        close(w.statistic, 10.0, 0.0);
        close(w.p, 0.083984375, 1e-14);
        // scipy.stats.wilcoxon(x, y) for the SciPy docs' depression data:
        // statistic 5, p = 0.0390625
        let x = [1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30];
        let y = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29];
        let w = wilcoxon(&x, &y);
        close(w.statistic, 5.0, 0.0);
        close(w.p, 0.0390625, 1e-14);
    }

    #[test]
    fn wilcoxon_with_ties_and_zeros_matches_scipy() {
        // Ten pairs with a zero and ties: SciPy runs its exact permutation
        // test. scipy.stats.wilcoxon(a, b): statistic 3, p = 0.015625
        let a = [5.0, 7.0, 3.0, 8.0, 6.0, 4.0, 9.0, 2.0, 6.0, 5.0];
        let b = [3.0, 7.0, 4.0, 5.0, 3.0, 2.0, 6.0, 3.0, 4.0, 1.0];
        let w = wilcoxon(&a, &b);
        assert_eq!((w.n, w.zeros, w.method), (9, 1, WilcoxonMethod::Exact));
        close(w.statistic, 3.0, 0.0);
        close(w.p, 0.015625, 1e-14);
        // Twenty pairs with ties and three zeros: normal approximation.
        // scipy.stats.wilcoxon(e, f): statistic 58, p = 0.3782760048748258
        let e = [
            3., 1., 4., 1., 5., 9., 2., 6., 5., 3., 5., 8., 9., 7., 9., 3., 2., 3., 8., 4.,
        ];
        let f = [
            2., 7., 1., 8., 2., 8., 1., 8., 2., 8., 4., 5., 9., 0., 4., 5., 2., 3., 5., 3.,
        ];
        let w = wilcoxon(&e, &f);
        assert_eq!((w.n, w.zeros, w.method), (17, 3, WilcoxonMethod::Normal));
        close(w.statistic, 58.0, 0.0);
        close(w.p, 0.3782760048748258, 1e-12);
    }

    #[test]
    fn wilcoxon_large_sample_matches_scipy() {
        // 60 rounded normal pairs (numpy default_rng(3)): scipy.stats.wilcoxon(c, d)
        // -> statistic 649.5, p = 0.22234463151910355 (asymptotic, ties, zeros)
        let c = [
            14., 5., 11., 9., 9., 10., 6., 10., 8., 17., 10., 9., 9., 9., 8., 9., 11., 10., 12., 10., 10.,
            13., 11., 9., 10., 11., 14., 9., 10., 12., 8., 9., 12., 11., 10., 11., 4., 12., 8., 7., 11., 11.,
            9., 8., 10., 10., 13., 11., 10., 12., 10., 8., 11., 11., 10., 8., 10., 5., 11., 11.,
        ];
        let d = [
            7., 11., 9., 12., 7., 9., 12., 13., 6., 10., 11., 9., 14., 8., 11., 9., 13., 11., 10., 7., 14.,
            12., 12., 13., 11., 9., 9., 9., 13., 8., 9., 10., 11., 12., 8., 7., 11., 13., 12., 11., 10., 11.,
            10., 12., 9., 11., 10., 12., 11., 16., 14., 14., 7., 10., 9., 12., 6., 13., 13., 8.,
        ];
        let w = wilcoxon(&c, &d);
        assert_eq!(w.method, WilcoxonMethod::Normal);
        close(w.statistic, 649.5, 0.0);
        close(w.p, 0.22234463151910355, 1e-12);
    }

    #[test]
    fn holm_hand_worked() {
        // Sorted: 0.005 x4 = 0.02, 0.01 x3 = 0.03, 0.03 x2 = 0.06,
        // 0.04 x1 = 0.04 -> raised to 0.06 by monotonicity.
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]);
        for (x, y) in adj.iter().zip([0.03, 0.06, 0.06, 0.02]) {
            close(*x, y, 1e-15);
        }
        // Capped at 1; NaN neither counted nor adjusted.
        let adj = holm(&[0.6, f64::NAN, 0.2]);
        close(adj[0], 0.6, 1e-15);
        assert!(adj[1].is_nan());
        close(adj[2], 0.4, 1e-15);
        assert_eq!(holm(&[0.7, 0.8]), vec![1.0, 1.0]);
    }

    #[test]
    fn sign_test_matches_scipy_binomtest() {
        // scipy.stats.binomtest(3, 15).pvalue, (12, 20), (10, 20)
        close(sign_test_p(3, 15), 0.03515625, 1e-14);
        close(sign_test_p(12, 20), 0.5034446716308594, 1e-13);
        close(sign_test_p(10, 20), 1.0, 0.0);
    }

    mod props {
        use super::super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn holm_is_monotone_and_never_below_p(p in prop::collection::vec(0.0f64..1.0, 1..12)) {
                let adj = holm(&p);
                for i in 0..p.len() {
                    prop_assert!(adj[i] >= p[i] && adj[i] <= 1.0);
                    for j in 0..p.len() {
                        if p[i] < p[j] {
                            prop_assert!(adj[i] <= adj[j]);
                        }
                    }
                }
            }

            #[test]
            fn swapping_the_samples_keeps_the_paired_p_values(
                a in prop::collection::vec(0.0f64..100.0, 2..40),
                shift in -5.0f64..5.0,
                noise in prop::collection::vec(-3.0f64..3.0, 40),
            ) {
                let b: Vec<f64> = a.iter().zip(&noise).map(|(x, e)| (x + shift + e).round()).collect();
                let a: Vec<f64> = a.iter().map(|x| x.round()).collect();
                let (w1, w2) = (wilcoxon(&a, &b), wilcoxon(&b, &a));
                prop_assert!(w1.p.is_nan() && w2.p.is_nan() || (w1.p - w2.p).abs() < 1e-12);
                prop_assert!(w1.p.is_nan() || (0.0..=1.0).contains(&w1.p));
                let (t1, t2) = (paired_t(&a, &b, 0.9), paired_t(&b, &a, 0.9));
                prop_assert!(t1.p.is_nan() && t2.p.is_nan() || (t1.p - t2.p).abs() < 1e-12);
            }

            #[test]
            fn exact_signed_rank_p_is_symmetric_and_in_range(d in prop::collection::vec(-20i32..20, 1..14)) {
                let a: Vec<f64> = d.iter().map(|&x| x as f64).collect();
                let zero = vec![0.0; a.len()];
                let w = wilcoxon(&a, &zero);
                let neg: Vec<f64> = a.iter().map(|x| -x).collect();
                let v = wilcoxon(&neg, &zero);
                prop_assert!(w.p.is_nan() == v.p.is_nan());
                if !w.p.is_nan() {
                    prop_assert!((w.p - v.p).abs() < 1e-12 && w.p > 0.0 && w.p <= 1.0);
                }
            }
        }
    }
}
