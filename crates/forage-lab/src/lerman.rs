//! `forage experiment lerman`: Lerman, Jones, Galstyan & Mataric 2006
//! (IJRR 25(3)) on forage. Robots running the `lerman` strategy forage two
//! kinds in a continuous mission (a delivered puck respawns, so the mix in
//! play stays fixed); at `t_step` a `kind_fractions` event changes the mix
//! in a step (the free pucks are re-drawn at once). Three claims of the
//! paper are tested, each with a verdict, beside the rate equations
//! integrated numerically ([`crate::lerman_model`]):
//!
//! 1. the fraction of robots on each kind tracks the fraction of pucks of
//!    that kind;
//! 2. its fluctuations fall as the history length h grows;
//! 3. after a step change, adaptation takes longer as h grows.
//!
//! The runs are a plan (common seeds: every h meets the same layouts)
//! executed here rather than by [`crate::exec`], because the analysis needs
//! each run's time series (the fraction of robots on red, and of red pucks,
//! sampled every `sample_s`), written to `series.csv`. The analysis
//! ([`analyse`]) is a pure function of those series, tested on constructed
//! data.

use crate::compare::{fixed as fmt, pfmt};
use crate::lerman_model::{self, Model};
use crate::plan::{sha256_hex, Group, Kind, Plan, Run};
use crate::plot::{self, Curve};
use crate::results::{self, write_atomic, Manifest, Rows, Table};
use crate::stats::{self, Summary};
use crate::LabError;
use forage_core::id::KindId;
use forage_core::scenario::LermanParams;
use forage_core::world::PuckState;
use forage_core::Simulation;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Options of `forage experiment lerman` (every choice the paper leaves
/// open is a field here).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// History lengths h to compare.
    pub histories: Vec<u64>,
    /// Replicates per h (the same layouts for every h).
    pub reps: u64,
    pub robots: u64,
    /// Pucks in play (kept constant: a delivered puck respawns).
    pub pucks: u64,
    /// Fraction of red pucks before and after the step.
    pub red_before: f64,
    pub red_after: f64,
    pub t_step: f64,
    pub t_end: f64,
    /// Sampling interval of the time series, s.
    pub sample_s: f64,
    /// Claim 1's equivalence margin: "tracks" means the mean of n - mu in
    /// the steady windows is within +-margin.
    pub margin: f64,
}

impl Options {
    pub fn full() -> Options {
        Options {
            histories: vec![2, 5, 10, 20, 40],
            reps: 20,
            robots: 20,
            pucks: 60,
            red_before: 0.3,
            red_after: 0.8,
            t_step: 400.0,
            t_end: 800.0,
            sample_s: 1.0,
            margin: 0.1,
        }
    }

    /// A tiny configuration for tests.
    pub fn quick() -> Options {
        Options {
            histories: vec![2, 20],
            reps: 3,
            robots: 8,
            pucks: 30,
            red_before: 0.3,
            red_after: 0.8,
            t_step: 60.0,
            t_end: 120.0,
            sample_s: 1.0,
            margin: 0.1,
        }
    }

    /// Red pucks at the start (largest remainder of pucks x red_before).
    fn red_pucks(&self) -> u64 {
        (self.pucks as f64 * self.red_before).round() as u64
    }
}

/// The mission: E4's world (31 x 30 m) with two kinds, one home each, a
/// homogeneous team running `lerman`, continuous foraging and the step
/// change as a `kind_fractions` event.
pub fn scenario_text(o: &Options) -> String {
    let red = o.red_pucks();
    format!(
        r#"name = "lerman"
description = "Lerman et al. 2006: two kinds, the lerman strategy, continuous foraging, the mix of kinds changes at {t_step} s"
seed = 1
dt = 0.1
max_time = {t_end:?}
mission = "continuous"

[arena]
width = 31.0
height = 30.0
start = [15.5, 15.0]

[[kinds]]
name = "red"

[[kinds]]
name = "green"

[[homes]]
name = "home-red"
position = [2.5, 27.0]
radius = 1.5
accepts = "red"

[[homes]]
name = "home-green"
position = [28.5, 27.0]
radius = 1.5
accepts = "green"

[[pucks]]
kind = "red"
count = {red}

[[pucks]]
kind = "green"
count = {green}

[robots]
count = {robots}
team = "homogeneous"
fsa = "table-4.5"

[allocation]
strategy = "lerman"

[[events]]
at = {t_step:?}
kind_fractions = {{ red = {after:?}, green = {after_green:?} }}
"#,
        t_step = o.t_step,
        t_end = o.t_end,
        green = o.pucks - red,
        robots = o.robots,
        after = o.red_after,
        after_green = 1.0 - o.red_after,
    )
}

