//! The statistics the reports use: mean, sample standard deviation,
//! Student-t confidence intervals, Welch's two-sample t-test and percentile
//! bootstrap intervals. Everything is computed here (no stats crate): the
//! t distribution via the regularised incomplete beta function.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Arithmetic mean; NaN for an empty sample.
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Sample variance (n - 1 in the denominator); NaN for fewer than 2 values.
pub fn variance(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return f64::NAN;
    }
    let m = mean(xs);
    xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64
}

/// Sample standard deviation.
pub fn sd(xs: &[f64]) -> f64 {
    variance(xs).sqrt()
}

/// `ln Γ(x)` for x > 0 (Lanczos, g = 7, n = 9; ~15 digits).
pub fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction for the incomplete beta (Numerical Recipes' betacf).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const EPS: f64 = 1e-15;
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The regularised incomplete beta function I_x(a, b).
pub fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_bt = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let bt = ln_bt.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        bt * beta_cf(a, b, x) / a
    } else {
        1.0 - bt * beta_cf(b, a, 1.0 - x) / b
    }
}

/// CDF of Student's t with `df` (> 0, may be fractional) degrees of freedom.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let x = df / (df + t * t);
    let tail = 0.5 * inc_beta(df / 2.0, 0.5, x);
    if t > 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The `p` quantile of Student's t (0 < p < 1), by bisection on the CDF.
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while t_cdf(hi, df) < p {
        hi *= 2.0;
        if hi > 1e12 {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 * hi.max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// A sample's summary: n, mean, sd and the t-based 95% interval of the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    /// Lower and upper ends of the 95% confidence interval of the mean
    /// (NaN for fewer than 2 values).
    pub ci_lo: f64,
    pub ci_hi: f64,
}

/// Summarises a sample with a `level` (e.g. 0.95) t interval for the mean.
pub fn summary(xs: &[f64], level: f64) -> Summary {
    let n = xs.len();
    let m = mean(xs);
    let s = sd(xs);
    let (lo, hi) = if n >= 2 {
        let h = t_quantile(0.5 + level / 2.0, (n - 1) as f64) * s / (n as f64).sqrt();
        (m - h, m + h)
    } else {
        (f64::NAN, f64::NAN)
    };
    Summary {
        n,
        mean: m,
        sd: s,
        ci_lo: lo,
        ci_hi: hi,
    }
}

/// Welch's unequal-variances two-sample t-test of mean(a) - mean(b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Welch {
    /// mean(a) - mean(b).
    pub diff: f64,
    pub t: f64,
    /// Welch-Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// 95% interval of the difference.
    pub ci_lo: f64,
    pub ci_hi: f64,
}

/// Welch's t-test; NaN fields when either sample has fewer than 2 values.
/// Two samples with zero spread give p = 1 if their means are equal, 0 if not.
pub fn welch(a: &[f64], b: &[f64]) -> Welch {
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let diff = mean(a) - mean(b);
    let (va, vb) = (variance(a) / na, variance(b) / nb);
    let se2 = va + vb;
    if se2.is_nan() || se2 < 0.0 {
        return Welch {
            diff,
            t: f64::NAN,
            df: f64::NAN,
            p: f64::NAN,
            ci_lo: f64::NAN,
            ci_hi: f64::NAN,
        };
    }
    if se2 == 0.0 {
        let p = if diff == 0.0 { 1.0 } else { 0.0 };
        return Welch {
            diff,
            t: if diff == 0.0 {
                0.0
            } else {
                diff.signum() * f64::INFINITY
            },
            df: na + nb - 2.0,
            p,
            ci_lo: diff,
            ci_hi: diff,
        };
    }
    let se = se2.sqrt();
    let t = diff / se;
    let df = se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    let p = (2.0 * t_cdf(-t.abs(), df)).min(1.0);
    let h = t_quantile(0.975, df) * se;
    Welch {
        diff,
        t,
        df,
        p,
        ci_lo: diff - h,
        ci_hi: diff + h,
    }
}

/// Percentile bootstrap interval (`level`, e.g. 0.95) of mean(a) - mean(b),
/// with `resamples` resamples drawn from a ChaCha8 stream seeded by `seed`.
pub fn bootstrap_diff_ci(a: &[f64], b: &[f64], resamples: usize, level: f64, seed: u64) -> (f64, f64) {
    if a.is_empty() || b.is_empty() || resamples == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut diffs: Vec<f64> = (0..resamples)
        .map(|_| resample_mean(a, &mut rng) - resample_mean(b, &mut rng))
        .collect();
    diffs.sort_by(f64::total_cmp);
    (
        percentile(&diffs, (1.0 - level) / 2.0),
        percentile(&diffs, 0.5 + level / 2.0),
    )
}

fn resample_mean(xs: &[f64], rng: &mut ChaCha8Rng) -> f64 {
    let n = xs.len();
    (0..n).map(|_| xs[rng.random_range(0..n)]).sum::<f64>() / n as f64
}

/// Linear-interpolated percentile of sorted data (q in [0, 1]).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 >= sorted.len() {
        sorted[sorted.len() - 1]
    } else {
        sorted[i] + frac * (sorted[i + 1] - sorted[i])
    }
}

