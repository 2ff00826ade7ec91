//! Running the lerman plan: each run sampled every `sample_s` (the
//! fraction of robots on red, and of red pucks), which the engine's
//! executor does not record; the samples go to `series.csv`, the options
//! to `lerman-options.json`.

use super::Options;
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

/// Runs one run, sampling every `sample_s`.
pub fn run_one(
    plan: &Plan,
    run: &Run,
    sample_s: f64,
) -> Result<(forage_core::Report, Vec<(Sample, Engaged)>), String> {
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
    let mut series = csv_line([
        "key",
        "h",
        "rep",
        "t",
        "n_red",
        "mu_red",
        "engaged_red",
        "engaged_green",
    ]);
    for (run, res) in plan.runs.iter().zip(results) {
        let (report, samples) = res.map_err(|m| LabError::new(format!("{}: {m}", run.key)))?;
        let h = &plan.groups[run.group].labels[0].1;
        for (s, e) in &samples {
            series.push_str(&csv_line([
                run.key.clone(),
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
