//! The numbers of `forage experiment lerman`, per world: per history
//! length the deviation of n from the model's fixed point n*(mu, h) and
//! from mu, the fluctuations and the half-way times; the four verdicts;
//! the rate-equation model run with the observation rates the runs
//! measured, and a least-squares fit of those rates as a check.
//! [`judge`] is a pure function of the per-h measures, tested on
//! constructed data.

use super::model::{self, Model};
use super::run::{read_options, Sample, RATES, SERIES};
use super::{Options, World};
use crate::analysis::fmt::{ALPHA, LEVEL};
use crate::analysis::paired::{self, Better, Obs, Paired, Side};
use crate::analysis::stats::{self, Summary};
use crate::engine::results::Manifest;
use crate::engine::table::{read_table, Table};
use crate::LabError;
use forage_core::scenario::LermanParams;
use std::collections::BTreeMap;
use std::path::Path;

/// Everything the report shows, as numbers.
pub struct Report {
    pub options: Options,
    pub manifest: Option<Manifest>,
    /// Runs in `series.csv`.
    pub runs: usize,
    /// One per world, in the options' order.
    pub worlds: Vec<WorldReport>,
}

/// One world's numbers.
pub struct WorldReport {
    pub world: World,
    pub analysis: Analysis,
    /// Mean n per h, and mean mu over every run, on the sample grid.
    pub n_curves: Vec<Vec<Summary>>,
    pub mu_all: Vec<f64>,
    /// The sample grid's times.
    pub times: Vec<f64>,
    pub model: Fitted,
    /// The SD of n robots choosing red independently with probability mu0.
    pub binomial_sd: f64,
}

/// Reads a lerman folder (its options, its series, its rates) and
/// computes the report's numbers.
pub fn report(dir: &Path) -> Result<Report, LabError> {
    let o = read_options(dir)?;
    let manifest = Manifest::read(dir).ok();
    let series = read_series(dir)?;
    let rates = read_rates(dir)?;
    let mut worlds = Vec::new();
    let mut runs = 0;
    for &w in &o.worlds {
        let per: Vec<PerH> = series
            .iter()
            .filter(|(x, _)| *x == w)
            .map(|(_, p)| p.clone())
            .collect();
        runs += per.iter().map(|p| p.runs.len()).sum::<usize>();
        worlds.push(world_report(&o, w, &per, &rates)?);
    }
    Ok(Report {
        options: o,
        manifest,
        runs,
        worlds,
    })
}

