//! The team-performance curve G(N) = aN / (1 + b(N-1) + c(N-1)^2): its
//! least-squares fit, its optimum N_opt, and a bootstrap interval of N_opt.

use super::optimum::{resample_indices, Resample};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::BTreeMap;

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
/// denominator over the data's range.
///
/// For given (b, c) the best a is linear, so the residual is a function of
/// (b, c) alone. It is minimised as a profile over c: c = 0 and a
/// log-spaced grid from 1e-9 to 10, each with its best b (a grid over b's
/// feasible range refined by golden section), then a golden-section
/// refinement of c between the best grid point's neighbours. A boundary
/// optimum (c = 0) is thus found only when no c > 0 does better, and an
/// interior one cannot be lost to a simplex resting on the boundary (what
/// the Nelder-Mead search this replaces did). The fit only depends on each
/// N's count and mean, so points are pooled per N first. None for fewer
/// than 3 distinct N or non-finite values.
pub fn fit_gn(points: &[(f64, f64)]) -> Option<GnFit> {
    fit_gn_at(points, Precision::Fine)
}

/// How finely [`fit_gn_at`] searches: `Fine` for a fit that is reported,
/// `Coarse` (one grid point per decade of c, looser refinement, about a
/// tenth of the work) for the refits of a bootstrap, whose percentiles
/// need a few digits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    Fine,
    Coarse,
}

/// [`fit_gn`] at a chosen precision.
pub fn fit_gn_at(points: &[(f64, f64)], precision: Precision) -> Option<GnFit> {
    let (b_points, c_per_decade, tol) = match precision {
        Precision::Fine => (24, 4, 1e-10),
        Precision::Coarse => (12, 1, 1e-7),
    };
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
    let syy: f64 = groups.iter().map(|&(_, w, y)| w * y * y).sum();
    let m_max = groups.iter().map(|g| g.0 - 1.0).fold(0.0, f64::max);
    // Σ w (y - a x)² at the best a = Sxy / Sxx is Syy - Sxy² / Sxx.
    let sse = |b: f64, c: f64| -> f64 {
        let (mut xy, mut xx) = (0.0, 0.0);
        for &(n, w, y) in &groups {
            let x = gn(1.0, b, c, n);
            xy += w * x * y;
            xx += w * x * x;
        }
        if xx > 0.0 && xx.is_finite() {
            (syy - xy * xy / xx).max(0.0)
        } else {
            f64::INFINITY
        }
    };
    let best_b = |c: f64| -> (f64, f64) {
        let lo = b_min(c, m_max);
        // Just inside the feasible edge, out to a loss far beyond any
        // team's (b = 50: the second robot costs 50 times its work).
        let lo = lo + 1e-9 * (1.0 + lo.abs());
        let at = |t: f64| lo + (50.0 - lo) * t * t;
        minimise(|t| sse(at(t), c), 0.0, 1.0, b_points, tol).map_or((lo, f64::INFINITY), |(t, v)| (at(t), v))
    };
    // The profile over c: 0, then 1e-9 .. 10 at `c_per_decade` points per decade,
    // refined between the best point's neighbours (in log c; next to 0,
    // in c).
    let to_c = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            10f64.powf(-9.0 + 10.0 * t)
        }
    };
    let from_c = |c: f64| if c <= 0.0 { 0.0 } else { (c.log10() + 9.0) / 10.0 };
    let (mut t, mut best) = minimise(|t| best_b(to_c(t)).1, 0.0, 1.0, 10 * c_per_decade, tol)?;
    // minimise's grid point 0 is c = 0 and point 1 is c = 1e-9 .. : look
    // between c = 0 and the first positive grid value too.
    let first = to_c(1.0 / (10 * c_per_decade) as f64);
    if let Some((c0, v)) = minimise(|c| best_b(c).1, 0.0, first, 8, tol) {
        if v < best && c0 > 0.0 && c0 < first {
            (t, best) = (from_c(c0), v);
        }
    }
    let c = to_c(t);
    let b = best_b(c).0;
    if !best.is_finite() {
        return None;
    }
    let (mut xy, mut xx) = (0.0, 0.0);
    for &(n, w, y) in &groups {
        let x = gn(1.0, b, c, n);
        xy += w * x * y;
        xx += w * x * x;
    }
    Some(GnFit {
        a: xy / xx,
        b,
        c,
        sse: best + within.max(0.0),
        n_opt: gn_n_opt(b, c),
    })
}

/// The smallest b for which 1 + b m + c m² > 0 on [0, m_max] (c >= 0): the
/// denominator's vertex m = 1/√c binds when it lies inside the range,
/// otherwise its value at m_max.
fn b_min(c: f64, m_max: f64) -> f64 {
    if c > 0.0 && c.sqrt() * m_max >= 1.0 {
        -2.0 * c.sqrt()
    } else {
        -(1.0 + c * m_max * m_max) / m_max
    }
}

/// The minimum of `f` on [lo, hi]: the best of `points` + 1 evenly spaced
/// values, refined by golden section between that point's neighbours
/// down to `tol` of the range.
/// None when `f` is nowhere finite.
fn minimise(f: impl Fn(f64) -> f64, lo: f64, hi: f64, points: usize, tol: f64) -> Option<(f64, f64)> {
    let xs: Vec<f64> = (0..=points)
        .map(|k| lo + (hi - lo) * k as f64 / points as f64)
        .collect();
    let vs: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
    let i = (0..xs.len()).min_by(|&i, &j| vs[i].total_cmp(&vs[j]))?;
    if !vs[i].is_finite() {
        return None;
    }
    let (mut a, mut b) = (xs[i.saturating_sub(1)], xs[(i + 1).min(points)]);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while b - a > tol * (hi - lo) {
        if f1 <= f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - r * (b - a);
            f1 = f(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + r * (b - a);
            f2 = f(x2);
        }
    }
    [(xs[i], vs[i]), (x1, f1), (x2, f2)]
        .into_iter()
        .min_by(|p, q| p.1.total_cmp(&q.1))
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
    // The resamples are drawn in order from one stream, then refitted in
    // parallel and collected in that order: the same interval on any
    // number of threads.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws: Vec<Vec<Vec<usize>>> = (0..resamples)
        .map(|_| resample_indices(&lens, how, &mut rng))
        .collect();
    let mut opts: Vec<f64> = draws
        .par_iter()
        .filter_map(|idx| fit_gn_at(&points(Some(idx)), Precision::Coarse).map(|f| f.n_opt))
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
    use crate::analysis::fmt::LEVEL;
    use crate::analysis::stats::close;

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
        let ci = bootstrap_gn(&groups, Resample::Independent, 300, LEVEL, 4).unwrap();
        assert!(ci.resamples >= 290);
        // True optimum sqrt(1 + 0.9 / 0.02) = 6.78; fitted 6.67.
        assert!(ci.n_opt_lo < 6.67 && 6.78 < ci.n_opt_hi, "{ci:?}");
        assert!(ci.n_opt_lo > 4.0 && ci.n_opt_hi < 10.0, "{ci:?}");
        assert_eq!(
            Some(ci),
            bootstrap_gn(&groups, Resample::Independent, 300, LEVEL, 4)
        );
    }
}
