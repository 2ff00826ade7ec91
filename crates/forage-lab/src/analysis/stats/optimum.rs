//! Where the minimum of a curve lies: bootstrap intervals of the argmin
//! of group means over an ordered grid.

use super::describe::{mean, resample_mean};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

/// How the groups of a curve are resampled by the bootstraps below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resample {
    /// Each group on its own (independent runs per grid point).
    Independent,
    /// The same row indices in every group (group i's j-th value shares a
    /// seed with every other group's j-th value; all groups equally long).
    Paired,
}

pub(super) fn resample_indices(lens: &[usize], how: Resample, rng: &mut ChaCha8Rng) -> Vec<Vec<usize>> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fmt::LEVEL;
    use crate::analysis::stats::{close, percentile};

    #[test]
    fn percentile_and_argmin() {
        let xs = [1.0, 2.0, 3.0, 4.0];
        close(percentile(&xs, 0.5), 2.5, 1e-12);
        close(percentile(&xs, 0.0), 1.0, 1e-12);
        close(percentile(&xs, 1.0), 4.0, 1e-12);
        let groups = vec![vec![10.0, 11.0], vec![1.0, 2.0], vec![10.0, 12.0]];
        assert_eq!(bootstrap_argmin(&groups, 100, 1), vec![0, 100, 0]);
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
            let ci = bootstrap_argmin_ci(&groups, how, 2000, LEVEL, 9).unwrap();
            assert_eq!(ci.best, 1);
            assert_eq!(ci.counts.iter().sum::<usize>(), 2000);
            assert_eq!((ci.counts[0], ci.counts[3]), (0, 0));
            assert!(ci.lo >= 1 && ci.hi <= 2 && ci.lo <= ci.hi, "{ci:?}");
            assert_eq!(
                Some(ci.clone()),
                bootstrap_argmin_ci(&groups, how, 2000, LEVEL, 9)
            );
        }
        // A clear minimum gives a one-point interval.
        let groups = vec![vec![10.0, 11.0], vec![1.0, 2.0], vec![10.0, 12.0]];
        let ci = bootstrap_argmin_ci(&groups, Resample::Independent, 100, LEVEL, 1).unwrap();
        assert_eq!((ci.lo, ci.hi, ci.best), (1, 1, 1));
        assert!(bootstrap_argmin_ci(&[vec![], vec![1.0]], Resample::Paired, 10, LEVEL, 1).is_none());
    }
}
