//! `forage._forage`: the Rust half of the Python package `forage`
//! (docs/python.md). The Python half (`python/forage/`) adds the pandas
//! DataFrames and the PettingZoo-style environment on top.
//!
//! - [`scenario`]: `Scenario` -- built-in, loaded, overridden, as TOML;
//! - [`simulation`]: `Simulation` -- stepping (without the GIL), numpy
//!   state, live changes, the report;
//! - [`allocator`]: a Python object's `choose(robot, candidates)` as a
//!   forage-core `Allocator`;
//! - [`lab`]: many runs and sweeps as the CSV text of `runs.csv` /
//!   `robots.csv`;
//! - [`picture`]: the arena as SVG, PNG or an RGB array, the replay page;
//! - [`cli`]: the forage command line itself (the `forage` crate), run in
//!   this process: the wheel's `forage` command.

use pyo3::prelude::*;
use std::ffi::OsString;

mod allocator;
mod lab;
mod picture;
mod scenario;
mod simulation;

/// The forage command line, run in this process with the GIL released:
/// `argv` as `sys.argv` (`argv[0]` the program's name), `myself` the
/// command that starts this program again (`forage bench` runs each case
/// in a process of its own). Returns the exit status; it never exits the
/// interpreter (`--help` and argument errors return their status too).
#[pyfunction]
fn cli(py: Python<'_>, argv: Vec<OsString>, myself: Vec<OsString>) -> u8 {
    py.detach(|| forage::main_as(myself, argv))
}

pyo3::create_exception!(
    forage,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario or sweep file that does not load, with the forage command's FILE:LINE:COLUMN: FIELD: MESSAGE lines."
);

/// The error a `Diagnostics` (or any scenario problem) becomes in Python.
pub(crate) fn scenario_error(message: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(message.to_string())
}

/// Parses JSON text with Python's `json` module (so a report is exactly
/// what `json.loads` makes of `forage run --json`).
pub(crate) fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymodule]
fn _forage(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("PUCK_STATES", simulation::PUCK_STATES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(scenario::builtins, m)?)?;
    m.add_function(wrap_pyfunction!(lab::run_many_csv, m)?)?;
    m.add_function(wrap_pyfunction!(lab::sweep_csv, m)?)?;
    m.add_function(wrap_pyfunction!(lab::sweep_fields_csv, m)?)?;
    m.add_function(wrap_pyfunction!(lab::compare_csv, m)?)?;
    m.add_function(wrap_pyfunction!(picture::html, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    Ok(())
}