fn world_report(
    o: &Options,
    world: World,
    per: &[PerH],
    rates: &MeasuredRates,
) -> Result<WorldReport, LabError> {
    let an = analyse(o, per).map_err(|e| LabError::new(format!("the {} world: {e}", world.name())))?;
    let dt = o.sample_s;
    let steps = (o.t_end / dt).round() as usize;
    // Mean curves of n and mu per h, on the sample grid.
    let mean_curve = |p: &PerH, f: &dyn Fn(&Sample) -> f64| -> Vec<Summary> {
        (0..=steps)
            .map(|i| {
                let v: Vec<f64> = p
                    .runs
                    .values()
                    .filter_map(|s| s.get(i))
                    .map(f)
                    .filter(|x| x.is_finite())
                    .collect();
                stats::summary(&v, LEVEL)
            })
            .collect()
    };
    let n_curves: Vec<Vec<Summary>> = per.iter().map(|p| mean_curve(p, &|s| s.n_red)).collect();
    let mu_curves: Vec<Vec<Summary>> = per.iter().map(|p| mean_curve(p, &|s| s.mu_red)).collect();
    // The model's input: the measured mean mu(t) over every run.
    let mu_all: Vec<f64> = (0..=steps)
        .map(|i| {
            stats::mean(
                &mu_curves
                    .iter()
                    .map(|c| c[i].mean)
                    .filter(|x| x.is_finite())
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let measured: Vec<Option<(f64, f64)>> = per.iter().map(|p| rates.get(&(world, p.h)).copied()).collect();
    let model = fit_model(o, per, &n_curves, &mu_all, an.level, &measured);
    let times: Vec<f64> = (0..=steps).map(|i| i as f64 * dt).collect();
    let binomial_sd = (an.mu0 * (1.0 - an.mu0) / o.robots as f64).sqrt();
    Ok(WorldReport {
        world,
        analysis: an,
        n_curves,
        mu_all,
        times,
        model,
        binomial_sd,
    })
}

/// The model's fixed point n*(mu, h) with forage's default transition
/// function and the binomial sampling of a window of h.
pub fn n_star(mu: f64, h: u64) -> f64 {
    model::steady_state(
        &Model {
            history: h as f64,
            rate_pucks: 1.0,
            rate_robots: 1.0,
            n0: 0.5,
            f: LermanParams::default(),
            noise: true,
        },
        mu,
    )
}

/// One verdict: "supported", "contradicted" or "not resolved".
pub type Verdict = &'static str;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct PerH {
    pub h: u64,
    pub runs: BTreeMap<u64, Vec<Sample>>,
}

/// One history length's measures.
#[derive(Clone, Debug)]
pub struct HRow {
    pub h: u64,
    /// Mean of n - mu per run in the two steady windows, over runs.
    pub dev_before: Summary,
    pub dev_after: Summary,
    /// Mean of n - n*(mu, h) per run in the two steady windows (mu the
    /// run's window mean), over runs: claim 1.
    pub model_before: Summary,
    pub model_after: Summary,
    /// |n - mu| per run, averaged over the two steady windows, by
    /// replicate: claim 2.
    pub gap: BTreeMap<u64, f64>,
    /// SD of n per run in the first steady window, by replicate.
    pub sd_before: BTreeMap<u64, f64>,
    /// Time after the step for n (a 10 s trailing mean) to cross half-way
    /// to the new mix, by replicate; censored where it never did.
    pub half: BTreeMap<u64, Obs>,
    /// The SDs of n before the step summarised over replicates.
    pub sd_summary: Summary,
    /// The mean half-way time of the runs that crossed, and how many did.
    pub crossed_mean: f64,
    pub crossed: usize,
}

/// Everything the report shows.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub judgement: Judgement,
    pub rows: Vec<HRow>,
    /// Mean mu in the two steady windows, and the half-way level.
    pub mu0: f64,
    pub mu1: f64,
    pub level: f64,
    /// The verdicts from the first half of the replicates (the stability
    /// check), when there are at least 4.
    pub half_reps: Option<Vec<&'static str>>,
}

/// The second half of each phase: where the claims are judged.
pub fn windows(o: &Options) -> ((f64, f64), (f64, f64)) {
    (
        (o.t_step / 2.0, o.t_step),
        (o.t_step + (o.t_end - o.t_step) / 2.0, o.t_end),
    )
}

/// The seconds n is averaged over before the half-way crossing is looked
/// for (so a single robot's switch does not count as adaptation).
pub const SMOOTH_S: f64 = 10.0;

/// The verdicts on the four claims from the runs of each h (at least two
/// h, sorted by h; replicates paired by number across h).
pub fn analyse(o: &Options, per: &[PerH]) -> Result<Analysis, LabError> {
    if per.len() < 2 {
        return Err(LabError::new(
            "the lerman analysis needs at least two history lengths",
        ));
    }
    let (pre, post) = windows(o);
    let all: Vec<Sample> = per
        .iter()
        .flat_map(|p| p.runs.values().flatten().copied())
        .collect();
    let mu0 = window_mean(&all, pre.0, pre.1, |s| s.mu_red);
    let mu1 = window_mean(&all, post.0, post.1, |s| s.mu_red);
    let level = 0.5 * (mu0 + mu1);
    let smooth = (SMOOTH_S / o.sample_s).round().max(1.0) as usize;
    let mut rows = Vec::new();
    for p in per {
        let dev = |lo: f64, hi: f64| -> Vec<f64> {
            p.runs
                .values()
                .map(|s| window_mean(s, lo, hi, |x| x.n_red - x.mu_red))
                .filter(|x| x.is_finite())
                .collect()
        };
        let from_model = |lo: f64, hi: f64| -> Vec<f64> {
            p.runs
                .values()
                .map(|s| {
                    window_mean(s, lo, hi, |x| x.n_red) - n_star(window_mean(s, lo, hi, |x| x.mu_red), p.h)
                })
                .filter(|x| x.is_finite())
                .collect()
        };
        let gap: BTreeMap<u64, f64> = p
            .runs
            .iter()
            .map(|(rep, s)| {
                let g = |lo: f64, hi: f64| {
                    (window_mean(s, lo, hi, |x| x.n_red) - window_mean(s, lo, hi, |x| x.mu_red)).abs()
                };
                (*rep, 0.5 * (g(pre.0, pre.1) + g(post.0, post.1)))
            })
            .collect();
        let sd_before: BTreeMap<u64, f64> = p
            .runs
            .iter()
            .map(|(rep, s)| (*rep, window_sd(s, pre.0, pre.1)))
            .collect();
        let half: BTreeMap<u64, Obs> = p
            .runs
            .iter()
            .map(|(rep, s)| {
                let start = window_mean(s, pre.0, pre.1, |x| x.n_red);
                let n = trailing_mean(s, smooth);
                let t = s
                    .iter()
                    .zip(&n)
                    .filter(|(x, _)| x.t >= o.t_step)
                    .find(|(_, &v)| if level >= start { v >= level } else { v <= level })
                    .map(|(x, _)| x.t);
                let obs = match t {
                    Some(t) => Obs::finished(*rep, t - o.t_step),
                    None => Obs::censored(*rep, o.t_end - o.t_step),
                };
                (*rep, obs)
            })
            .collect();
        let sd_summary = stats::summary(&sd_before.values().copied().collect::<Vec<_>>(), LEVEL);
        let crossed: Vec<f64> = half
            .values()
            .filter(|x: &&Obs| x.finished)
            .map(|x| x.value)
            .collect();
        rows.push(HRow {
            h: p.h,
            sd_summary,
            crossed_mean: stats::mean(&crossed),
            crossed: crossed.len(),
            dev_before: stats::summary(&dev(pre.0, pre.1), LEVEL),
            dev_after: stats::summary(&dev(post.0, post.1), LEVEL),
            model_before: stats::summary(&from_model(pre.0, pre.1), LEVEL),
            model_after: stats::summary(&from_model(post.0, post.1), LEVEL),
            gap,
            sd_before,
            half,
        });
    }
    let judgement = judge(o, &rows);
    let half_reps = (o.reps >= 4).then(|| {
        let keep = o.reps / 2;
        let cut: Vec<PerH> = per
            .iter()
            .map(|p| PerH {
                h: p.h,
                runs: p
                    .runs
                    .iter()
                    .filter(|(r, _)| **r <= keep)
                    .map(|(r, s)| (*r, s.clone()))
                    .collect(),
            })
            .collect();
        let o2 = Options {
            reps: keep,
            ..o.clone()
        };
        analyse(&o2, &cut)
            .map(|a| a.judgement.verdicts.to_vec())
            .unwrap_or_default()
    });
    Ok(Analysis {
        judgement,
        rows,
        mu0,
        mu1,
        level,
        half_reps,
    })
}

/// The numbers behind the four verdicts.
#[derive(Clone, Debug)]
pub struct Judgement {
    pub verdicts: [Verdict; 4],
    /// Claim 1: whether every CI of mean n - n* lies inside the margin,
    /// the windows whose Bonferroni CI lies wholly outside it (h, window,
    /// mean), and how many intervals the correction covers.
    pub all_within: bool,
    pub outside: Vec<(u64, &'static str, f64)>,
    pub intervals: usize,
    /// The smallest and largest h.
    pub first_h: u64,
    pub last_h: u64,
    /// Claim 2: |n - mu| paired by replicate, their paired comparison and
    /// its Holm p.
    pub gap_first: Vec<f64>,
    pub gap_last: Vec<f64>,
    pub gap: Paired,
    pub gap_holm: f64,
    /// Claim 3: the SDs of n paired by replicate, their paired comparison
    /// (every SD "finished": only its time test, on the SDs, exists) and
    /// its Holm p.
    pub sd_first: Vec<f64>,
    pub sd_last: Vec<f64>,
    pub fluctuations: Paired,
    pub fluctuations_holm: f64,
    /// Claim 4: the half-way times of the smallest against the largest h
    /// by the paired policy (a run that never crossed is censored): which
    /// crosses in more runs, and which is faster where both crossed; the
    /// Holm p of each (finishing, time).
    pub adaptation: Paired,
    pub adaptation_holm: (f64, f64),
}

/// Values paired by replicate between two maps (both present and finite).
fn pairs(a: &BTreeMap<u64, f64>, b: &BTreeMap<u64, f64>) -> (Vec<f64>, Vec<f64>) {
    a.iter()
        .filter_map(|(r, x)| b.get(r).map(|y| (*x, *y)))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .unzip()
}

/// The four verdicts from the per-h measures. Claim 1 is an equivalence
/// test: supported when every 95% CI of mean n - n*(mu, h) (each h, both
/// windows) lies inside +-margin (an intersection-union test, level 5%
/// without correction), contradicted when one Bonferroni-corrected CI lies
/// wholly outside. Claims 2-4 compare the smallest and the largest h,
/// paired by replicate with the lab's paired policy ([`paired`]): |n - mu|
/// and the SDs by their time test; the half-way times by both tests, claim
/// 4 supported when one of them favours the smallest h (it crosses in more
/// runs, or faster where both crossed) and neither favours the largest,
/// contradicted the other way round, not resolved otherwise. Holm's
/// correction covers the four tests of claims 2-4.
pub fn judge(o: &Options, rows: &[HRow]) -> Judgement {
    let k = 2 * rows.len();
    let mut all_within = true;
    let mut outside = Vec::new();
    for r in rows {
        for (name, s) in [("before", &r.model_before), ("after", &r.model_after)] {
            all_within &= s.ci_lo.is_finite() && s.ci_lo > -o.margin && s.ci_hi < o.margin;
            // The Bonferroni interval: the same mean, a wider half-width.
            if s.n >= 2 && s.sd.is_finite() {
                let t = stats::t_quantile(1.0 - ALPHA / 2.0 / k as f64, (s.n - 1) as f64);
                let hw = t * s.sd / (s.n as f64).sqrt();
                if s.mean - hw > o.margin || s.mean + hw < -o.margin {
                    outside.push((r.h, name, s.mean));
                }
            }
        }
    }
    let v1 = if all_within {
        "supported"
    } else if !outside.is_empty() {
        "contradicted"
    } else {
        "not resolved"
    };
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let as_obs = |v: &[f64]| -> Vec<Obs> {
        v.iter()
            .enumerate()
            .map(|(i, x)| Obs::finished(i as u64, *x))
            .collect()
    };
    let (ga, gb) = pairs(&first.gap, &last.gap);
    let t_gap = paired::compare(&as_obs(&ga), &as_obs(&gb), Better::Lower);
    let (a, b) = pairs(&first.sd_before, &last.sd_before);
    let t_sd = paired::compare(&as_obs(&a), &as_obs(&b), Better::Lower);
    let common: Vec<u64> = first
        .half
        .keys()
        .filter(|r| last.half.contains_key(r))
        .copied()
        .collect();
    let sa: Vec<Obs> = common.iter().map(|r| first.half[r]).collect();
    let sb: Vec<Obs> = common.iter().map(|r| last.half[r]).collect();
    let t4 = paired::compare(&sa, &sb, Better::Lower);
    let holm = stats::holm(&[t_gap.time.p(), t_sd.time.p(), t4.finishing.p, t4.time.p()]);
    // A smaller value at the largest h (b) supports claims 2 and 3.
    let lower_at_last = |t: &Paired, p: f64| match t.time_verdict(p) {
        Side::B => "supported",
        Side::A => "contradicted",
        Side::Neither => "not resolved",
    };
    let v2 = lower_at_last(&t_gap, holm[0]);
    let v3 = lower_at_last(&t_sd, holm[1]);
    let sides = [t4.finishing_verdict(holm[2]), t4.time_verdict(holm[3])];
    let v4 = match (sides.contains(&Side::A), sides.contains(&Side::B)) {
        (true, false) => "supported",
        (false, true) => "contradicted",
        _ => "not resolved",
    };
    Judgement {
        verdicts: [v1, v2, v3, v4],
        all_within,
        outside,
        intervals: k,
        first_h: first.h,
        last_h: last.h,
        gap_first: ga,
        gap_last: gb,
        gap: t_gap,
        gap_holm: holm[0],
        sd_first: a,
        sd_last: b,
        fluctuations: t_sd,
        fluctuations_holm: holm[1],
        adaptation: t4,
        adaptation_holm: (holm[2], holm[3]),
    }
}

/// The mean of each sample's n over it and the `k - 1` before it (fewer
/// at the start; NaN samples skipped).
fn trailing_mean(s: &[Sample], k: usize) -> Vec<f64> {
    (0..s.len())
        .map(|i| {
            let v: Vec<f64> = s[i.saturating_sub(k - 1)..=i]
                .iter()
                .map(|x| x.n_red)
                .filter(|x| x.is_finite())
                .collect();
            stats::mean(&v)
        })
        .collect()
}

fn window_mean(s: &[Sample], lo: f64, hi: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let v: Vec<f64> = s
        .iter()
        .filter(|x| x.t >= lo && x.t < hi)
        .map(f)
        .filter(|x| x.is_finite())
        .collect();
    stats::mean(&v)
}

fn window_sd(s: &[Sample], lo: f64, hi: f64) -> f64 {
    let v: Vec<f64> = s
        .iter()
        .filter(|x| x.t >= lo && x.t < hi)
        .map(|x| x.n_red)
        .filter(|x| x.is_finite())
        .collect();
    stats::sd(&v)
}

/// Reads `series.csv` into runs per world and h (a folder from before the
/// two worlds has no `world` column: its runs are in the usual world).
fn read_series(dir: &Path) -> Result<Vec<(World, PerH)>, LabError> {
    let path = dir.join(SERIES);
    let series: Table =
        read_table(&path)?.ok_or_else(|| LabError::new(format!("{}: no {SERIES}", dir.display())))?;
    let cols = ["h", "rep", "t", "n_red", "mu_red"].map(|c| series.col(c));
    let [Some(ch), Some(crep), Some(ct), Some(cn), Some(cm)] = cols else {
        return Err(LabError::new(format!(
            "{}: expected the columns h, rep, t, n_red, mu_red",
            path.display()
        )));
    };
    let cw = series.col("world");
    let mut per: Vec<(World, PerH)> = Vec::new();
    for (line, r) in series.rows.iter().enumerate() {
        let bad = |c: &str| LabError::new(format!("{}:{}: `{c}` is not a number", path.display(), line + 2));
        let world = match cw {
            None => World::Homes,
            Some(c) => World::from_name(&r[c]).ok_or_else(|| {
                LabError::new(format!(
                    "{}:{}: `world` is `{}`; expected well-mixed or homes",
                    path.display(),
                    line + 2,
                    r[c]
                ))
            })?,
        };
        let h: u64 = r[ch].parse().map_err(|_| bad("h"))?;
        let rep: u64 = r[crep].parse().map_err(|_| bad("rep"))?;
        let t: f64 = r[ct].parse().map_err(|_| bad("t"))?;
        // NaN is written where nobody (or nothing) was counted.
        let n_red: f64 = r[cn].parse().map_err(|_| bad("n_red"))?;
        let mu_red: f64 = r[cm].parse().map_err(|_| bad("mu_red"))?;
        let i = match per.iter().position(|(w, p)| *w == world && p.h == h) {
            Some(i) => i,
            None => {
                per.push((
                    world,
                    PerH {
                        h,
                        runs: BTreeMap::new(),
                    },
                ));
                per.len() - 1
            }
        };
        per[i]
            .1
            .runs
            .entry(rep)
            .or_default()
            .push(Sample { t, n_red, mu_red });
    }
    per.sort_by_key(|(_, p)| p.h);
    Ok(per)
}

/// The mean observation rates (pucks, teammates) per world and h.
type MeasuredRates = BTreeMap<(World, u64), (f64, f64)>;

/// Reads `rates.csv`: the mean observation rates (pucks, teammates; per
/// robot per second) of each world and h. A folder without it (from
/// before the rates were recorded) gives none: the model is then fitted
/// only.
fn read_rates(dir: &Path) -> Result<MeasuredRates, LabError> {
    let path = dir.join(RATES);
    let mut sums: BTreeMap<(World, u64), (f64, f64, usize)> = BTreeMap::new();
    let Some(t) = read_table(&path)? else {
        return Ok(BTreeMap::new());
    };
    let cols = ["world", "h", "puck_rate", "robot_rate"].map(|c| t.col(c));
    let [Some(cw), Some(ch), Some(cp), Some(cr)] = cols else {
        return Err(LabError::new(format!(
            "{}: expected the columns world, h, puck_rate, robot_rate",
            path.display()
        )));
    };
    for (line, r) in t.rows.iter().enumerate() {
        let bad = |c: &str| LabError::new(format!("{}:{}: `{c}` is not valid", path.display(), line + 2));
        let w = World::from_name(&r[cw]).ok_or_else(|| bad("world"))?;
        let h: u64 = r[ch].parse().map_err(|_| bad("h"))?;
        let p: f64 = r[cp].parse().map_err(|_| bad("puck_rate"))?;
        let q: f64 = r[cr].parse().map_err(|_| bad("robot_rate"))?;
        let e = sums.entry((w, h)).or_insert((0.0, 0.0, 0));
        e.0 += p;
        e.1 += q;
        e.2 += 1;
    }
    Ok(sums
        .into_iter()
        .map(|(k, (p, q, n))| (k, (p / n as f64, q / n as f64)))
        .collect())
}

/// The rate-equation model with the measured observation rates (the
/// prediction), and a least-squares fit of one pair of rates to all mean
/// curves (a check: a fitted rate at a bound of its search means the model
/// does not describe the runs, and is reported so, never as a fit).
pub struct Fitted {
    /// The measured rates per h (pucks, teammates), when recorded.
    pub measured: Vec<Option<(f64, f64)>>,
    /// The model's n(t) per h on the sample grid (measured rates; the
    /// fitted ones where none were recorded), and its half-way time.
    pub curves: Vec<Vec<f64>>,
    pub half: Vec<f64>,
    /// The fit.
    pub rate_p: f64,
    pub rate_r: f64,
    pub sse: f64,
    /// Which fitted rates stopped at a bound of the search (pucks, teammates).
    pub at_bound: (bool, bool),
}

impl Fitted {
    /// Whether the fit is no fit: a rate stopped at a bound of its search.
    pub fn mis_specified(&self) -> bool {
        self.at_bound.0 || self.at_bound.1
    }
}

fn fit_model(
    o: &Options,
    per: &[PerH],
    n_curves: &[Vec<Summary>],
    mu_all: &[f64],
    level: f64,
    measured: &[Option<(f64, f64)>],
) -> Fitted {
    let dt = o.sample_s;
    let mu_fn = |t: f64| -> f64 {
        let i = ((t / dt).floor().max(0.0) as usize).min(mu_all.len().saturating_sub(1));
        mu_all.get(i).copied().filter(|x| x.is_finite()).unwrap_or(0.5)
    };
    let n0 = o.robots.div_ceil(2) as f64 / o.robots.max(1) as f64;
    let template = Model {
        history: 1.0,
        rate_pucks: 1.0,
        rate_robots: 1.0,
        n0,
        f: LermanParams::default(),
        noise: true,
    };
    let fit_curves: Vec<(f64, f64, Vec<f64>)> = per
        .iter()
        .zip(n_curves)
        .map(|(p, c)| (p.h as f64, n0, c.iter().map(|s| s.mean).collect()))
        .collect();
    let (rate_p, rate_r, sse) = model::fit_rates(&template, &fit_curves, &mu_fn, dt);
    let (pre, _) = windows(o);
    let mut curves = Vec::new();
    let mut half = Vec::new();
    for (p, m) in per.iter().zip(measured) {
        let (rp, rr) = m.unwrap_or((rate_p, rate_r));
        let m = Model {
            history: p.h as f64,
            rate_pucks: rp,
            rate_robots: rr,
            ..template.clone()
        };
        let fine = model::integrate(&m, &mu_fn, o.t_end, dt / 5.0);
        let c: Vec<f64> = fine.iter().step_by(5).copied().collect();
        let i0 = ((pre.0 / dt) as usize).min(c.len().saturating_sub(1));
        let i1 = ((pre.1 / dt) as usize).min(c.len());
        let start = stats::mean(&c[i0..i1.max(i0)]);
        half.push(model::crossing(&c, dt, o.t_step, start, level).map_or(f64::NAN, |t| t - o.t_step));
        curves.push(c);
    }
    Fitted {
        measured: measured.to_vec(),
        curves,
        half,
        rate_p,
        rate_r,
        sse,
        at_bound: (model::at_bound(rate_p), model::at_bound(rate_r)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// A run of n against the mix: mu = 0.3 then 0.8 (from `t_step`); n
    /// follows the model's n*(mu, h) + `bias` with time constant `tau` and
    /// independent noise of SD `noise` each sample.
    fn run(o: &Options, h: u64, tau: f64, noise: f64, bias: f64, seed: u64) -> Vec<Sample> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut n: f64 = o.red_before;
        let (before, after) = (n_star(o.red_before, h), n_star(o.red_after, h));
        (0..=(o.t_end / o.sample_s) as usize)
            .map(|i| {
                let t = i as f64 * o.sample_s;
                let mu = if t < o.t_step { o.red_before } else { o.red_after };
                let star = if t < o.t_step { before } else { after };
                n += (star + bias - n) * (o.sample_s / tau).min(1.0);
                let e: f64 = rng.random_range(-1.0..1.0) * noise * 3f64.sqrt();
                Sample {
                    t,
                    n_red: (n + e).clamp(0.0, 1.0),
                    mu_red: mu,
                }
            })
            .collect()
    }

    /// The runs of history length `h` whose n follows n*(mu, `like`).
    fn per_h(o: &Options, (h, like): (u64, u64), tau: f64, noise: f64, bias: f64) -> PerH {
        PerH {
            h,
            runs: (1..=o.reps)
                .map(|r| (r, run(o, like, tau, noise, bias, r * 7 + h)))
                .collect(),
        }
    }

    fn options() -> Options {
        Options {
            histories: vec![2, 20],
            // 16: the half check's 8 pairs can reach an exact Wilcoxon p of
            // 2 / 2^8, significant after Holm over the three tests (6 pairs
            // cannot: 2 / 2^6 x 3 > 0.05).
            reps: 16,
            t_step: 200.0,
            t_end: 400.0,
            ..Options::full()
        }
    }

    fn verdicts(a: &Analysis) -> Vec<&'static str> {
        a.judgement.verdicts.to_vec()
    }

    fn claims(o: &Options, a: &Analysis) -> Vec<super::super::Claim> {
        super::super::render::claims(o, a)
    }

    /// Constructed data where every claim holds: n follows the model's
    /// n*(mu, h) (closer to mu at the larger h), the larger h fluctuates
    /// less and follows the step more slowly.
    #[test]
    fn every_claim_supported_when_the_data_say_so() {
        let o = options();
        let per = [
            per_h(&o, (2, 2), 3.0, 0.08, 0.0),
            per_h(&o, (20, 20), 30.0, 0.03, 0.0),
        ];
        let a = analyse(&o, &per).unwrap();
        assert_eq!(verdicts(&a), ["supported"; 4], "{:#?}", claims(&o, &a));
        // Half of the replicates say the same here.
        assert_eq!(a.half_reps.as_deref(), Some(&["supported"; 4][..]));
        // The half-way times: every h = 2 run crossed before its h = 20 pair.
        for (rep, x) in &a.rows[0].half {
            let y = a.rows[1].half[rep];
            assert!(
                x.finished && y.finished && x.value < y.value,
                "{rep}: {x:?} {y:?}"
            );
        }
    }

    /// n stuck 0.25 above the model contradicts agreement; the same
    /// dynamics at both h (both as the model has h = 2) resolve nothing
    /// about h.
    #[test]
    fn a_biased_team_contradicts_the_model_and_equal_h_resolve_nothing() {
        let o = options();
        let per = [
            per_h(&o, (2, 2), 5.0, 0.05, 0.25),
            per_h(&o, (20, 2), 5.0, 0.05, 0.25),
        ];
        let a = analyse(&o, &per).unwrap();
        assert_eq!(
            verdicts(&a),
            ["contradicted", "not resolved", "not resolved", "not resolved"],
            "{:#?}",
            claims(&o, &a)
        );
        assert!(
            claims(&o, &a)[0]
                .evidence
                .contains("outside it (Bonferroni over 4)"),
            "{}",
            claims(&o, &a)[0].evidence
        );
    }

    /// A run whose n never reaches half-way is censored, never counted as
    /// adapted: h = 20 never adapts, so h = 2 is faster in every pair.
    #[test]
    fn runs_that_never_adapt_are_censored() {
        let o = options();
        let per = [
            per_h(&o, (2, 2), 3.0, 0.03, 0.0),
            per_h(&o, (20, 20), 1e9, 0.03, 0.0),
        ];
        let a = analyse(&o, &per).unwrap();
        assert!(
            a.rows[1].half.values().all(|x| !x.finished),
            "{:?}",
            a.rows[1].half
        );
        let c = claims(&o, &a);
        assert_eq!(c[3].verdict, "supported", "{}", c[3].evidence);
        // The finishing test decides (h = 2 alone crossed in every pair);
        // no time is compared, and the evidence says so.
        for want in [
            "only h = 2 crossed in 16 pairs, only h = 20 in 0",
            "h = 20 did not cross in 16 of 16 runs; no pair where both crossed",
        ] {
            assert!(c[3].evidence.contains(want), "{want}: {}", c[3].evidence);
        }
    }

    #[test]
    fn one_history_length_is_refused() {
        let o = options();
        let e = analyse(&o, &[per_h(&o, (2, 2), 3.0, 0.05, 0.0)]).unwrap_err();
        assert!(e.to_string().contains("at least two history lengths"), "{e}");
    }
}