/// The plan: one group per h, `reps` replicates each on common seeds.
pub fn plan(o: &Options) -> Result<Plan, LabError> {
    if o.reps == 0 || o.histories.is_empty() {
        return Err(LabError::new(
            "--reps must be at least 1 and at least one history length given",
        ));
    }
    if !(o.t_step > 0.0 && o.t_step < o.t_end) {
        return Err(LabError::new("the step change must come before the end"));
    }
    if o.histories.contains(&0) {
        return Err(LabError::new("history lengths must be at least 1"));
    }
    let text = scenario_text(o);
    let origin = "lerman.toml";
    let mut groups = Vec::new();
    for &h in &o.histories {
        let params = vec![(
            "allocation.lerman.history".to_string(),
            toml::Value::Integer(h as i64),
        )];
        let (_, t) = forage_scenario::parse_with_overrides(&text, origin, &params)?;
        groups.push(Group {
            scenario: "lerman".into(),
            labels: vec![("h".into(), h.to_string())],
            params,
            sha256: sha256_hex(t.as_bytes()),
            text: t,
            origin: origin.into(),
        });
    }
    let reps: Vec<u64> = (1..=o.reps).collect();
    Ok(Plan {
        kind: Kind::Lerman,
        name: "lerman".into(),
        description: "Lerman et al. 2006: kind fractions track puck fractions; history length h".into(),
        source: format!(
            "forage experiment lerman: h in {:?}, {} replicates, {} robots, {} pucks, red {} -> {} at {} s, until {} s",
            o.histories, o.reps, o.robots, o.pucks, o.red_before, o.red_after, o.t_step, o.t_end
        ),
        label_columns: vec!["h".into()],
        param_columns: vec!["allocation.lerman.history".into()],
        groups,
        runs: Vec::new(),
    }
    .expand_paired(&reps))
}

/// One sample of a run: time, fraction of working robots on red, fraction
/// of red among the free pucks on the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub n_red: f64,
    pub mu_red: f64,
}

/// Runs one run, sampling every `sample_s`.
pub fn run_one(plan: &Plan, run: &Run, sample_s: f64) -> Result<(forage_core::Report, Vec<Sample>), String> {
    let g = &plan.groups[run.group];
    let mut sc = forage_scenario::parse_str(&g.text, &g.origin).map_err(|d| d.to_string())?;
    sc.seed = run.seed;
    let mut sim = Simulation::new(sc).map_err(|e| format!("{}: {e}", g.origin))?;
    sim.set_threads(1)?;
    let every = (sample_s / sim.scenario().dt).round().max(1.0) as u64;
    let mut out = Vec::new();
    loop {
        if sim.steps() % every == 0 {
            out.push(sample(&sim));
        }
        if sim.ended().is_some() {
            break;
        }
        sim.step();
    }
    Ok((sim.report(), out))
}

fn sample(sim: &Simulation) -> Sample {
    let w = sim.world();
    let (mut on, mut red) = (0usize, 0usize);
    for (r, m) in w.robots.iter().zip(sim.memories()) {
        if r.alive {
            if let Some(k) = m.kind {
                on += 1;
                red += usize::from(k == KindId(0));
            }
        }
    }
    let (mut free, mut free_red) = (0usize, 0usize);
    for p in &w.pucks {
        if p.state == PuckState::Free {
            free += 1;
            free_red += usize::from(p.kind == KindId(0));
        }
    }
    let frac = |a: usize, b: usize| if b == 0 { f64::NAN } else { a as f64 / b as f64 };
    Sample {
        t: sim.time(),
        n_red: frac(red, on),
        mu_red: frac(free_red, free),
    }
}

pub const SERIES: &str = "series.csv";

