//! Describing samples: mean, variance and SD, the t interval of a mean,
//! percentiles, and two independent samples compared (Welch's test, a
//! percentile bootstrap of the difference of means).

use super::distributions::{t_cdf, t_quantile};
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

/// A sample's summary: n, mean, sd and the t-based interval of the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    /// Lower and upper ends of the confidence interval of the mean
    /// (NaN for fewer than 2 values).
    pub ci_lo: f64,
    pub ci_hi: f64,
}

impl Summary {
    /// A known value drawn as a point of a curve: no spread, no interval.
    pub fn point(x: f64) -> Summary {
        Summary {
            n: 0,
            mean: x,
            sd: f64::NAN,
            ci_lo: f64::NAN,
            ci_hi: f64::NAN,
        }
    }
}

/// Summarises a sample with a `level` t interval for the mean (the
/// reports use [`crate::analysis::fmt::LEVEL`]).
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
    /// The 95% interval of the difference.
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

/// Percentile bootstrap interval (at `level`) of mean(a) - mean(b),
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

pub(super) fn resample_mean(xs: &[f64], rng: &mut ChaCha8Rng) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fmt::LEVEL;
    use crate::analysis::stats::close;

    #[test]
    fn mean_and_sd_hand_worked() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, s = sqrt(32/7).
        let xs = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        close(mean(&xs), 5.0, 1e-12);
        close(sd(&xs), (32.0f64 / 7.0).sqrt(), 1e-12);
        assert!(sd(&[1.0]).is_nan());
        assert!(mean(&[]).is_nan());
    }

    const A: [f64; 10] = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
    const B: [f64; 20] = [
        28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7, 23.2, 17.5, 20.6, 18.0, 23.9, 21.6, 24.3,
        20.4, 23.9, 13.3,
    ];

    #[test]
    fn t_interval_matches_scipy() {
        let s = summary(&A, LEVEL);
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
        let (lo, hi) = bootstrap_diff_ci(&A, &B, 4000, LEVEL, 7);
        let d = mean(&A) - mean(&B);
        assert!(lo < d && d < hi, "{lo} {d} {hi}");
        // Close to Welch's interval for samples this regular.
        assert!((lo - -4.28).abs() < 0.6 && (hi - -0.16).abs() < 0.6, "{lo} {hi}");
        assert_eq!((lo, hi), bootstrap_diff_ci(&A, &B, 4000, LEVEL, 7));
    }
}
