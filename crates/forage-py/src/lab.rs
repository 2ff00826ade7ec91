//! Many runs at once, with forage-lab's machinery: its plans, its run
//! function and its CSV rows, so `forage.run_many` and `forage.sweep` give
//! exactly the rows of the forage command's `runs.csv` and `robots.csv`
//! (the Python half reads the text into pandas). The GIL is released while
//! the runs go.

use crate::allocator::{step_holding_gil, PyAllocator, Shared};
use crate::scenario::Scenario;
use crate::scenario_error;
use forage_lab::engine::plan::{self, Group, Plan, Run};
use forage_lab::engine::{results, table};
use forage_lab::studies::{sweep::Sweep, Study};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Runs every run of `plan` on `threads` threads (None = one per core)
/// and returns the tables' text, rows in plan order. `progress(done,
/// total)` is called with the number of runs done and of all runs about ten times a second, with the
/// GIL held; Ctrl-C stops the runs not yet started and raises
/// KeyboardInterrupt.
fn run_plan(
    py: Python<'_>,
    plan: &Plan,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    let threads = match threads {
        Some(0) => return Err(PyValueError::new_err("threads must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let reports = std::thread::scope(|s| -> PyResult<_> {
        let worker = s.spawn(|| {
            pool.install(|| {
                plan.runs
                    .par_iter()
                    .map(|r| {
                        if stop.load(Ordering::Relaxed) {
                            return Err("stopped".to_string());
                        }
                        let report = forage_lab::engine::exec::run_one(plan, r);
                        done.fetch_add(1, Ordering::Relaxed);
                        report
                    })
                    .collect::<Vec<_>>()
            })
        });
        loop {
            let finished = py.detach(|| {
                let t0 = Instant::now();
                while !worker.is_finished() && t0.elapsed() < Duration::from_millis(100) {
                    std::thread::sleep(Duration::from_millis(5));
                }
                worker.is_finished()
            });
            let step = (|| -> PyResult<()> {
                if let Some(p) = progress {
                    p.call1((done.load(Ordering::Relaxed), plan.runs.len()))?;
                }
                py.check_signals()
            })();
            if let Err(e) = step {
                // Stop the runs not started yet, and wait for those running.
                stop.store(true, Ordering::Relaxed);
                py.detach(|| {
                    while !worker.is_finished() {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                });
                return Err(e);
            }
            if finished {
                break;
            }
        }
        worker
            .join()
            .map_err(|_| PyRuntimeError::new_err("a run panicked (a bug: please report it)"))
    })?;
    py.detach(|| tables(plan, reports))
        .map_err(PyRuntimeError::new_err)
}

/// The `runs.csv`, `robots.csv`, `robot_states.csv` and `series.csv`
/// text of finished runs (the series empty when no scenario asks for one),
/// or the failures.
fn tables(plan: &Plan, reports: Vec<Result<forage_core::Report, String>>) -> Result<Tables, String> {
    let mut runs = table::csv_line(results::run_header(&plan.label_columns, &plan.param_columns));
    let mut robots = table::csv_line(results::ROBOT_COLUMNS);
    let mut states = table::csv_line(results::ROBOT_STATE_COLUMNS);
    let names = forage_lab::engine::exec::series_names(plan).map_err(|e| e.to_string())?;
    let mut series = names.as_ref().map_or(String::new(), |(k, s)| {
        table::csv_line(results::series_header(k, s))
    });
    let mut failures = Vec::new();
    for (run, report) in plan.runs.iter().zip(reports) {
        match report {
            Ok(r) => {
                runs.push_str(&results::run_row(plan, run, &r));
                robots.push_str(&results::robot_rows(run, &r));
                states.push_str(&results::robot_state_rows(run, &r));
                if let Some((k, s)) = &names {
                    series.push_str(&results::series_rows(run, &r, k, s));
                }
            }
            Err(m) => failures.push(format!("{}: {m}", run.key)),
        }
    }
    if !failures.is_empty() {
        return Err(format!(
            "{} run(s) failed:\n{}",
            failures.len(),
            failures.join("\n")
        ));
    }
    Ok((runs, robots, states, series))
}

/// runs.csv, robots.csv, robot_states.csv and series.csv as text.
type Tables = (String, String, String, String);

/// Refuses a Python allocator: many runs at once have no object to call.
fn builtin_only(strategy: forage_core::scenario::Strategy, what: &str) -> PyResult<()> {
    if strategy.is_builtin() {
        return Ok(());
    }
    Err(PyValueError::new_err(format!(
        "{what} runs built-in strategies only here (allocation.strategy = \"{}\" needs an allocator object): pass allocator=FACTORY to run_many, or loop over seeds with forage.Simulation(scenario, seed=s, allocator=...)",
        strategy.name()
    )))
}

/// `scenario` once per seed (each the simulation seed, as `forage run
/// --seed`); the `runs.csv` and `robots.csv` text. Keys are
/// `NAME;seed=S`, and `rep` and `seed` both hold S. With
/// `allocation.strategy = "python"`, `allocator` makes a fresh allocator
/// object for each run (a class, or any callable); those runs go one after
/// the other, in seed order, so they are reproducible. `progress` as for
/// `run_plan`.
#[pyfunction]
#[pyo3(signature = (scenario, seeds, threads = None, allocator = None, progress = None))]
pub fn run_many_csv(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    seeds: Vec<Bound<'_, PyAny>>,
    threads: Option<usize>,
    allocator: Option<Bound<'_, PyAny>>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    let scenario = &Scenario::resolve(scenario)?;
    let seeds = seeds
        .iter()
        .map(crate::scenario::seed)
        .collect::<PyResult<Vec<u64>>>()?;
    let strategy = scenario.scenario.allocation.strategy;
    crate::simulation::check_allocator(allocator.is_some(), strategy)?;
    if allocator.is_none() {
        builtin_only(strategy, "run_many")?;
    }
    let name = scenario.scenario.name.clone();
    let group = Group {
        scenario: name.clone(),
        labels: Vec::new(),
        params: Vec::new(),
        text: scenario.text.clone(),
        origin: scenario.origin.clone(),
        sha256: plan::sha256_hex(scenario.text.as_bytes()),
    };
    let runs = seeds
        .iter()
        .map(|&s| Run {
            key: plan::run_key(&name, &[], s),
            group: 0,
            rep: s,
            seed: s,
        })
        .collect();
    let plan = Plan {
        kind: Sweep::NAME.to_string(),
        name: name.clone(),
        description: String::new(),
        source: String::new(),
        label_columns: Vec::new(),
        param_columns: Vec::new(),
        groups: vec![group],
        runs,
        analysis_plan: None,
    };
    let Some(factory) = allocator else {
        return run_plan(py, &plan, threads, progress.as_ref());
    };
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let mut reports = Vec::with_capacity(plan.runs.len());
    for run in &plan.runs {
        reports.push(Ok(run_python(py, scenario, run.seed, &factory)?));
        if let Some(p) = &progress {
            p.call1((reports.len(), plan.runs.len()))?;
        }
    }
    tables(&plan, reports).map_err(PyRuntimeError::new_err)
}

/// One run with a fresh allocator object from `factory`.
fn run_python(
    py: Python<'_>,
    scenario: &Scenario,
    seed: u64,
    factory: &Bound<'_, PyAny>,
) -> PyResult<forage_core::Report> {
    let shared = Shared::new(factory.call0()?.unbind());
    let mut sc = scenario.scenario.clone();
    sc.seed = seed;
    let mut sim = forage_core::Simulation::with_allocator(sc, Box::new(PyAllocator(shared.clone())))
        .map_err(|e| {
            scenario_error(forage_scenario::build_diagnostic(
                &scenario.text,
                &scenario.origin,
                &e,
            ))
        })?;
    step_holding_gil(py, &mut sim, &shared, u64::MAX, |_| {})?;
    Ok(sim.report())
}

/// A sweep file (docs/experiments.md) run in full; the tables' text
/// `forage sweep` would write.
#[pyfunction]
#[pyo3(signature = (path, threads = None, progress = None))]
pub fn sweep_csv(
    py: Python<'_>,
    path: std::path::PathBuf,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    let plan = py
        .detach(|| forage_lab::studies::sweep::load_sweep(&path))
        .map_err(scenario_error)?;
    sweep_plan(py, &plan, threads, progress.as_ref())
}

/// A sweep given as its file's keys (`forage.sweep(base, vary=...)`): the
/// same semantics, errors located in the sweep file those keys make,
/// whose text is `origin` (`dir`: where relative `base` paths are). The
/// tables' text.
#[pyfunction]
#[pyo3(signature = (fields, origin, dir, threads = None, progress = None))]
pub fn sweep_fields_csv(
    py: Python<'_>,
    fields: &Bound<'_, PyDict>,
    origin: String,
    dir: Option<std::path::PathBuf>,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    let text = sweep_text(fields)?;
    let plan = py
        .detach(|| forage_lab::studies::sweep::parse_sweep(&text, &origin, dir.as_deref()))
        .map_err(scenario_error)?;
    sweep_plan(py, &plan, threads, progress.as_ref())
}

/// The sweep file that `fields` (the keys `base`, `seeds`, `set`, `vary`,
/// `zip`, `name`, `description`) are, as TOML text.
pub fn sweep_text(fields: &Bound<'_, PyDict>) -> PyResult<String> {
    let value = crate::scenario::to_toml(fields.as_any()).map_err(PyTypeError::new_err)?;
    let toml::Value::Table(t) = value else {
        return Err(PyTypeError::new_err("a sweep's keys are a dict"));
    };
    toml::to_string(&t).map_err(|e| PyValueError::new_err(format!("cannot write the sweep as TOML: {e}")))
}

fn sweep_plan(
    py: Python<'_>,
    plan: &Plan,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    for g in &plan.groups {
        let sc = forage_scenario::parse_str(&g.text, &g.origin).map_err(scenario_error)?;
        builtin_only(sc.allocation.strategy, "sweep")?;
    }
    run_plan(py, plan, threads, progress)
}

/// `forage compare` from Python: the plan of `forage compare SCENARIO
/// --strategies ... --claims ... --team ... --reps N` (a scenario file's
/// path or a built-in's name), run in full. Returns the four tables' text,
/// then the ranking (one row per arm per block, best first) and the paired
/// tests (one row per pair of arms per block, Holm-adjusted over all) as
/// CSV text, the numbers of `forage compare`'s report.
#[pyfunction]
#[pyo3(signature = (scenario, strategies, claims, teams, reps, threads = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn compare_csv(
    py: Python<'_>,
    scenario: String,
    strategies: Vec<String>,
    claims: Vec<Bound<'_, PyAny>>,
    teams: Vec<u64>,
    reps: u64,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<(String, String, String, String, String, String)> {
    use forage_lab::studies::compare;
    let claims = claims
        .iter()
        .map(|c| crate::scenario::to_toml(c).map_err(PyTypeError::new_err))
        .collect::<PyResult<Vec<_>>>()?;
    let opts = compare::Options {
        scenario,
        strategies,
        claims,
        teams,
        reps,
    };
    let plan = py
        .detach(|| compare::plan(&opts))
        .map_err(|e| scenario_error(e.to_string()))?;
    let (runs, robots, states, series) = sweep_plan(py, &plan, threads, progress.as_ref())?;
    let an = compare::analyse::analyse(&table::parse_table(runs.as_bytes()))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let (ranking, pairs) = comparison_tables(&an);
    Ok((runs, robots, states, series, ranking, pairs))
}

/// A comparison's ranking and paired tests as CSV text.
fn comparison_tables(an: &forage_lab::studies::compare::Analysis) -> (String, String) {
    let f = |x: f64| table::float(x);
    let robots = |b: &forage_lab::studies::compare::Block| b.robots.map_or(String::new(), |n| n.to_string());
    let mut ranking = table::csv_line([
        "block", "robots", "measure", "rank", "arm", "runs", "finished", "mean", "sd", "ci_lo", "ci_hi",
    ]);
    // The columns of the pairs table of `forage compare`'s report.
    let mut pairs = table::csv_line([
        "block",
        "robots",
        "measure",
        "a",
        "b",
        "pairs",
        "only_a_finished",
        "only_b_finished",
        "finishing_p",
        "finishing_p_holm",
        "both_finished",
        "diff",
        "ci_lo",
        "ci_hi",
        "a_better",
        "b_better",
        "ties",
        "time_p",
        "time_p_holm",
    ]);
    for b in &an.blocks {
        let measure = b.measure.column().to_string();
        for (rank, &i) in b.ranking.iter().enumerate() {
            let a = &b.arms[i];
            let s = &a.summary;
            ranking.push_str(&table::csv_line([
                b.name.clone(),
                robots(b),
                measure.clone(),
                (rank + 1).to_string(),
                a.arm.clone(),
                a.obs.len().to_string(),
                a.finished.to_string(),
                f(s.mean),
                f(s.sd),
                f(s.ci_lo),
                f(s.ci_hi),
            ]));
        }
        for p in &b.pairs {
            let (c, t) = (&p.cmp, &p.cmp.time);
            pairs.push_str(&table::csv_line([
                b.name.clone(),
                robots(b),
                measure.clone(),
                b.arms[p.a].arm.clone(),
                b.arms[p.b].arm.clone(),
                c.pairs.to_string(),
                c.finishing.only_a.to_string(),
                c.finishing.only_b.to_string(),
                f(c.finishing.p),
                f(p.finishing_holm),
                t.n.to_string(),
                f(t.t.diff),
                f(t.t.ci_lo),
                f(t.t.ci_hi),
                t.a_better.to_string(),
                t.b_better.to_string(),
                t.ties.to_string(),
                f(t.p()),
                f(p.time_holm),
            ]));
        }
    }
    (ranking, pairs)
}
