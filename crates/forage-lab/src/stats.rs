//! The statistics the reports use: mean, sample standard deviation,
//! Student-t confidence intervals, Welch's two-sample t-test, percentile
//! bootstraps; for paired designs (both arms run on the same seeds) the
//! paired t-test and the Wilcoxon signed-rank test; Holm's correction for
//! many tests; for runs that did not finish (censored times) the paired
//! sign test, Kaplan-Meier medians with confidence intervals and the
//! log-rank test; the bootstrap interval of a curve's argmin; and the fit
//! of the team-performance curve G(N) = aN / (1 + b(N-1) + c(N-1)^2) with a
//! bootstrap interval of its optimum.
//!
//! Everything is computed here (no stats crate; the distributions through
//! the regularised incomplete beta and gamma functions) and checked in the
//! tests against SciPy's values or hand-worked cases.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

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

// ---------------------------------------------------------------------------
// Normal distribution (through the incomplete gamma function)

/// Regularised lower incomplete gamma P(a, x) (a > 0, x >= 0): series for
/// x < a + 1, continued fraction otherwise (Numerical Recipes' gser/gcf).
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if x.is_nan() || a.is_nan() || a <= 0.0 || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return 0.0;
    }
    if x < a + 1.0 {
        gamma_series(a, x)
    } else {
        1.0 - gamma_cf(a, x)
    }
}

/// Regularised upper incomplete gamma Q(a, x) = 1 - P(a, x), computed
/// directly in the upper tail so small values keep their digits.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x.is_nan() || a.is_nan() || a <= 0.0 || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return 1.0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    if x < a + 1.0 {
        1.0 - gamma_series(a, x)
    } else {
        gamma_cf(a, x)
    }
}

fn gamma_series(a: f64, x: f64) -> f64 {
    let mut ap = a;
    let mut sum = 1.0 / a;
    let mut del = sum;
    for _ in 0..10_000 {
        ap += 1.0;
        del *= x / ap;
        sum += del;
        if del.abs() < sum.abs() * 1e-16 {
            break;
        }
    }
    sum * (-x + a * x.ln() - ln_gamma(a)).exp()
}

fn gamma_cf(a: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..10_000 {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x + a * x.ln() - ln_gamma(a)).exp() * h
}

/// CDF of the standard normal distribution: Φ(z) = P(1/2, z²/2) mirrored.
pub fn normal_cdf(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    let q = 0.5 * gamma_q(0.5, z * z / 2.0);
    if z < 0.0 {
        q
    } else {
        1.0 - q
    }
}

/// Two-sided p-value of a standard normal statistic, 2 Φ(-|z|), without
/// the cancellation of `1 - Φ(|z|)`.
pub fn normal_two_sided_p(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    gamma_q(0.5, z * z / 2.0)
}

/// The `p` quantile of the standard normal (0 < p < 1), by bisection.
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    if p < 0.5 {
        return -normal_quantile(1.0 - p);
    }
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 * hi.max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

// ---------------------------------------------------------------------------
// Paired tests (common random numbers: a[i] and b[i] ran on the same seed)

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
    /// 95% interval of the mean difference.
    pub ci_lo: f64,
    pub ci_hi: f64,
}

/// The paired t-test (SciPy's `ttest_rel`). NaN fields when the samples
/// differ in length or have fewer than 2 pairs; differences with zero
/// spread give p = 1 if their mean is 0, and p = 0 otherwise.
pub fn paired_t(a: &[f64], b: &[f64]) -> PairedT {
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
    let h = t_quantile(0.975, df) * se;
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
fn mid_ranks(xs: &[f64]) -> (Vec<f64>, Vec<usize>) {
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

// ---------------------------------------------------------------------------
// Censored times: runs that did not finish

/// A time-to-finish that may be censored: `finished = false` means the run
/// ended (at its time limit, or stalled) without finishing, so its true
/// finishing time is only known to exceed `time`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obs {
    pub time: f64,
    pub finished: bool,
}

/// The paired sign test for times with censoring. A pair's order is known
/// when at least one run finished (a run that did not finish is slower
/// than any that did, whatever their recorded times); pairs where neither
/// finished, or both finished at the same time, are ties and dropped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignTest {
    /// Pairs where a was faster.
    pub a_faster: usize,
    /// Pairs where b was faster.
    pub b_faster: usize,
    pub ties: usize,
    /// Exact two-sided binomial p over the ordered pairs.
    pub p: f64,
}

