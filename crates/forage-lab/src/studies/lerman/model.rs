//! The rate-equation model of Lerman, Jones, Galstyan & Mataric 2006
//! (IJRR 25(3), "Analysis of dynamic task allocation in multi-robot
//! systems") for forage's `lerman` strategy with two kinds, integrated
//! numerically (docs/allocation.md, "Lerman: the switching rule and its
//! source").
//!
//! n(t) is the fraction of robots foraging kind 0 ("red"), mu(t) the
//! fraction of red pucks in play. Every robot observes pucks at rate
//! `rate_pucks` and teammates at rate `rate_robots` (per second) and keeps
//! the last h of each, so its estimates are averages over the recent past:
//! m(t) = the mean of mu over the last h / rate_pucks seconds, and
//! r(t) = the mean of n over the last h / rate_robots seconds (before a
//! window has filled, the mean of what was seen since the start). On each
//! observation (rate rate_pucks + rate_robots) a green robot turns red
//! with probability f(m - r) and a red one green with f(r - m), f the
//! strategy's transition function:
//!
//!   dn/dt = (rate_pucks + rate_robots) ((1 - n) <f(M/h - R/h)> - n <f(R/h - M/h)>)
//!
//! With `noise`, M ~ Binomial(h, m) and R ~ Binomial(h, r) are the red
//! counts in the two windows and <.> the expectation over them (a finite
//! window samples the mix); without it M/h = m and R/h = r. With the
//! default f(d) = [d]+ the fixed point without noise is n = mu; with noise
//! it lies between mu and 1/2 and approaches mu as h grows, and a longer
//! history delays the estimates, so after a step change in mu the robots
//! follow more slowly. The equations describe the mean; the simulation's
//! fluctuations around it are measured, not modelled.

use forage_core::scenario::LermanParams;

/// The model's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// History length h (observations remembered of each stream).
    pub history: f64,
    /// Puck and teammate observations per robot per second.
    pub rate_pucks: f64,
    pub rate_robots: f64,
    /// n at time 0.
    pub n0: f64,
    /// The transition function f (`rule`, `epsilon`, `alpha`; the window
    /// length is `history` above).
    pub f: LermanParams,
    /// Average f over the binomial sampling of a window of h observations.
    pub noise: bool,
}

impl Model {
    /// <f(M/h - R/h)> for windows of mean m (pucks) and r (robots): the
    /// probability that one decision turns a green robot red (and, with m
    /// and r swapped for their complements, a red one green).
    pub fn rate_to_red(&self, m: f64, r: f64) -> f64 {
        let h = self.history.round().max(1.0) as usize;
        if !self.noise || self.history < 1.0 {
            return self.f.switch_probability(m - r);
        }
        let pm = binomial_pmf(h, m);
        let pr = binomial_pmf(h, r);
        let mut e = 0.0;
        for (j, a) in pm.iter().enumerate() {
            for (k, b) in pr.iter().enumerate() {
                e += a * b * self.f.switch_probability((j as f64 - k as f64) / h as f64);
            }
        }
        e
    }
}