/// Runs the plan (in parallel, results in plan order) into `out`: runs.csv,
/// robots.csv, series.csv, manifest.json. Returns the wall-clock seconds.
pub fn execute(plan: &Plan, o: &Options, out: &Path, threads: Option<usize>) -> Result<f64, LabError> {
    std::fs::create_dir_all(out).map_err(|e| LabError::io(out, e))?;
    if out.join(results::MANIFEST).exists() {
        return Err(LabError::new(format!(
            "{} already holds results; choose another --out (this experiment reruns in seconds)",
            out.display()
        )));
    }
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| LabError::new(format!("cannot start worker threads: {e}")))?;
    let start = std::time::Instant::now();
    let results: Vec<_> = pool.install(|| {
        plan.runs
            .par_iter()
            .map(|r| run_one(plan, r, o.sample_s))
            .collect()
    });
    let elapsed = start.elapsed().as_secs_f64();
    let header = results::run_header(&plan.label_columns, &plan.param_columns);
    let mut rows = Rows {
        run_header: header.clone(),
        ..Rows::default()
    };
    let mut series = results::csv_line(["key", "h", "rep", "t", "n_red", "mu_red"]);
    for (run, res) in plan.runs.iter().zip(results) {
        let (report, samples) = res.map_err(|m| LabError::new(format!("{}: {m}", run.key)))?;
        let h = &plan.groups[run.group].labels[0].1;
        for s in &samples {
            series.push_str(&results::csv_line([
                run.key.clone(),
                h.clone(),
                run.rep.to_string(),
                s.t.to_string(),
                s.n_red.to_string(),
                s.mu_red.to_string(),
            ]));
        }
        let row = results::run_row(plan, run, &report);
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(row.as_bytes());
        if let Some(Ok(rec)) = rd.records().next() {
            rows.runs
                .insert(run.key.clone(), rec.iter().map(|s| s.to_string()).collect());
        }
        let robots = results::robot_rows(run, &report);
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(robots.as_bytes());
        rows.robots.insert(
            run.key.clone(),
            rd.records()
                .filter_map(|r| r.ok())
                .map(|r| r.iter().map(|s| s.to_string()).collect())
                .collect(),
        );
    }
    write_atomic(&out.join(SERIES), series.as_bytes())?;
    let order: Vec<String> = plan.runs.iter().map(|r| r.key.clone()).collect();
    results::write_sorted(out, &header, &rows, &order)?;
    let mut m = Manifest::new(plan, None, plan.runs.len(), threads);
    m.runs_done = plan.runs.len();
    m.complete = true;
    m.elapsed_s = elapsed;
    m.write(out)?;
    write_atomic(&out.join("lerman-options.json"), options_json(o).as_bytes())?;
    Ok(elapsed)
}

fn options_json(o: &Options) -> String {
    serde_json::json!({
        "histories": o.histories,
        "reps": o.reps,
        "robots": o.robots,
        "pucks": o.pucks,
        "red_before": o.red_before,
        "red_after": o.red_after,
        "t_step": o.t_step,
        "t_end": o.t_end,
        "sample_s": o.sample_s,
        "margin": o.margin,
    })
    .to_string()
        + "\n"
}

fn read_options(dir: &Path) -> Result<Options, LabError> {
    let p = dir.join("lerman-options.json");
    let text = std::fs::read_to_string(&p).map_err(|e| LabError::io(&p, e))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| LabError::new(format!("{}: {e}", p.display())))?;
    let num = |k: &str| -> Result<f64, LabError> {
        v[k].as_f64()
            .ok_or_else(|| LabError::new(format!("{}: `{k}` missing or not a number", p.display())))
    };
    let ints = |k: &str| -> Vec<u64> {
        v[k].as_array()
            .map(|a| a.iter().filter_map(|x| x.as_u64()).collect())
            .unwrap_or_default()
    };
    Ok(Options {
        histories: ints("histories"),
        reps: num("reps")? as u64,
        robots: num("robots")? as u64,
        pucks: num("pucks")? as u64,
        red_before: num("red_before")?,
        red_after: num("red_after")?,
        t_step: num("t_step")?,
        t_end: num("t_end")?,
        sample_s: num("sample_s")?,
        margin: num("margin")?,
    })
}

// ---------------------------------------------------------------------------
// Analysis

/// The verdict on one claim.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    pub claim: &'static str,
    /// "supported", "contradicted" or "not resolved".
    pub verdict: &'static str,
    pub evidence: String,
}

/// One history length's runs: by replicate, its samples in time order.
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
    /// SD of n per run in the first steady window, by replicate.
    pub sd_before: BTreeMap<u64, f64>,
    /// Time after the step for n (a 10 s trailing mean) to cross half-way
    /// to the new mix, by replicate; censored where it never did.
    pub half: BTreeMap<u64, stats::Obs>,
}

