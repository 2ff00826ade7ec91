//! Running the lerman plan: each run sampled every `sample_s` (the
//! fraction of robots on red, and of red pucks), which the engine's
//! executor does not record; the samples go to `series.csv`, each run's
//! observation rates to `rates.csv`, the options to `lerman-options.json`.

use super::{Options, World};
use crate::engine::plan::{Plan, Run};
use crate::engine::results::{self, Manifest, Rows};
use crate::engine::table::csv_line;
use crate::LabError;
use forage_core::id::KindId;
use forage_core::world::PuckState;
use forage_core::Simulation;
use forage_scenario::output;
use rayon::prelude::*;
use std::path::Path;

/// One sample of a run: time, fraction of working robots on red, fraction
/// of red among the free pucks on the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub n_red: f64,
    pub mu_red: f64,
}

/// Robots engaged in red and in green at a sample (the series' `engaged_KIND`).
pub type Engaged = [usize; 2];

/// A run's observation rates: sightings of pucks and of teammates per
/// robot per second, over the robots and the whole run (from each robot's
/// `Memory::sightings`) -- the rates the model is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub pucks: f64,
    pub robots: f64,
}

/// What one run gives: its report, its samples, its rates.
pub type RunOut = (forage_core::Report, Vec<(Sample, Engaged)>, Rates);

/// Runs one run, sampling every `sample_s`.
pub fn run_one(plan: &Plan, run: &Run, sample_s: f64) -> Result<RunOut, String> {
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
    let (mut p, mut r) = (0u64, 0u64);
    for m in sim.memories() {
        p += m.sightings.0;
        r += m.sightings.1;
    }
    let robot_s = sim.world().robots.len() as f64 * sim.time();
    let rates = Rates {
        pucks: p as f64 / robot_s,
        robots: r as f64 / robot_s,
    };
    Ok((sim.report(), out, rates))
}