/// Where the minimum of a curve lies: for each resample of every group
/// (groups resampled independently), the index of the group with the
/// smallest mean. Returns how often each index was the argmin.
pub fn bootstrap_argmin(groups: &[Vec<f64>], resamples: usize, seed: u64) -> Vec<usize> {
    let mut counts = vec![0; groups.len()];
    if groups.iter().any(|g| g.is_empty()) || groups.is_empty() {
        return counts;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..resamples {
        let mut best = (f64::INFINITY, 0);
        for (i, g) in groups.iter().enumerate() {
            let m = resample_mean(g, &mut rng);
            if m < best.0 {
                best = (m, i);
            }
        }
        counts[best.1] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b}");
    }

    #[test]
    fn mean_and_sd_hand_worked() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, s = sqrt(32/7).
        let xs = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        close(mean(&xs), 5.0, 1e-12);
        close(sd(&xs), (32.0f64 / 7.0).sqrt(), 1e-12);
        assert!(sd(&[1.0]).is_nan());
        assert!(mean(&[]).is_nan());
    }

    #[test]
    fn ln_gamma_known_values() {
        close(ln_gamma(1.0), 0.0, 1e-13);
        close(ln_gamma(5.0), 24f64.ln(), 1e-12);
        close(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln(), 1e-12);
    }

    // Reference values below were computed independently with SciPy 1.17
    // (scipy.stats.t.ppf / t.cdf / ttest_ind(equal_var=False) /
    // t.interval) and are quoted to the digits it printed.

    #[test]
    fn t_quantiles_match_scipy() {
        close(t_quantile(0.975, 1.0), 12.706204736174694, 1e-9);
        close(t_quantile(0.975, 10.0), 2.228138851986274, 1e-10);
        close(t_quantile(0.975, 29.0), 2.045229642132703, 1e-10);
        close(t_quantile(0.95, 5.5), 1.9752797040389098, 1e-10);
        close(t_quantile(0.999, 3.0), 10.214531852407383, 1e-8);
        close(t_quantile(0.025, 10.0), -2.228138851986274, 1e-10);
    }

    #[test]
    fn t_cdf_matches_scipy() {
        close(t_cdf(1.5, 7.0), 0.911350756505015, 1e-12);
        close(t_cdf(-2.2, 12.3), 0.023808001064797177, 1e-12);
        close(t_cdf(0.3, 100.0), 0.6176000598498482, 1e-12);
        close(t_cdf(0.0, 4.0), 0.5, 1e-15);
    }

    const A: [f64; 10] = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
    const B: [f64; 20] = [
        28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7, 23.2, 17.5, 20.6, 18.0, 23.9, 21.6, 24.3,
        20.4, 23.9, 13.3,
    ];

    #[test]
    fn t_interval_matches_scipy() {
        let s = summary(&A, 0.95);
        assert_eq!(s.n, 10);
        close(s.mean, 19.37, 1e-12);
        close(s.sd, 1.2037441588643325, 1e-12);
        close(s.ci_lo, 18.50889330293455, 1e-10);
        close(s.ci_hi, 20.231106697065446, 1e-10);
    }

    #[test]
    fn welch_matches_scipy() {
        let w = welch(&A, &B);
        close(w.t, -2.225512039969852, 1e-10);
        close(w.df, 24.524634944257343, 1e-9);
        close(w.p, 0.035484530830010394, 1e-10);
        close(w.ci_lo, -4.276458650120555, 1e-9);
        close(w.ci_hi, -0.16354134987944358, 1e-9);
        // Symmetric.
        let v = welch(&B, &A);
        close(v.t, -w.t, 1e-12);
        close(v.p, w.p, 1e-12);
        // Degenerate samples do not panic.
        assert!(welch(&[1.0], &[2.0, 3.0]).p.is_nan());
        assert_eq!(welch(&[1.0, 1.0], &[1.0, 1.0]).p, 1.0);
        assert_eq!(welch(&[1.0, 1.0], &[2.0, 2.0]).p, 0.0);
    }

    #[test]
    fn bootstrap_interval_brackets_the_difference_and_is_reproducible() {
        let (lo, hi) = bootstrap_diff_ci(&A, &B, 4000, 0.95, 7);
        let d = mean(&A) - mean(&B);
        assert!(lo < d && d < hi, "{lo} {d} {hi}");
        // Close to Welch's interval for samples this regular.
        assert!((lo - -4.28).abs() < 0.6 && (hi - -0.16).abs() < 0.6, "{lo} {hi}");
        assert_eq!((lo, hi), bootstrap_diff_ci(&A, &B, 4000, 0.95, 7));
    }

    #[test]
    fn percentile_and_argmin() {
        let xs = [1.0, 2.0, 3.0, 4.0];
        close(percentile(&xs, 0.5), 2.5, 1e-12);
        close(percentile(&xs, 0.0), 1.0, 1e-12);
        close(percentile(&xs, 1.0), 4.0, 1e-12);
        let groups = vec![vec![10.0, 11.0], vec![1.0, 2.0], vec![10.0, 12.0]];
        assert_eq!(bootstrap_argmin(&groups, 100, 1), vec![0, 100, 0]);
    }
}