/// Everything the report shows.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub claims: Vec<Claim>,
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
fn windows(o: &Options) -> ((f64, f64), (f64, f64)) {
    (
        (o.t_step / 2.0, o.t_step),
        (o.t_step + (o.t_end - o.t_step) / 2.0, o.t_end),
    )
}

/// The seconds n is averaged over before the half-way crossing is looked
/// for (so a single robot's switch does not count as adaptation).
pub const SMOOTH_S: f64 = 10.0;

/// The verdicts on the three claims from the runs of each h (at least two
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
        let sd_before = p
            .runs
            .iter()
            .map(|(rep, s)| (*rep, window_sd(s, pre.0, pre.1)))
            .collect();
        let half = p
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
                    Some(t) => stats::Obs {
                        time: t - o.t_step,
                        finished: true,
                    },
                    None => stats::Obs {
                        time: o.t_end - o.t_step,
                        finished: false,
                    },
                };
                (*rep, obs)
            })
            .collect();
        rows.push(HRow {
            h: p.h,
            dev_before: stats::summary(&dev(pre.0, pre.1), 0.95),
            dev_after: stats::summary(&dev(post.0, post.1), 0.95),
            sd_before,
            half,
        });
    }
    let claims = judge(o, &rows);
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
            .map(|a| a.claims.iter().map(|c| c.verdict).collect())
            .unwrap_or_default()
    });
    Ok(Analysis {
        claims,
        rows,
        mu0,
        mu1,
        level,
        half_reps,
    })
}