fn sample(sim: &Simulation) -> (Sample, Engaged) {
    let w = sim.world();
    let (mut on, mut red) = (0usize, 0usize);
    let mut engaged = [0usize; 2];
    for (r, m) in w.robots.iter().zip(sim.memories()) {
        if r.alive {
            if let Some(k) = m.kind {
                on += 1;
                red += usize::from(k == KindId(0));
            }
            if let Some(k) = forage_core::series::engaged_kind(r, Some(m), w) {
                if let Some(e) = engaged.get_mut(k.index()) {
                    *e += 1;
                }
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
    let s = Sample {
        t: sim.time(),
        n_red: frac(red, on),
        mu_red: frac(free_red, free),
    };
    (s, engaged)
}

pub const SERIES: &str = "series.csv";
pub const RATES: &str = "rates.csv";

/// Runs the plan (in parallel, results in plan order) into `out`: runs.csv,
/// robots.csv, series.csv, rates.csv, manifest.json. Returns the
/// wall-clock seconds.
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
    let mut series = csv_line([
        "key",
        "world",
        "h",
        "rep",
        "t",
        "n_red",
        "mu_red",
        "engaged_red",
        "engaged_green",
    ]);
    let mut rates = csv_line(["key", "world", "h", "rep", "puck_rate", "robot_rate"]);
    for (run, res) in plan.runs.iter().zip(results) {
        let (report, samples, r) = res.map_err(|m| LabError::new(format!("{}: {m}", run.key)))?;
        let labels = &plan.groups[run.group].labels;
        let (world, h) = (&labels[0].1, &labels[1].1);
        rates.push_str(&csv_line([
            run.key.clone(),
            world.clone(),
            h.clone(),
            run.rep.to_string(),
            r.pucks.to_string(),
            r.robots.to_string(),
        ]));
        for (s, e) in &samples {
            series.push_str(&csv_line([
                run.key.clone(),
                world.clone(),
                h.clone(),
                run.rep.to_string(),
                s.t.to_string(),
                s.n_red.to_string(),
                s.mu_red.to_string(),
                e[0].to_string(),
                e[1].to_string(),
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
    output::write(&out.join(SERIES), series.as_bytes())?;
    output::write(&out.join(RATES), rates.as_bytes())?;
    let order: Vec<String> = plan.runs.iter().map(|r| r.key.clone()).collect();
    results::write_sorted(out, &header, &rows, &order)?;
    let mut m = Manifest::new(plan, None, plan.runs.len(), threads);
    m.runs_done = plan.runs.len();
    m.complete = true;
    m.elapsed_s = elapsed;
    m.write(out)?;
    output::write(&out.join("lerman-options.json"), options_json(o).as_bytes())?;
    Ok(elapsed)
}

fn options_json(o: &Options) -> String {
    serde_json::json!({
        "worlds": o.worlds.iter().map(|w| w.name()).collect::<Vec<_>>(),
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

pub fn read_options(dir: &Path) -> Result<Options, LabError> {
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
    let worlds = match v["worlds"].as_array() {
        // A folder from before the two worlds: forage's usual one only.
        None => vec![World::Homes],
        Some(a) => a
            .iter()
            .map(|x| {
                x.as_str().and_then(World::from_name).ok_or_else(|| {
                    LabError::new(format!(
                        "{}: `worlds` holds {x}; expected \"well-mixed\" or \"homes\"",
                        p.display()
                    ))
                })
            })
            .collect::<Result<_, _>>()?,
    };
    Ok(Options {
        worlds,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::lerman::analyse::n_star;
    use crate::studies::lerman::scenario_text;

    /// A constant mix (24 red, 6 green pucks, 10 robots, h = 10) with the
    /// whole arena in view (45 m), run for 300 s under `set` (scenario
    /// fields): the largest fraction of the team that changed colour in
    /// one step from t = 60 s on, and the mean n and mu over the second half.
    fn constant_mix(set: &[(&str, &str)]) -> (f64, f64, f64) {
        let o = Options {
            robots: 10,
            pucks: 30,
            red_before: 0.8,
            red_after: 0.8,
            t_step: 150.0,
            t_end: 300.0,
            ..Options::quick()
        };
        let mut params = vec![("robots.sensor_range".to_string(), toml::Value::Float(45.0))];
        for (k, v) in set {
            params.push((k.to_string(), toml::Value::String(v.to_string())));
        }
        let text = scenario_text(&o, World::Homes);
        let (sc, _) = forage_scenario::parse_with_overrides(&text, "lerman.toml", &params).unwrap();
        let mut sim = Simulation::new(sc).unwrap();
        let kinds =
            |sim: &Simulation| -> Vec<Option<KindId>> { sim.memories().iter().map(|m| m.kind).collect() };
        let (mut before, mut most) = (kinds(&sim), 0usize);
        let (mut n, mut mu) = (Vec::new(), Vec::new());
        while sim.ended().is_none() {
            sim.step();
            let now = kinds(&sim);
            // After the start (every robot counts everything at t = 0) and
            // the first re-counts (from forget_s = 30 s on).
            if sim.time() >= 60.0 {
                most = most.max(now.iter().zip(&before).filter(|(a, b)| a != b).count());
            }
            before = now;
            if sim.time() >= o.t_step && sim.steps().is_multiple_of(10) {
                let (s, _) = sample(&sim);
                n.push(s.n_red);
                mu.push(s.mu_red);
            }
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        (most as f64 / o.robots as f64, mean(&n), mean(&mu))
    }

    /// With every robot seeing everything, the fixed memory of s4 made the
    /// whole team re-count in the same step and flip colour together (at
    /// least half of it in one step); the staggered memory with a decision
    /// per sighting (the defaults) keeps each step's switches to a few
    /// robots, and n settles near the model's fixed point n*(mu, h = 10)
    /// rather than far below it.
    #[test]
    fn the_team_does_not_flip_in_lock_step() {
        let (most, n, mu) = constant_mix(&[]);
        let star = n_star(mu, 10);
        eprintln!("defaults: most {most}, n {n}, mu {mu}, n* {star}");
        assert!(most <= 0.2, "{most} of the team switched in one step");
        assert!((n - star).abs() < 0.1, "n = {n}, n* = {star} at mu = {mu}");
        let (most_old, n_old, _) = constant_mix(&[
            ("allocation.expiry", "fixed"),
            ("allocation.lerman.decide", "step"),
        ]);
        assert!(
            most_old >= 0.5,
            "fixed memory: {most_old} of the team in one step (n = {n_old})"
        );
    }
}