/// The censoring-aware paired sign test of a against b (see [`SignTest`]);
/// NaN p when the lengths differ.
pub fn paired_sign_test(a: &[Obs], b: &[Obs]) -> SignTest {
    let (mut af, mut bf, mut ties) = (0, 0, 0);
    for (x, y) in a.iter().zip(b) {
        match (x.finished, y.finished) {
            (true, false) => af += 1,
            (false, true) => bf += 1,
            (false, false) => ties += 1,
            (true, true) if x.time < y.time => af += 1,
            (true, true) if y.time < x.time => bf += 1,
            (true, true) => ties += 1,
        }
    }
    let p = if a.len() == b.len() {
        sign_test_p(af, af + bf)
    } else {
        f64::NAN
    };
    SignTest {
        a_faster: af,
        b_faster: bf,
        ties,
        p,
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
    let mut sorted: Vec<Obs> = obs.iter().copied().filter(|o| !o.time.is_nan()).collect();
    sorted.sort_by(|x, y| x.time.total_cmp(&y.time));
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
        let t = sorted[i].time;
        let mut j = i;
        let mut d = 0;
        while j < sorted.len() && sorted[j].time == t {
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
        .map(|o| (o.time, o.finished, true))
        .chain(b.iter().map(|o| (o.time, o.finished, false)))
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

// ---------------------------------------------------------------------------
// Where is the optimum of a curve?

/// How the groups of a curve are resampled by the bootstraps below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resample {
    /// Each group on its own (independent runs per grid point).
    Independent,
    /// The same row indices in every group (group i's j-th value shares a
    /// seed with every other group's j-th value; all groups equally long).
    Paired,
}

fn resample_indices(lens: &[usize], how: Resample, rng: &mut ChaCha8Rng) -> Vec<Vec<usize>> {
    match how {
        Resample::Paired => {
            let n = lens.iter().copied().min().unwrap_or(0);
            let idx: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            lens.iter().map(|_| idx.clone()).collect()
        }
        Resample::Independent => lens
            .iter()
            .map(|&n| (0..n).map(|_| rng.random_range(0..n)).collect())
            .collect(),
    }
}

/// A bootstrap interval for the position of a curve's minimum.
#[derive(Clone, Debug, PartialEq)]
pub struct ArgminCi {
    /// Index of the smallest group mean of the data themselves.
    pub best: usize,
    /// How often each index was the argmin over the resamples.
    pub counts: Vec<usize>,
    /// Percentile interval of the argmin index (indices into the grid,
    /// which must be ordered for the interval to mean anything).
    pub lo: usize,
    pub hi: usize,
}

/// Bootstraps the argmin of the group means over an ordered grid: each
/// resample draws every group's rows (see [`Resample`]) and records the
/// index of the smallest mean; the interval holds the central `level`
/// share of those indices. None if a group is empty.
pub fn bootstrap_argmin_ci(
    groups: &[Vec<f64>],
    how: Resample,
    resamples: usize,
    level: f64,
    seed: u64,
) -> Option<ArgminCi> {
    if groups.is_empty() || groups.iter().any(|g| g.is_empty()) || resamples == 0 {
        return None;
    }
    let argmin = |ms: &[f64]| {
        ms.iter()
            .enumerate()
            .fold((0, f64::INFINITY), |b, (i, &m)| if m < b.1 { (i, m) } else { b })
            .0
    };
    let means: Vec<f64> = groups.iter().map(|g| mean(g)).collect();
    let lens: Vec<usize> = groups.iter().map(Vec::len).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut counts = vec![0; groups.len()];
    for _ in 0..resamples {
        let idx = resample_indices(&lens, how, &mut rng);
        let ms: Vec<f64> = groups
            .iter()
            .zip(&idx)
            .map(|(g, ix)| ix.iter().map(|&j| g[j]).sum::<f64>() / ix.len() as f64)
            .collect();
        counts[argmin(&ms)] += 1;
    }
    let tail = (1.0 - level) / 2.0 * resamples as f64;
    let mut acc = 0.0;
    let (mut lo, mut hi) = (None, 0);
    for (i, &c) in counts.iter().enumerate() {
        acc += c as f64;
        if lo.is_none() && acc > tail {
            lo = Some(i);
        }
        if acc < resamples as f64 - tail {
            hi = i + 1;
        }
    }
    Some(ArgminCi {
        best: argmin(&means),
        counts,
        lo: lo.unwrap_or(0),
        hi: hi.min(groups.len() - 1),
    })
}

// ---------------------------------------------------------------------------
// The team-performance curve G(N) = aN / (1 + b(N-1) + c(N-1)^2)

/// A least-squares fit of G(N) = aN / (1 + b(N-1) + c(N-1)²): N robots
/// with per-robot rate a, a linear loss b and a quadratic (interference)
/// loss c per extra robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnFit {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    /// Residual sum of squares over all points.
    pub sse: f64,
    /// The team size that maximises G (see [`gn_n_opt`]).
    pub n_opt: f64,
}

impl GnFit {
    /// The fitted G at team size n.
    pub fn at(&self, n: f64) -> f64 {
        gn(self.a, self.b, self.c, n)
    }
}

fn gn(a: f64, b: f64, c: f64, n: f64) -> f64 {
    let m = n - 1.0;
    a * n / (1.0 + b * m + c * m * m)
}

/// Where G(N) peaks for N >= 1: dG/dN = 0 at N = sqrt(1 + (1 - b) / c)
/// when c > 0 and b < 1; 1 when b >= 1 (every extra robot costs more than
/// it brings); infinite when c = 0 and b < 1 (G rises without end).
pub fn gn_n_opt(b: f64, c: f64) -> f64 {
    if b >= 1.0 {
        1.0
    } else if c <= 0.0 {
        f64::INFINITY
    } else {
        (1.0 + (1.0 - b) / c).sqrt()
    }
}

/// Fits G(N) to points (N, G) by least squares with c >= 0 and a positive
/// denominator over the data's range. For given (b, c) the best a is
/// linear, so only (b, c) are searched (Nelder-Mead from several starts).
/// The fit only depends on each N's count and mean, so points are pooled
/// per N first. None for fewer than 3 distinct N or non-finite values.
pub fn fit_gn(points: &[(f64, f64)]) -> Option<GnFit> {
    let mut pooled: BTreeMap<u64, (f64, f64, f64, f64)> = BTreeMap::new();
    for &(n, g) in points {
        if !(n.is_finite() && g.is_finite() && n >= 1.0) {
            return None;
        }
        let e = pooled.entry(n.to_bits()).or_insert((n, 0.0, 0.0, 0.0));
        e.1 += 1.0;
        e.2 += g;
        e.3 += g * g;
    }
    if pooled.len() < 3 {
        return None;
    }
    // (N, weight, mean); SSE = Σ w (mean - f)² + Σ within-group squares.
    let groups: Vec<(f64, f64, f64)> = pooled.values().map(|&(n, w, s, _)| (n, w, s / w)).collect();
    let within: f64 = pooled.values().map(|&(_, w, s, q)| q - s * s / w).sum();
    let m_max = groups.iter().map(|g| g.0 - 1.0).fold(0.0, f64::max);
    let best_a = |b: f64, c: f64| -> Option<(f64, f64)> {
        // The denominator must stay positive on [0, m_max].
        if c < 0.0 || 1.0 + b * m_max + c * m_max * m_max <= 0.0 {
            return None;
        }
        let vertex = -b / (2.0 * c);
        if c > 0.0 && vertex > 0.0 && vertex < m_max && 1.0 - b * b / (4.0 * c) <= 0.0 {
            return None;
        }
        let (mut xy, mut xx) = (0.0, 0.0);
        for &(n, w, y) in &groups {
            let x = gn(1.0, b, c, n);
            xy += w * x * y;
            xx += w * x * x;
        }
        let a = xy / xx;
        let sse: f64 = groups
            .iter()
            .map(|&(n, w, y)| w * (y - a * gn(1.0, b, c, n)).powi(2))
            .sum();
        Some((a, sse))
    };
    let obj = |p: [f64; 2]| best_a(p[0], p[1]).map_or(f64::INFINITY, |x| x.1);
    let mut best: Option<([f64; 2], f64)> = None;
    for start in [
        [0.0, 0.0],
        [0.1, 0.01],
        [0.5, 0.05],
        [-0.2, 0.05],
        [1.0, 0.2],
        [0.0, 1.0],
    ] {
        let p = nelder_mead(&obj, start);
        let v = obj(p);
        if v.is_finite() && best.is_none_or(|b| v < b.1) {
            best = Some((p, v));
        }
    }
    let ([b, c], sse) = best?;
    let (a, _) = best_a(b, c)?;
    Some(GnFit {
        a,
        b,
        c,
        sse: sse + within.max(0.0),
        n_opt: gn_n_opt(b, c),
    })
}

/// Nelder-Mead in two dimensions (standard coefficients), with c clamped
/// at 0 so the search can rest on the boundary.
fn nelder_mead(f: &dyn Fn([f64; 2]) -> f64, start: [f64; 2]) -> [f64; 2] {
    let clamp = |p: [f64; 2]| [p[0], p[1].max(0.0)];
    let step = |x: f64| if x.abs() > 1e-3 { 0.2 * x.abs() } else { 0.05 };
    let mut s = [
        clamp(start),
        clamp([start[0] + step(start[0]), start[1]]),
        clamp([start[0], start[1] + step(start[1])]),
    ];
    let mut v = s.map(f);
    for _ in 0..2000 {
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        s = order.map(|i| s[i]);
        v = order.map(|i| v[i]);
        let spread = (s[2][0] - s[0][0]).abs().max((s[2][1] - s[0][1]).abs());
        if spread < 1e-12 && (v[2] - v[0]).abs() <= 1e-15 * v[0].abs().max(1e-300) {
            break;
        }
        let cen = [(s[0][0] + s[1][0]) / 2.0, (s[0][1] + s[1][1]) / 2.0];
        let at = |t: f64| clamp([cen[0] + t * (s[2][0] - cen[0]), cen[1] + t * (s[2][1] - cen[1])]);
        let r = at(-1.0);
        let vr = f(r);
        if vr < v[0] {
            let e = at(-2.0);
            let ve = f(e);
            if ve < vr {
                (s[2], v[2]) = (e, ve);
            } else {
                (s[2], v[2]) = (r, vr);
            }
        } else if vr < v[1] {
            (s[2], v[2]) = (r, vr);
        } else {
            let k = if vr < v[2] { at(-0.5) } else { at(0.5) };
            let vk = f(k);
            if vk < v[2].min(vr) {
                (s[2], v[2]) = (k, vk);
            } else {
                for i in 1..3 {
                    s[i] = clamp([(s[0][0] + s[i][0]) / 2.0, (s[0][1] + s[i][1]) / 2.0]);
                    v[i] = f(s[i]);
                }
            }
        }
    }
    let i = (0..3).min_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap_or(0);
    s[i]
}

/// A G(N) fit with a bootstrap interval of its optimum N_opt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnFitCi {
    pub fit: GnFit,
    /// Percentile `level` interval of N_opt over the resamples (an infinite
    /// upper end: in that share of resamples G never turned down).
    pub n_opt_lo: f64,
    pub n_opt_hi: f64,
    /// Resamples whose fit succeeded.
    pub resamples: usize,
}

