//! `allocation.strategy = "python"`: a Python object's
//! `choose(robot, candidates) -> index | None`, called by the step loop at
//! each decision through forage-core's generic [`Allocator`] interface
//! (core knows nothing of Python).

use forage_core::allocation::{Allocator, Candidate, Chooser, Memory};
use forage_core::id::PuckId;
use forage_core::rng::RobotRng;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// What the simulation and its allocator share: the Python object, the
/// first exception it raised (raised again by `Simulation.step`), and the
/// number of calls made.
pub struct Shared {
    object: Py<PyAny>,
    error: Mutex<Option<PyErr>>,
    calls: AtomicU64,
}

impl Shared {
    pub fn new(object: Py<PyAny>) -> Arc<Shared> {
        Arc::new(Shared {
            object,
            error: Mutex::new(None),
            calls: AtomicU64::new(0),
        })
    }

    /// The exception `choose` raised (or the bad answer it gave), once.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().map_or(None, |mut e| e.take())
    }

    pub fn failed(&self) -> bool {
        self.error.lock().is_ok_and(|e| e.is_some())
    }

    pub fn calls(&self) -> u64 {
        self.calls.load(Ordering::Relaxed)
    }

    pub fn object(&self, py: Python<'_>) -> Py<PyAny> {
        self.object.clone_ref(py)
    }

    fn fail(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
    }
}

/// The allocator the step loop calls.
pub struct PyAllocator(pub Arc<Shared>);

impl Allocator for PyAllocator {
    fn choose(
        &self,
        robot: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        // Nothing to decide, or the object has already failed (the step
        // that raised ends and `step` raises the exception).
        if candidates.is_empty() || self.0.failed() {
            return None;
        }
        self.0.calls.fetch_add(1, Ordering::Relaxed);
        Python::attach(|py| match call(py, &self.0.object, robot, candidates) {
            Ok(choice) => choice.map(|i| candidates[i].puck),
            Err(e) => {
                self.0.fail(e);
                None
            }
        })
    }

    /// One interpreter: every decision on one thread, in robot-id order.
    fn parallel(&self) -> bool {
        false
    }
}

/// Steps `sim`, whose allocator shares `shared`, up to `n` steps, holding the
/// GIL (every decision calls into Python: giving it up and taking it back
/// at each one would cost more than it frees), calling `after` after each
/// step; stops at the step in which `choose` failed and raises its
/// exception. Returns the steps run.
pub fn step_holding_gil(
    py: Python<'_>,
    sim: &mut forage_core::Simulation,
    shared: &Shared,
    n: u64,
    mut after: impl FnMut(&forage_core::Simulation),
) -> PyResult<u64> {
    let mut done = 0;
    while done < n && sim.ended().is_none() {
        sim.step();
        after(sim);
        done += 1;
        if let Some(e) = shared.take_error() {
            return Err(e);
        }
        if done % 64 == 0 {
            py.check_signals()?;
        }
    }
    Ok(done)
}

/// Calls `object.choose(robot, candidates)` and checks its answer.
fn call(
    py: Python<'_>,
    object: &Py<PyAny>,
    robot: &Chooser,
    candidates: &[Candidate],
) -> PyResult<Option<usize>> {
    let r = PyDict::new(py);
    r.set_item("id", robot.id.0)?;
    r.set_item("x", robot.pos.x)?;
    r.set_item("y", robot.pos.y)?;
    r.set_item("home", robot.at_home.map(|h| (h.x, h.y)))?;
    r.set_item("time", robot.now)?;
    let reference = robot.reference();
    let list = PyList::empty(py);
    for c in candidates {
        let d = PyDict::new(py);
        d.set_item("puck", c.puck.0)?;
        d.set_item("kind", c.kind.0)?;
        d.set_item("x", c.pos.x)?;
        d.set_item("y", c.pos.y)?;
        d.set_item("distance", c.pos.dist(reference))?;
        list.append(d)?;
    }
    let answer = object.bind(py).call_method1("choose", (r, list))?;
    if answer.is_none() {
        return Ok(None);
    }
    let bad = || {
        format!(
            "choose() returned {}; expected an index into candidates (0..{}) or None",
            answer.repr().map_or_else(|_| "?".to_string(), |s| s.to_string()),
            candidates.len() - 1
        )
    };
    if answer.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(bad()));
    }
    let i: i64 = answer.extract().map_err(|_| PyTypeError::new_err(bad()))?;
    if i < 0 || i as usize >= candidates.len() {
        return Err(PyValueError::new_err(bad()));
    }
    Ok(Some(i as usize))
}
