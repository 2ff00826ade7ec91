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
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

/// Runs every run of `plan` on `threads` threads (None = one per core) and
/// returns the `runs.csv` and `robots.csv` text, rows in plan order.
fn run_plan(plan: &Plan, threads: Option<usize>) -> Result<(String, String), String> {
    let reports = run_reports(plan, threads)?;
    tables(plan, reports)
}

/// Every run's report, in plan order.
fn run_reports(
    plan: &Plan,
    threads: Option<usize>,
) -> Result<Vec<Result<forage_core::Report, String>>, String> {
    let threads = match threads {
        Some(0) => return Err("threads must be at least 1".into()),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    Ok(pool.install(|| {
        plan.runs
            .par_iter()
            .map(|r| forage_lab::engine::exec::run_one(plan, r))
            .collect()
    }))
}

/// The `runs.csv` and `robots.csv` text of finished runs, or the failures.
fn tables(
    plan: &Plan,
    reports: Vec<Result<forage_core::Report, String>>,
) -> Result<(String, String), String> {
    let mut runs = table::csv_line(results::run_header(&plan.label_columns, &plan.param_columns));
    let mut robots = table::csv_line(results::ROBOT_COLUMNS);
    let mut failures = Vec::new();
    for (run, report) in plan.runs.iter().zip(reports) {
        match report {
            Ok(r) => {
                runs.push_str(&results::run_row(plan, run, &r));
                robots.push_str(&results::robot_rows(run, &r));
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
    Ok((runs, robots))
}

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
/// the other, in seed order, so they are reproducible.
#[pyfunction]
#[pyo3(signature = (scenario, seeds, threads = None, allocator = None))]
pub fn run_many_csv(
    py: Python<'_>,
    scenario: &Scenario,
    seeds: Vec<u64>,
    threads: Option<usize>,
    allocator: Option<Bound<'_, PyAny>>,
) -> PyResult<(String, String)> {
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
    };
    let Some(factory) = allocator else {
        return py
            .detach(|| run_plan(&plan, threads))
            .map_err(PyRuntimeError::new_err);
    };
    if threads == Some(0) {
        return Err(PyRuntimeError::new_err("threads must be at least 1"));
    }
    let mut reports = Vec::with_capacity(plan.runs.len());
    for run in &plan.runs {
        reports.push(Ok(run_python(py, scenario, run.seed, &factory)?));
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

/// A sweep file (docs/experiments.md) run in full; the `runs.csv` and
/// `robots.csv` text `forage sweep` would write.
#[pyfunction]
#[pyo3(signature = (path, threads = None))]
pub fn sweep_csv(
    py: Python<'_>,
    path: std::path::PathBuf,
    threads: Option<usize>,
) -> PyResult<(String, String)> {
    let plan = py
        .detach(|| forage_lab::studies::sweep::load_sweep(&path))
        .map_err(scenario_error)?;
    for g in &plan.groups {
        let sc = forage_scenario::parse_str(&g.text, &g.origin).map_err(scenario_error)?;
        builtin_only(sc.allocation.strategy, "sweep")?;
    }
    py.detach(|| run_plan(&plan, threads))
        .map_err(PyRuntimeError::new_err)
}