/// The model's fixed point n*(mu, h) for a constant mix mu: where the
/// flows balance, (1 - n) <f(M/h - R/h)> = n <f(R/h - M/h)> with the
/// windows' means m = mu and r = n. It does not depend on the observation
/// rates (they scale both flows alike). The flow is positive below the
/// root and negative above it (more red robots see more red teammates), so
/// bisection on [0, 1] finds it; 60 halvings pin it to 1e-15.
pub fn steady_state(model: &Model, mu: f64) -> f64 {
    let flow = |n: f64| (1.0 - n) * model.rate_to_red(mu, n) - n * model.rate_to_red(1.0 - mu, 1.0 - n);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if flow(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// P(X = k), k = 0..=n, for X ~ Binomial(n, p) (p clamped to [0, 1]).
pub fn binomial_pmf(n: usize, p: f64) -> Vec<f64> {
    let p = p.clamp(0.0, 1.0);
    let mut out = vec![0.0; n + 1];
    if p == 0.0 || p == 1.0 {
        out[if p == 0.0 { 0 } else { n }] = 1.0;
        return out;
    }
    // Recurrence P(k + 1) = P(k) (n - k) / (k + 1) p / (1 - p) from P(0).
    out[0] = (1.0 - p).powi(n as i32);
    for k in 0..n {
        out[k + 1] = out[k] * (n - k) as f64 / (k + 1) as f64 * p / (1.0 - p);
    }
    out
}

/// Integrates the model over `0..=t_end` with step `dt`, mu given as a
/// function of time; returns n at every step (`t = i * dt`).
pub fn integrate(m: &Model, mu: &dyn Fn(f64) -> f64, t_end: f64, dt: f64) -> Vec<f64> {
    let steps = (t_end / dt).round().max(0.0) as usize;
    let mut n = vec![m.n0; steps + 1];
    // Prefix sums of mu and n (trapezoids) for the window means.
    let mut mu_sum = vec![0.0; steps + 1];
    let mut n_sum = vec![0.0; steps + 1];
    let mus: Vec<f64> = (0..=steps).map(|i| mu(i as f64 * dt)).collect();
    let tau_p = if m.rate_pucks > 0.0 {
        m.history / m.rate_pucks
    } else {
        f64::INFINITY
    };
    let tau_r = if m.rate_robots > 0.0 {
        m.history / m.rate_robots
    } else {
        f64::INFINITY
    };
    let rate = m.rate_pucks + m.rate_robots;
    let window_mean = |sum: &[f64], vals: &[f64], i: usize, tau: f64| -> f64 {
        // Mean over [t - tau, t] (or [0, t] while t < tau) of the sampled values.
        let k = if tau.is_finite() {
            (tau / dt).round().max(1.0) as usize
        } else {
            i
        };
        let k = k.min(i);
        if k == 0 {
            return vals[i];
        }
        (sum[i] - sum[i - k]) / (k as f64 * dt)
    };
    for i in 0..steps {
        let mi = window_mean(&mu_sum, &mus, i, tau_p);
        let ri = window_mean(&n_sum, &n, i, tau_r);
        let up = m.rate_to_red(mi, ri);
        let down = m.rate_to_red(1.0 - mi, 1.0 - ri);
        let dn = rate * ((1.0 - n[i]) * up - n[i] * down);
        n[i + 1] = (n[i] + dt * dn).clamp(0.0, 1.0);
        mu_sum[i + 1] = mu_sum[i] + 0.5 * dt * (mus[i] + mus[i + 1]);
        n_sum[i + 1] = n_sum[i] + 0.5 * dt * (n[i] + n[i + 1]);
    }
    n
}

/// The first time at or after `from` when `series` (sampled every `dt`
/// from 0) has crossed `level` in the direction from `start` to `level`;
/// None if it never does.
pub fn crossing(series: &[f64], dt: f64, from: f64, start: f64, level: f64) -> Option<f64> {
    let i0 = (from / dt).ceil().max(0.0) as usize;
    let up = level >= start;
    series
        .iter()
        .enumerate()
        .skip(i0)
        .find(|(_, &x)| if up { x >= level } else { x <= level })
        .map(|(i, _)| i as f64 * dt)
}

/// The bounds of [`fit_rates`]'s search, per second: a fitted rate at one
/// of them is no fit.
pub const RATE_BOUNDS: (f64, f64) = (0.005, 5.0);

/// Whether a fitted rate stopped at a bound of the search.
pub fn at_bound(rate: f64) -> bool {
    let (lo, hi) = RATE_BOUNDS;
    (rate / lo - 1.0).abs() < 1e-6 || (rate / hi - 1.0).abs() < 1e-6
}

/// Fits the two observation rates by least squares of the model's n(t)
/// against observed mean curves, one per history length, all at once
/// (a log-spaced grid search over 0.005..5 per second, then a pattern
/// search from its best point within the same bounds).
/// `curves`: (h, n0, samples of mean n every `dt` from 0). Returns
/// (rate_pucks, rate_robots, sse).
pub fn fit_rates(
    template: &Model,
    curves: &[(f64, f64, Vec<f64>)],
    mu: &dyn Fn(f64) -> f64,
    dt: f64,
) -> (f64, f64, f64) {
    let sse = |rp: f64, rr: f64| -> f64 {
        curves
            .iter()
            .map(|(h, n0, obs)| {
                let t_end = (obs.len().saturating_sub(1)) as f64 * dt;
                let model = Model {
                    history: *h,
                    rate_pucks: rp,
                    rate_robots: rr,
                    n0: *n0,
                    ..template.clone()
                };
                let sub = 2usize;
                let pred = integrate(&model, mu, t_end, dt / sub as f64);
                obs.iter()
                    .enumerate()
                    .filter(|(_, o)| o.is_finite())
                    .map(|(i, o)| (pred[(i * sub).min(pred.len() - 1)] - o).powi(2))
                    .sum::<f64>()
            })
            .sum()
    };
    let mut best = (f64::NAN, f64::NAN, f64::INFINITY);
    let search = |lo: f64, hi: f64, k: usize, best: &mut (f64, f64, f64)| {
        let (llo, lhi) = (lo.ln(), hi.ln());
        for i in 0..k {
            for j in 0..k {
                let rp = (llo + (lhi - llo) * i as f64 / (k - 1) as f64).exp();
                let rr = (llo + (lhi - llo) * j as f64 / (k - 1) as f64).exp();
                let e = sse(rp, rr);
                if e < best.2 {
                    *best = (rp, rr, e);
                }
            }
        }
    };
    let (lo, hi) = RATE_BOUNDS;
    search(lo, hi, 10, &mut best);
    // Then a pattern search in log space from the best grid point, within
    // the grid's bounds (a rate the data cannot pin down stops at a bound
    // instead of drifting on).
    let (mut lp, mut lr) = (best.0.ln(), best.1.ln());
    let inside = |x: f64| x >= lo.ln() - 1e-12 && x <= hi.ln() + 1e-12;
    let mut step: f64 = 0.5;
    while step > 1e-3 {
        let mut moved = false;
        for (dp, dr) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            if !inside(lp + dp) || !inside(lr + dr) {
                continue;
            }
            let e = sse((lp + dp).exp(), (lr + dr).exp());
            if e < best.2 {
                best = ((lp + dp).exp(), (lr + dr).exp(), e);
                lp += dp;
                lr += dr;
                moved = true;
            }
        }
        if !moved {
            step /= 2.0;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With mu constant n relaxes to mu; with (almost) no history the
    /// equation is dn/dt = rate (mu - n)(1 - n) for n < mu, integrated here
    /// independently with a much finer step.
    #[test]
    fn relaxes_to_mu_and_matches_the_undelayed_ode() {
        let m = Model {
            history: 1e-9,
            rate_pucks: 0.2,
            rate_robots: 0.2,
            n0: 0.5,
            f: LermanParams::default(),
            noise: false,
        };
        let n = integrate(&m, &|_| 0.8, 200.0, 0.01);
        assert!((n.last().unwrap() - 0.8).abs() < 1e-3, "{}", n.last().unwrap());
        // Undelayed: dn/dt = 0.4 (0.8 - n)(1 - n).
        let mut x: f64 = 0.5;
        let dt = 0.001;
        for _ in 0..(20.0 / dt) as usize {
            x += dt * 0.4 * (0.8 - x) * (1.0 - x);
        }
        assert!((n[2000] - x).abs() < 2e-3, "{} vs {x}", n[2000]);
    }

    /// A longer history delays the response to a step in mu.
    #[test]
    fn longer_history_adapts_later() {
        let mu = |t: f64| if t < 100.0 { 0.3 } else { 0.7 };
        let mut last = 0.0;
        for h in [1.0, 5.0, 20.0, 50.0] {
            let m = Model {
                history: h,
                rate_pucks: 0.3,
                rate_robots: 0.3,
                n0: 0.3,
                f: LermanParams::default(),
                noise: true,
            };
            let n = integrate(&m, &mu, 600.0, 0.05);
            let t = crossing(&n, 0.05, 100.0, 0.3, 0.5).expect("crosses");
            assert!(t > last, "h = {h}: {t} <= {last}");
            last = t;
        }
    }

    /// The fit recovers the rates that generated the curves.
    #[test]
    fn fit_recovers_the_generating_rates() {
        let mu = |t: f64| if t < 150.0 { 0.3 } else { 0.7 };
        let dt = 1.0;
        let curves: Vec<(f64, f64, Vec<f64>)> = [2.0, 10.0, 30.0]
            .iter()
            .map(|&h| {
                let m = Model {
                    history: h,
                    rate_pucks: 0.12,
                    rate_robots: 0.4,
                    n0: 0.5,
                    f: LermanParams::default(),
                    noise: true,
                };
                let fine = integrate(&m, &mu, 400.0, dt / 5.0);
                (h, 0.5, fine.iter().step_by(5).copied().collect())
            })
            .collect();
        let template = Model {
            history: 1.0,
            rate_pucks: 1.0,
            rate_robots: 1.0,
            n0: 0.5,
            f: LermanParams::default(),
            noise: true,
        };
        let (rp, rr, sse) = fit_rates(&template, &curves, &mu, dt);
        assert!(
            (rp / 0.12 - 1.0).abs() < 0.25 && (rr / 0.4 - 1.0).abs() < 0.25,
            "{rp} {rr} {sse}"
        );
    }

    /// The fixed point: n = mu without noise; with noise and h = 1 the
    /// closed form sqrt(mu) / (sqrt(mu) + sqrt(1 - mu)); and the end of a
    /// long integration at h = 10.
    #[test]
    fn steady_state_matches_closed_forms_and_the_integration() {
        let model = |h: f64, noise: bool| Model {
            history: h,
            rate_pucks: 0.5,
            rate_robots: 0.5,
            n0: 0.5,
            f: LermanParams::default(),
            noise,
        };
        for mu in [0.2, 0.5, 0.8] {
            assert!((steady_state(&model(10.0, false), mu) - mu).abs() < 1e-9);
            let closed = mu.sqrt() / (mu.sqrt() + (1.0 - mu).sqrt());
            assert!(
                (steady_state(&model(1.0, true), mu) - closed).abs() < 1e-9,
                "{mu}"
            );
        }
        let m = model(10.0, true);
        let n = integrate(&m, &|_| 0.8, 2000.0, 0.05);
        let star = steady_state(&m, 0.8);
        assert!(
            (n.last().unwrap() - star).abs() < 2e-3,
            "{} vs {star}",
            n.last().unwrap()
        );
        // An ideal observer simulated with independent windows of 10
        // settled at 0.722 for mu = 0.8; the model's point is 0.728.
        assert!((star - 0.728).abs() < 0.001, "{star}");
    }

    /// The fit against an independent search: an exhaustive 30 x 30 log
    /// grid over the same bounds finds no pair of rates with a smaller SSE
    /// than the fit's; and curves made with a puck rate below the search's
    /// lower bound (0.002 /s) leave the fitted rate at that bound, which
    /// [`at_bound`] reports (a mis-specified model, not a fit).
    #[test]
    fn the_fit_is_no_worse_than_an_independent_grid_and_flags_its_bounds() {
        let mu = |t: f64| if t < 150.0 { 0.3 } else { 0.7 };
        let dt = 1.0;
        let curves_for = |rp: f64, rr: f64| -> Vec<(f64, f64, Vec<f64>)> {
            [2.0, 10.0]
                .iter()
                .map(|&h| {
                    let m = Model {
                        history: h,
                        rate_pucks: rp,
                        rate_robots: rr,
                        n0: 0.5,
                        f: LermanParams::default(),
                        noise: true,
                    };
                    let fine = integrate(&m, &mu, 300.0, dt / 5.0);
                    (h, 0.5, fine.iter().step_by(5).copied().collect())
                })
                .collect()
        };
        let template = Model {
            history: 1.0,
            rate_pucks: 1.0,
            rate_robots: 1.0,
            n0: 0.5,
            f: LermanParams::default(),
            noise: true,
        };
        let curves = curves_for(0.2, 0.05);
        let (rp, rr, sse) = fit_rates(&template, &curves, &mu, dt);
        assert!(!at_bound(rp) && !at_bound(rr), "{rp} {rr}");
        let sse_of = |rp: f64, rr: f64| -> f64 {
            curves
                .iter()
                .map(|(h, n0, obs)| {
                    let m = Model {
                        history: *h,
                        rate_pucks: rp,
                        rate_robots: rr,
                        n0: *n0,
                        ..template.clone()
                    };
                    let pred = integrate(&m, &mu, 300.0, dt / 2.0);
                    obs.iter()
                        .enumerate()
                        .map(|(i, o)| (pred[2 * i] - o).powi(2))
                        .sum::<f64>()
                })
                .sum()
        };
        let (lo, hi) = (RATE_BOUNDS.0.ln(), RATE_BOUNDS.1.ln());
        let grid = |i: usize| (lo + (hi - lo) * i as f64 / 29.0).exp();
        let best = (0..30)
            .flat_map(|i| (0..30).map(move |j| (i, j)))
            .map(|(i, j)| sse_of(grid(i), grid(j)))
            .fold(f64::INFINITY, f64::min);
        assert!(sse <= best + 1e-9, "fit SSE {sse} > grid's {best}");
        let (rp, _, _) = fit_rates(&template, &curves_for(0.002, 0.05), &mu, dt);
        assert!(at_bound(rp), "{rp}");
    }

    /// The binomial weights sum to 1 and have mean n p.
    #[test]
    fn binomial_weights() {
        for (n, p) in [(1, 0.3), (5, 0.5), (40, 0.8), (7, 0.0), (7, 1.0)] {
            let w = binomial_pmf(n, p);
            let total: f64 = w.iter().sum();
            let mean: f64 = w.iter().enumerate().map(|(k, x)| k as f64 * x).sum();
            assert!((total - 1.0).abs() < 1e-12, "{n} {p}: {total}");
            assert!((mean - n as f64 * p).abs() < 1e-9, "{n} {p}: {mean}");
        }
    }

    /// With h = 1 and sampling noise a decision turns a green robot red
    /// only when it saw a red puck and a green robot: rate m (1 - r). The
    /// steady state of (1 - n)^2 mu = n^2 (1 - mu) is
    /// n = sqrt(mu) / (sqrt(mu) + sqrt(1 - mu)); the bias towards 1/2
    /// shrinks as h grows.
    #[test]
    fn sampling_noise_biases_small_windows_towards_one_half() {
        let model = |h: f64| Model {
            history: h,
            rate_pucks: 0.5,
            rate_robots: 0.5,
            n0: 0.5,
            f: LermanParams::default(),
            noise: true,
        };
        assert!((model(1.0).rate_to_red(0.8, 0.3) - 0.8 * 0.7).abs() < 1e-12);
        let mu = 0.8f64;
        let closed = mu.sqrt() / (mu.sqrt() + (1.0 - mu).sqrt());
        let n = integrate(&model(1.0), &|_| mu, 400.0, 0.05);
        assert!(
            (n.last().unwrap() - closed).abs() < 2e-3,
            "{} vs {closed}",
            n.last().unwrap()
        );
        let mut last_gap = f64::INFINITY;
        for h in [1.0, 2.0, 5.0, 20.0] {
            let n = integrate(&model(h), &|_| mu, 800.0, 0.05);
            let gap = mu - n.last().unwrap();
            assert!(
                gap > 0.0 && gap < last_gap,
                "h = {h}: gap {gap} (before {last_gap})"
            );
            last_gap = gap;
        }
        assert!(last_gap < 0.08, "{last_gap}");
    }
}