/// The three verdicts from the per-h measures. Claim 1 is an equivalence
/// test: supported when every 95% CI of mean n - mu (each h, both windows)
/// lies inside +-margin (an intersection-union test, level 5% without
/// correction), contradicted when one Bonferroni-corrected CI lies wholly
/// outside. Claims 2 and 3 compare the smallest and the largest h, paired
/// by replicate (paired t on the SDs; the censoring-aware paired sign test
/// on the half-way times), Holm-corrected over the two.
fn judge(o: &Options, rows: &[HRow]) -> Vec<Claim> {
    let k = 2 * rows.len();
    let (pre, post) = windows(o);
    let mut all_within = true;
    let mut outside = Vec::new();
    for r in rows {
        for (name, s) in [("before", &r.dev_before), ("after", &r.dev_after)] {
            all_within &= s.ci_lo.is_finite() && s.ci_lo > -o.margin && s.ci_hi < o.margin;
            // The Bonferroni interval: the same mean, a wider half-width.
            if s.n >= 2 && s.sd.is_finite() {
                let t = stats::t_quantile(1.0 - 0.025 / k as f64, (s.n - 1) as f64);
                let hw = t * s.sd / (s.n as f64).sqrt();
                if s.mean - hw > o.margin || s.mean + hw < -o.margin {
                    outside.push(format!("h = {} {name}: {}", r.h, fmt(s.mean, 3)));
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
    let e1 = format!(
        "mean n − μ in the steady windows [{}, {}) s and [{}, {}) s within ±{} (95% CI) for every h: {}{}",
        pre.0,
        pre.1,
        post.0,
        post.1,
        o.margin,
        if all_within { "yes" } else { "no" },
        if outside.is_empty() {
            String::new()
        } else {
            format!("; outside it (Bonferroni over {k}): {}", outside.join(", "))
        }
    );
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let common: Vec<u64> = first
        .sd_before
        .keys()
        .filter(|r| last.sd_before.contains_key(r))
        .copied()
        .collect();
    let pairs: Vec<(f64, f64)> = common
        .iter()
        .map(|r| (first.sd_before[r], last.sd_before[r]))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let (a, b): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
    let t2 = stats::paired_t(&a, &b);
    let common3: Vec<u64> = first
        .half
        .keys()
        .filter(|r| last.half.contains_key(r))
        .copied()
        .collect();
    let sa: Vec<stats::Obs> = common3.iter().map(|r| first.half[r]).collect();
    let sb: Vec<stats::Obs> = common3.iter().map(|r| last.half[r]).collect();
    let t3 = stats::paired_sign_test(&sa, &sb);
    let holm = stats::holm(&[t2.p, t3.p]);
    let alpha = crate::compare::ALPHA;
    let v2 = match (holm[0] < alpha, t2.diff > 0.0) {
        (true, true) => "supported",
        (true, false) => "contradicted",
        _ => "not resolved",
    };
    let v3 = match (holm[1] < alpha, t3.a_faster > t3.b_faster) {
        (true, true) => "supported",
        (true, false) => "contradicted",
        _ => "not resolved",
    };
    let e2 = format!(
        "SD of n in [{}, {}) s: h = {} {} vs h = {} {} ({} pairs); paired t p = {} (Holm {})",
        pre.0,
        pre.1,
        first.h,
        fmt(stats::mean(&a), 4),
        last.h,
        fmt(stats::mean(&b), 4),
        a.len(),
        pfmt(t2.p),
        pfmt(holm[0])
    );
    let e3 = format!(
        "time to cross half-way to the new mix after the step: h = {} faster in {} pairs, h = {} faster in {} ({} undecided: neither crossed, or a tie); censoring-aware paired sign test p = {} (Holm {})",
        first.h,
        t3.a_faster,
        last.h,
        t3.b_faster,
        t3.ties,
        pfmt(t3.p),
        pfmt(holm[1])
    );
    vec![
        Claim {
            claim: "the fraction of robots on each kind tracks the fraction of pucks of that kind",
            verdict: v1,
            evidence: e1,
        },
        Claim {
            claim: "fluctuations of that fraction fall as h grows",
            verdict: v2,
            evidence: e2,
        },
        Claim {
            claim: "after a step change, adaptation takes longer as h grows",
            verdict: v3,
            evidence: e3,
        },
    ]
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

/// Reads `series.csv` into runs per h.
fn read_series(dir: &Path) -> Result<Vec<PerH>, LabError> {
    let path = dir.join(SERIES);
    let series: Table = results::read_table(&path)?
        .ok_or_else(|| LabError::new(format!("{}: no {SERIES}", dir.display())))?;
    let cols = ["h", "rep", "t", "n_red", "mu_red"].map(|c| series.col(c));
    let [Some(ch), Some(crep), Some(ct), Some(cn), Some(cm)] = cols else {
        return Err(LabError::new(format!(
            "{}: expected the columns h, rep, t, n_red, mu_red",
            path.display()
        )));
    };
    let mut per: Vec<PerH> = Vec::new();
    for (line, r) in series.rows.iter().enumerate() {
        let bad = |c: &str| LabError::new(format!("{}:{}: `{c}` is not a number", path.display(), line + 2));
        let h: u64 = r[ch].parse().map_err(|_| bad("h"))?;
        let rep: u64 = r[crep].parse().map_err(|_| bad("rep"))?;
        let t: f64 = r[ct].parse().map_err(|_| bad("t"))?;
        // NaN is written where nobody (or nothing) was counted.
        let n_red: f64 = r[cn].parse().map_err(|_| bad("n_red"))?;
        let mu_red: f64 = r[cm].parse().map_err(|_| bad("mu_red"))?;
        let i = match per.iter().position(|p| p.h == h) {
            Some(i) => i,
            None => {
                per.push(PerH {
                    h,
                    runs: BTreeMap::new(),
                });
                per.len() - 1
            }
        };
        per[i]
            .runs
            .entry(rep)
            .or_default()
            .push(Sample { t, n_red, mu_red });
    }
    per.sort_by_key(|p| p.h);
    Ok(per)
}

/// The rate-equation model fitted to the mean curves: the observation
/// rates, the SSE, and the model's n(t) per h on the sample grid.
struct Fitted {
    rate_p: f64,
    rate_r: f64,
    sse: f64,
    curves: Vec<Vec<f64>>,
    half: Vec<f64>,
}

fn fit_model(o: &Options, per: &[PerH], n_curves: &[Vec<Summary>], mu_all: &[f64], level: f64) -> Fitted {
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
    let (rate_p, rate_r, sse) = lerman_model::fit_rates(&template, &fit_curves, &mu_fn, dt);
    let (pre, _) = windows(o);
    let mut curves = Vec::new();
    let mut half = Vec::new();
    for p in per {
        let m = Model {
            history: p.h as f64,
            rate_pucks: rate_p,
            rate_robots: rate_r,
            ..template.clone()
        };
        let fine = lerman_model::integrate(&m, &mu_fn, o.t_end, dt / 5.0);
        let c: Vec<f64> = fine.iter().step_by(5).copied().collect();
        let i0 = ((pre.0 / dt) as usize).min(c.len().saturating_sub(1));
        let i1 = ((pre.1 / dt) as usize).min(c.len());
        let start = stats::mean(&c[i0..i1.max(i0)]);
        half.push(lerman_model::crossing(&c, dt, o.t_step, start, level).map_or(f64::NAN, |t| t - o.t_step));
        curves.push(c);
    }
    Fitted {
        rate_p,
        rate_r,
        sse,
        curves,
        half,
    }
}

/// Writes report.md and the plots from the folder; returns the verdicts.
pub fn write_report(dir: &Path) -> Result<Vec<Claim>, LabError> {
    let o = read_options(dir)?;
    let manifest = Manifest::read(dir).ok();
    let per = read_series(dir)?;
    let an = analyse(&o, &per)?;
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
                stats::summary(&v, 0.95)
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
    let model = fit_model(&o, &per, &n_curves, &mu_all, an.level);
    let (pre, post) = windows(&o);

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# forage: Lerman et al. 2006 — kind fractions, history length and a step change\n"
    );
    crate::compare::produced_by(&mut md, manifest.as_ref(), per.iter().map(|p| p.runs.len()).sum());
    let _ = writeln!(
        md,
        "**Mission.** {} robots running `lerman` (docs/allocation.md; its default transition function) on a 31 × 30 m arena \
with two kinds (red, green), one home each, foraging continuously: {} pucks in play, a delivered puck respawns. The red \
fraction of the pucks in play is {} until t = {} s, when a `kind_fractions` event makes it {} (the free pucks are re-drawn \
at once), until t = {} s. h ∈ {{{}}}, {} replicates per h on common seeds (every h meets the same layouts). Sampled every \
{} s: *n* = the fraction of robots foraging red, *μ* = the fraction of red among the free pucks on the ground. Steady \
windows: the second half of each phase, [{}, {}) s and [{}, {}) s; there μ ≈ {} and {}.\n",
        o.robots,
        o.pucks,
        o.red_before,
        o.t_step,
        o.red_after,
        o.t_end,
        o.histories.iter().map(|h| h.to_string()).collect::<Vec<_>>().join(", "),
        o.reps,
        o.sample_s,
        pre.0,
        pre.1,
        post.0,
        post.1,
        fmt(an.mu0, 3),
        fmt(an.mu1, 3)
    );
    let _ = writeln!(
        md,
        "**Model.** The rate equation of docs/allocation.md (\"Lerman: the switching rule and its source\"): \
dn/dt = λ ((1 − n) ⟨f(M/h − R/h)⟩ − n ⟨f(R/h − M/h)⟩), M ~ Binomial(h, m̃), R ~ Binomial(h, ñ), where m̃ is μ averaged \
over the last h/λ_p seconds and ñ is n averaged over the last h/λ_r seconds (the robots' windows of h puck and h teammate \
observations) and λ = λ_p + λ_r. Its input μ(t) is the measured mean; the two observation rates are fitted by least squares \
to all mean curves at once: λ_p = {} /s, λ_r = {} /s (SSE {}). The equation describes the mean; fluctuations are measured \
only.\n",
        fmt(model.rate_p, 3),
        fmt(model.rate_r, 3),
        fmt(model.sse, 3)
    );
    let _ = writeln!(md, "## Verdicts\n");
    let _ = writeln!(md, "| Claim | Verdict | Evidence |");
    let _ = writeln!(md, "|---|---|---|");
    for c in &an.claims {
        let _ = writeln!(md, "| {} | **{}** | {} |", c.claim, c.verdict, c.evidence);
    }
    let _ = writeln!(
        md,
        "\nClaim 1 is an equivalence test: supported when every 95% CI of the mean of n − μ (each h, both windows) lies \
inside ±{m}, contradicted when a Bonferroni-corrected CI lies wholly outside it. Claims 2 and 3 compare the smallest and \
the largest h pairwise by replicate (paired t on the SDs; the censoring-aware paired sign test on the half-way times, a \
run whose n never crossed being censored at the end, never counted as adapted), Holm-corrected over the two; significant \
at corrected p < {a}. The half-way time is the first sample at or after the step where the {s} s trailing mean of n has \
crossed {lvl} (half-way between the two steady μ).\n",
        m = o.margin,
        a = crate::compare::ALPHA,
        s = SMOOTH_S,
        lvl = fmt(an.level, 3)
    );
    match &an.half_reps {
        Some(v) => {
            let same = v.iter().zip(&an.claims).all(|(a, c)| *a == c.verdict);
            let _ = writeln!(
                md,
                "**Stability.** With the first {} replicates only, the verdicts are: {}. {}\n",
                o.reps / 2,
                v.join(", "),
                if same {
                    "They are the same as with all of them."
                } else {
                    "They differ from those with all of them: more replicates are needed before these verdicts are quoted."
                }
            );
        }
        None => {
            let _ = writeln!(
                md,
                "**Stability.** Too few replicates (< 4) to check the verdicts at half of them.\n"
            );
        }
    }
    let _ = writeln!(md, "## Per history length\n");
    let _ = writeln!(md, "| h | n − μ before (95% CI) | n − μ after (95% CI) | SD of n before | half-way time (s), mean of those that crossed | crossed | model half-way (s) |");
    let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|");
    for (i, r) in an.rows.iter().enumerate() {
        let sd = stats::summary(&r.sd_before.values().copied().collect::<Vec<_>>(), 0.95);
        let crossed: Vec<f64> = r.half.values().filter(|x| x.finished).map(|x| x.time).collect();
        let _ = writeln!(
            md,
            "| {} | {} [{}, {}] | {} [{}, {}] | {} | {} | {}/{} | {} |",
            r.h,
            fmt(r.dev_before.mean, 3),
            fmt(r.dev_before.ci_lo, 3),
            fmt(r.dev_before.ci_hi, 3),
            fmt(r.dev_after.mean, 3),
            fmt(r.dev_after.ci_lo, 3),
            fmt(r.dev_after.ci_hi, 3),
            fmt(sd.mean, 4),
            fmt(stats::mean(&crossed), 1),
            crossed.len(),
            r.half.len(),
            fmt(model.half.get(i).copied().unwrap_or(f64::NAN), 1)
        );
    }
    let binom = (an.mu0 * (1.0 - an.mu0) / o.robots as f64).sqrt();
    let _ = writeln!(
        md,
        "\nFor scale: robots choosing red independently with probability μ would give an SD of n of sqrt(μ(1 − μ)/N) = {} before the step.\n",
        fmt(binom, 4)
    );
    // Plots.
    let xs: Vec<f64> = (0..=steps).map(|i| i as f64 * dt).collect();
    let mut sim_curves: Vec<Curve> = per
        .iter()
        .zip(&n_curves)
        .map(|(p, c)| Curve {
            name: format!("n, h = {}", p.h),
            xs: xs.clone(),
            ys: c.clone(),
        })
        .collect();
    let point = |x: f64| Summary {
        n: 0,
        mean: x,
        sd: f64::NAN,
        ci_lo: f64::NAN,
        ci_hi: f64::NAN,
    };
    sim_curves.push(Curve {
        name: "μ (red pucks)".into(),
        xs: xs.clone(),
        ys: mu_all.iter().map(|&x| point(x)).collect(),
    });
    plot::curve_chart(
        &dir.join("lerman-simulation"),
        "Fraction of robots on red (mean, 95% CI band) and of red pucks",
        &sim_curves,
        None,
        "time (simulated s)",
        "fraction red",
    )?;
    let mut model_curves: Vec<Curve> = per
        .iter()
        .zip(&model.curves)
        .map(|(p, m)| Curve {
            name: format!("model, h = {}", p.h),
            xs: xs.clone(),
            ys: m.iter().map(|&x| point(x)).collect(),
        })
        .collect();
    model_curves.push(Curve {
        name: "μ (input)".into(),
        xs: xs.clone(),
        ys: mu_all.iter().map(|&x| point(x)).collect(),
    });
    plot::curve_chart(
        &dir.join("lerman-model"),
        "Rate-equation model: fraction of robots on red",
        &model_curves,
        None,
        "time (simulated s)",
        "fraction red",
    )?;
    let hs: Vec<f64> = per.iter().map(|p| p.h as f64).collect();
    plot::curve_chart(
        &dir.join("lerman-fluctuations"),
        "SD of the fraction on red before the step, against h (mean, 95% CI)",
        &[Curve {
            name: "simulation".into(),
            xs: hs.clone(),
            ys: an
                .rows
                .iter()
                .map(|r| stats::summary(&r.sd_before.values().copied().collect::<Vec<_>>(), 0.95))
                .collect(),
        }],
        None,
        "history length h",
        "SD of n",
    )?;
    let _ = writeln!(md, "![simulation](lerman-simulation.svg)\n\n![model](lerman-model.svg)\n\n![fluctuations](lerman-fluctuations.svg)\n");
    let _ = writeln!(md, "Files: `series.csv` (key, h, rep, t, n_red, mu_red), `runs.csv`, `robots.csv`, `manifest.json`, `lerman-options.json`. Regenerate with `forage report DIR`.");
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(an.claims)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// A run of n against the mix: mu = 0.3 then 0.8 (from `t_step`); n
    /// follows mu + `bias` with time constant `tau` and independent noise of
    /// SD `noise` each sample.
    fn run(o: &Options, tau: f64, noise: f64, bias: f64, seed: u64) -> Vec<Sample> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut n: f64 = o.red_before;
        (0..=(o.t_end / o.sample_s) as usize)
            .map(|i| {
                let t = i as f64 * o.sample_s;
                let mu = if t < o.t_step { o.red_before } else { o.red_after };
                n += (mu + bias - n) * (o.sample_s / tau).min(1.0);
                let e: f64 = rng.random_range(-1.0..1.0) * noise * 3f64.sqrt();
                Sample {
                    t,
                    n_red: (n + e).clamp(0.0, 1.0),
                    mu_red: mu,
                }
            })
            .collect()
    }

    fn per_h(o: &Options, h: u64, tau: f64, noise: f64, bias: f64) -> PerH {
        PerH {
            h,
            runs: (1..=o.reps)
                .map(|r| (r, run(o, tau, noise, bias, r * 7 + h)))
                .collect(),
        }
    }

    fn options() -> Options {
        Options {
            histories: vec![2, 20],
            reps: 12,
            t_step: 200.0,
            t_end: 400.0,
            ..Options::full()
        }
    }

    fn verdicts(a: &Analysis) -> Vec<&'static str> {
        a.claims.iter().map(|c| c.verdict).collect()
    }

    /// Constructed data where every claim holds: n tracks mu, the larger h
    /// fluctuates less and follows the step more slowly.
    #[test]
    fn every_claim_supported_when_the_data_say_so() {
        let o = options();
        let per = [per_h(&o, 2, 3.0, 0.08, 0.0), per_h(&o, 20, 30.0, 0.03, 0.0)];
        let a = analyse(&o, &per).unwrap();
        assert_eq!(verdicts(&a), ["supported"; 3], "{:#?}", a.claims);
        // Half of the replicates say the same here.
        assert_eq!(a.half_reps.as_deref(), Some(&["supported"; 3][..]));
        // The half-way times: every h = 2 run crossed before its h = 20 pair.
        for (rep, x) in &a.rows[0].half {
            let y = a.rows[1].half[rep];
            assert!(x.finished && y.finished && x.time < y.time, "{rep}: {x:?} {y:?}");
        }
    }

    /// n stuck 0.25 above mu contradicts tracking; the same dynamics at
    /// both h resolve nothing about h.
    #[test]
    fn a_biased_team_contradicts_tracking_and_equal_h_resolve_nothing() {
        let o = options();
        let per = [per_h(&o, 2, 5.0, 0.05, 0.25), per_h(&o, 20, 5.0, 0.05, 0.25)];
        let a = analyse(&o, &per).unwrap();
        assert_eq!(
            verdicts(&a),
            ["contradicted", "not resolved", "not resolved"],
            "{:#?}",
            a.claims
        );
        assert!(
            a.claims[0].evidence.contains("outside it (Bonferroni over 4)"),
            "{}",
            a.claims[0].evidence
        );
    }

    /// A run whose n never reaches half-way is censored, never counted as
    /// adapted: h = 20 never adapts, so h = 2 is faster in every pair.
    #[test]
    fn runs_that_never_adapt_are_censored() {
        let o = options();
        let per = [per_h(&o, 2, 3.0, 0.03, 0.0), per_h(&o, 20, 1e9, 0.03, 0.0)];
        let a = analyse(&o, &per).unwrap();
        assert!(
            a.rows[1].half.values().all(|x| !x.finished),
            "{:?}",
            a.rows[1].half
        );
        assert_eq!(a.claims[2].verdict, "supported", "{}", a.claims[2].evidence);
        assert!(
            a.claims[2].evidence.contains("h = 2 faster in 12 pairs"),
            "{}",
            a.claims[2].evidence
        );
    }

    #[test]
    fn one_history_length_is_refused() {
        let o = options();
        let e = analyse(&o, &[per_h(&o, 2, 3.0, 0.05, 0.0)]).unwrap_err();
        assert!(e.to_string().contains("at least two history lengths"), "{e}");
    }
}