/// Fits G(N) to `groups` (team size, one G value per run) and bootstraps
/// N_opt by refitting resampled runs (see [`Resample`]).
pub fn bootstrap_gn(
    groups: &[(f64, Vec<f64>)],
    how: Resample,
    resamples: usize,
    level: f64,
    seed: u64,
) -> Option<GnFitCi> {
    let points = |idx: Option<&[Vec<usize>]>| -> Vec<(f64, f64)> {
        groups
            .iter()
            .enumerate()
            .flat_map(|(i, (n, g))| {
                let rows: Vec<f64> = match idx {
                    Some(ix) => ix[i].iter().map(|&j| g[j]).collect(),
                    None => g.clone(),
                };
                rows.into_iter().map(move |y| (*n, y))
            })
            .collect()
    };
    let fit = fit_gn(&points(None))?;
    let lens: Vec<usize> = groups.iter().map(|g| g.1.len()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut opts: Vec<f64> = (0..resamples)
        .filter_map(|_| {
            let idx = resample_indices(&lens, how, &mut rng);
            fit_gn(&points(Some(&idx))).map(|f| f.n_opt)
        })
        .collect();
    opts.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if opts.is_empty() {
            return f64::NAN;
        }
        let pos = p * (opts.len() - 1) as f64;
        let (i, frac) = (pos.floor() as usize, pos - pos.floor());
        let (x, y) = (opts[i], opts[(i + 1).min(opts.len() - 1)]);
        if frac == 0.0 || x == y {
            x
        } else {
            x + frac * (y - x)
        }
    };
    Some(GnFitCi {
        fit,
        n_opt_lo: q((1.0 - level) / 2.0),
        n_opt_hi: q(0.5 + level / 2.0),
        resamples: opts.len(),
    })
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

    // Reference values below come from SciPy 1.17.1 (numpy 2), computed
    // offline; each test names the call.

    const PA: [f64; 10] = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
    const PB: [f64; 10] = [28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7];

    #[test]
    fn normal_and_gamma_match_scipy() {
        // scipy.stats.norm.cdf(-1.96), norm.sf(5.0), norm.ppf(0.975), norm.ppf(0.9)
        close(normal_cdf(-1.96), 0.024997895148220435, 1e-15);
        close(1.0 - normal_cdf(5.0), 2.866515718791933e-07, 1e-13);
        close(normal_two_sided_p(5.0) / 2.0, 2.866515718791933e-07, 1e-18);
        close(normal_quantile(0.975), 1.959963984540054, 1e-12);
        close(normal_quantile(0.9), 1.2815515655446004, 1e-12);
        // scipy.special.gammaincc(2.5, 3.0), gammainc(0.5, 0.2)
        close(gamma_q(2.5, 3.0), 0.30621891841327875, 1e-14);
        close(gamma_p(0.5, 0.2), 0.47291074313446196, 1e-14);
    }

    #[test]
    fn paired_t_matches_scipy() {
        // r = scipy.stats.ttest_rel(PA, PB); r.confidence_interval()
        let t = paired_t(&PA, &PB);
        assert_eq!(t.n, 10);
        close(t.t, -1.914159745544682, 1e-10);
        close(t.df, 9.0, 0.0);
        close(t.p, 0.08787453227292077, 1e-10);
        close(t.ci_lo, -6.85085720913284, 1e-9);
        close(t.ci_hi, 0.5708572091328388, 1e-9);
        assert!(paired_t(&PA, &PB[..9]).p.is_nan());
        assert_eq!(paired_t(&[1.0, 2.0], &[0.0, 1.0]).p, 0.0);
        assert_eq!(paired_t(&[1.0, 2.0], &[1.0, 2.0]).p, 1.0);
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
        let f = |t| Obs {
            time: t,
            finished: true,
        };
        let cens = |t| Obs {
            time: t,
            finished: false,
        };
        // A run that did not finish is slower than one that did, even
        // when it stalled earlier; two unfinished runs tie.
        let a = [f(10.0), f(20.0), cens(5.0), cens(100.0), f(7.0)];
        let b = [f(12.0), cens(100.0), f(50.0), cens(100.0), f(7.0)];
        let s = paired_sign_test(&a, &b);
        assert_eq!((s.a_faster, s.b_faster, s.ties), (2, 1, 2));
        close(s.p, 1.0, 1e-12);
    }

    fn obs(ts: &[f64], finished: &[u8]) -> Vec<Obs> {
        ts.iter()
            .zip(finished)
            .map(|(&time, &e)| Obs {
                time,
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
        // scipy.stats.ecdf(CensoredData(...)).sf.confidence_interval(0.95, method="log-log")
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
        for (b, (l, h)) in km.band(0.95).iter().zip(lo.iter().zip(hi)) {
            close(b.0, *l, 1e-12);
            close(b.1, h, 1e-12);
        }
        // Median: S first <= 1/2 at 15 (0.444). CI: the lower band reaches
        // 1/2 at 5 (0.482); the upper band never does -> unbounded.
        close(km.median(), 15.0, 0.0);
        assert_eq!(km.median_ci(0.95), (5.0, f64::INFINITY));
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

    #[test]
    fn argmin_interval_covers_the_true_minimum() {
        // Means 10, 5, 5.2, 9 with noise: the minimum is at index 1 or 2,
        // never at the ends; paired and independent resampling agree.
        let noise = [-1.0, 0.5, 1.0, -0.5, 0.0, 0.3, -0.3, 0.8, -0.8, 0.1];
        let curve = [10.0, 5.0, 5.2, 9.0];
        let groups: Vec<Vec<f64>> = curve
            .iter()
            .enumerate()
            .map(|(i, m)| noise.iter().map(|e| m + e * (1.0 + i as f64 * 0.1)).collect())
            .collect();
        for how in [Resample::Paired, Resample::Independent] {
            let ci = bootstrap_argmin_ci(&groups, how, 2000, 0.95, 9).unwrap();
            assert_eq!(ci.best, 1);
            assert_eq!(ci.counts.iter().sum::<usize>(), 2000);
            assert_eq!((ci.counts[0], ci.counts[3]), (0, 0));
            assert!(ci.lo >= 1 && ci.hi <= 2 && ci.lo <= ci.hi, "{ci:?}");
            assert_eq!(Some(ci.clone()), bootstrap_argmin_ci(&groups, how, 2000, 0.95, 9));
        }
        // A clear minimum gives a one-point interval.
        let groups = vec![vec![10.0, 11.0], vec![1.0, 2.0], vec![10.0, 12.0]];
        let ci = bootstrap_argmin_ci(&groups, Resample::Independent, 100, 0.95, 1).unwrap();
        assert_eq!((ci.lo, ci.hi, ci.best), (1, 1, 1));
        assert!(bootstrap_argmin_ci(&[vec![], vec![1.0]], Resample::Paired, 10, 0.95, 1).is_none());
    }

    /// Three noisy runs per team size 1-16 around G = 0.05N / (1 + 0.1(N-1)
    /// + 0.02(N-1)²) (numpy default_rng(11), 5% multiplicative noise).
    const GY: [f64; 48] = [
        0.05008548191813296,
        0.05339936885077491,
        0.053061802696464835,
        0.0870075576929122,
        0.08795549325398908,
        0.08693132056681507,
        0.12052574037639821,
        0.1168589974274671,
        0.12156378290775322,
        0.1226532108177425,
        0.14571992415337515,
        0.13448356648543502,
        0.15029344806158537,
        0.14435634931702887,
        0.1425937604137002,
        0.15347332618948192,
        0.1561838514564759,
        0.14848102596979915,
        0.14970958701509549,
        0.15603436452119052,
        0.1442969994680709,
        0.13795236191245225,
        0.15220135718469796,
        0.14424950877844867,
        0.13207543400076116,
        0.14015707550689266,
        0.14268800484575103,
        0.13357100513187317,
        0.13144556900523416,
        0.14230566638455117,
        0.1436685886400033,
        0.13589721696402188,
        0.1323877772971267,
        0.13529863147399057,
        0.13750377748137868,
        0.13075214204543048,
        0.13143734325933643,
        0.13462469547026495,
        0.1266287235872499,
        0.11822657676595863,
        0.1253816498147963,
        0.12476480650241194,
        0.1251907403189146,
        0.1110487691131012,
        0.11474517644171944,
        0.10949618879591044,
        0.10437705802152657,
        0.11500819745826855,
    ];

    fn gn_points() -> Vec<(f64, f64)> {
        GY.iter()
            .enumerate()
            .map(|(i, &g)| ((i / 3 + 1) as f64, g))
            .collect()
    }

    #[test]
    fn gn_fit_matches_scipy_curve_fit() {
        // scipy.optimize.curve_fit(G, N, y, p0=[0.05, 0.1, 0.02]):
        // a = 0.051212635477261424, b = 0.11110302788415935,
        // c = 0.020435165751673548, N_opt = 6.670711952534488,
        // SSE = 0.0013956459599740768
        let f = fit_gn(&gn_points()).unwrap();
        close(f.a, 0.051212635477261424, 1e-7);
        close(f.b, 0.11110302788415935, 1e-5);
        close(f.c, 0.020435165751673548, 1e-6);
        close(f.n_opt, 6.670711952534488, 1e-4);
        close(f.sse, 0.0013956459599740768, 1e-12);
        close(f.at(1.0), f.a, 1e-15);
        // The optimum is where G peaks.
        assert!(f.at(f.n_opt) >= f.at(f.n_opt - 0.01) && f.at(f.n_opt) >= f.at(f.n_opt + 0.01));
        assert!(fit_gn(&[(1.0, 1.0), (2.0, 1.5)]).is_none());
        assert!(fit_gn(&[(1.0, f64::NAN), (2.0, 1.5), (3.0, 2.0)]).is_none());
    }

    #[test]
    fn gn_optimum_cases() {
        close(gn_n_opt(0.0, 0.25), 5f64.sqrt(), 1e-15);
        assert_eq!(gn_n_opt(1.2, 0.1), 1.0);
        assert!(gn_n_opt(0.5, 0.0).is_infinite());
        // Linear data (G = 0.1N) cannot turn down: N_opt unbounded.
        let lin: Vec<(f64, f64)> = (1..=8).map(|n| (n as f64, 0.1 * n as f64)).collect();
        let f = fit_gn(&lin).unwrap();
        assert!(f.sse < 1e-12 && f.c < 1e-9, "{f:?}");
    }

    #[test]
    fn gn_bootstrap_interval_brackets_the_optimum() {
        let groups: Vec<(f64, Vec<f64>)> = (0..16)
            .map(|n| ((n + 1) as f64, GY[3 * n..3 * n + 3].to_vec()))
            .collect();
        let ci = bootstrap_gn(&groups, Resample::Independent, 300, 0.95, 4).unwrap();
        assert!(ci.resamples >= 290);
        // True optimum sqrt(1 + 0.9 / 0.02) = 6.78; fitted 6.67.
        assert!(ci.n_opt_lo < 6.67 && 6.78 < ci.n_opt_hi, "{ci:?}");
        assert!(ci.n_opt_lo > 4.0 && ci.n_opt_hi < 10.0, "{ci:?}");
        assert_eq!(
            Some(ci),
            bootstrap_gn(&groups, Resample::Independent, 300, 0.95, 4)
        );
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
                let (t1, t2) = (paired_t(&a, &b), paired_t(&b, &a));
                prop_assert!(t1.p.is_nan() && t2.p.is_nan() || (t1.p - t2.p).abs() < 1e-12);
            }

            #[test]
            fn kaplan_meier_without_censoring_is_the_empirical_survival(
                ts in prop::collection::vec(0u32..50, 1..40),
            ) {
                let obs: Vec<Obs> = ts.iter().map(|&t| Obs { time: t as f64, finished: true }).collect();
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
