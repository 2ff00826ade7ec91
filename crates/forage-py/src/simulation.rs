//! `forage.Simulation`: a running mission. Stepping releases the GIL
//! (unless a Python allocator needs it at every decision); the robots' and
//! pucks' state comes out as numpy columns filled in Rust, one array per
//! field, with no Python object per robot.

use crate::allocator::{step_holding_gil, PyAllocator, Shared};
use crate::scenario::Scenario;
use crate::{json_loads, scenario_error};
use forage_core::geom::{Obstacle, Vec2};
use forage_core::id::{Id, KindId, RobotId};
use forage_core::mission::change::rect_obstacle;
use forage_core::scenario::{Change, Strategy};
use forage_core::world::PuckState;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The codes of `Simulation.pucks()["state"]`, by value.
pub const PUCK_STATES: [&str; 4] = ["free", "claimed", "carried", "delivered"];

/// Refuses an allocator object for a scenario whose strategy is not
/// `python` (it would be silently ignored otherwise).
pub fn check_allocator(given: bool, strategy: Strategy) -> PyResult<()> {
    if given && strategy != Strategy::Python {
        return Err(PyValueError::new_err(format!(
            "allocator= is for scenarios with allocation.strategy = \"python\", and this one's is \"{}\"; use scenario.with_overrides({{\"allocation.strategy\": \"python\"}})",
            strategy.name()
        )));
    }
    Ok(())
}

/// A mission being simulated.
#[pyclass(module = "forage")]
pub struct Simulation {
    sim: forage_core::Simulation,
    /// The Python allocator, when `allocation.strategy = "python"`.
    python: Option<Arc<Shared>>,
}

#[pymethods]
impl Simulation {
    /// `seed` replaces the scenario's (None keeps it). `allocator` is the
    /// object whose `choose(robot, candidates)` decides when the scenario
    /// sets `allocation.strategy = "python"`. `threads` is for the
    /// per-robot pass (results are identical for any count; a Python
    /// allocator always decides on one thread).
    #[new]
    #[pyo3(signature = (scenario, seed = None, allocator = None, threads = 1))]
    fn new(
        scenario: &Scenario,
        seed: Option<u64>,
        allocator: Option<Py<PyAny>>,
        threads: usize,
    ) -> PyResult<Simulation> {
        let mut sc = scenario.scenario.clone();
        if let Some(s) = seed {
            sc.seed = s;
        }
        check_allocator(allocator.is_some(), sc.allocation.strategy)?;
        let python = allocator.map(Shared::new);
        if threads == 0 {
            return Err(PyValueError::new_err("threads must be at least 1"));
        }
        let built = match &python {
            Some(shared) => {
                forage_core::Simulation::with_allocator(sc, Box::new(PyAllocator(shared.clone())))
            }
            None => forage_core::Simulation::new(sc),
        };
        let mut sim = built.map_err(|e| {
            scenario_error(forage_scenario::build_diagnostic(
                &scenario.text,
                &scenario.origin,
                &e,
            ))
        })?;
        sim.set_threads(threads).map_err(PyRuntimeError::new_err)?;
        Ok(Simulation { sim, python })
    }

    /// Runs up to `n` steps (fewer if the mission ends); returns how many
    /// ran. An exception raised by a Python allocator ends the step it was
    /// raised in and is raised here.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        match self.python.clone() {
            // In pieces of about 0.2 M robot-steps, so Ctrl-C is noticed.
            None => {
                let piece = (200_000 / self.sim.world().robots.len().max(1)).max(1) as u64;
                let mut done = 0;
                while done < n && self.sim.ended().is_none() {
                    let k = piece.min(n - done);
                    done += py.detach(|| self.sim.advance(k));
                    py.check_signals()?;
                }
                Ok(done)
            }
            Some(shared) => step_holding_gil(py, &mut self.sim, &shared, n),
        }
    }

    /// Runs to the end of the mission and returns the report.
    fn run<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.step(py, u64::MAX)?;
        self.report(py)
    }

    /// Simulated seconds elapsed.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps()
    }

    /// Whether the mission has ended (`end_reason` says why).
    #[getter]
    fn done(&self) -> bool {
        self.sim.ended().is_some()
    }

    /// `all_delivered`, `max_time`, `no_robot_left`, `stalled`, or None while it runs.
    #[getter]
    fn end_reason(&self) -> Option<&'static str> {
        self.sim.ended().map(|e| e.name())
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.sim.scenario().dt
    }

    /// The FSA's state names; `robots()["state"]` indexes them.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.sim.world().fsa.state_names.clone()
    }

    /// Puck kinds; `kind` and `speciality` columns index them.
    #[getter]
    fn kinds(&self) -> Vec<String> {
        self.sim.world().kinds.to_vec()
    }

    /// The arena's (min_x, min_y, max_x, max_y) in metres.
    #[getter]
    fn arena(&self) -> (f64, f64, f64, f64) {
        let a = &self.sim.world().arena;
        (a.min.x, a.min.y, a.max.x, a.max.y)
    }

    /// How far and how wide the robots see: (sensor_range m, field of view rad).
    #[getter]
    fn sensing(&self) -> (f64, f64) {
        let b = &self.sim.scenario().robots.body;
        (b.sensor_range, b.field_of_view)
    }

    /// Calls made to the Python allocator's `choose` so far (0 without one).
    #[getter]
    fn decisions(&self) -> u64 {
        self.python.as_ref().map_or(0, |s| s.calls())
    }

    /// The Python allocator, if any.
    #[getter]
    fn allocator(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.python.as_ref().map(|s| s.object(py))
    }

    /// Every robot as numpy columns, indexed by robot id: `id`, `x`, `y`,
    /// `heading` (rad from +x), `state` (index into `state_names`),
    /// `alive`, `carrying` and `target` (puck id, -1 for none),
    /// `speciality` (kind, -1 = any kind), `delivered`, `distance_m`.
    fn robots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rs = &self.sim.world().robots;
        fn id(o: Option<impl Id>) -> i64 {
            o.map_or(-1, |v| v.index() as i64)
        }
        let d = PyDict::new(py);
        d.set_item(
            "id",
            rs.iter()
                .map(|r| r.id.index() as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "x",
            rs.iter().map(|r| r.pos.x).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "y",
            rs.iter().map(|r| r.pos.y).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "heading",
            rs.iter()
                .map(|r| r.heading())
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "state",
            rs.iter()
                .map(|r| r.state as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "alive",
            rs.iter().map(|r| r.alive).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "carrying",
            rs.iter()
                .map(|r| id(r.carrying))
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "target",
            rs.iter()
                .map(|r| id(r.target))
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "speciality",
            rs.iter()
                .map(|r| id(r.speciality))
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "delivered",
            rs.iter()
                .map(|r| r.metrics.delivered as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "distance_m",
            rs.iter()
                .map(|r| r.metrics.distance)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        Ok(d)
    }

    /// Every puck as numpy columns, indexed by puck id: `id`, `x`, `y`
    /// (a carried puck is where its carrier holds it), `kind`, `state`
    /// (index into `forage.PUCK_STATES`), `robot` (the claimant or carrier,
    /// -1 for none), `home` (where it was delivered, -1 until then).
    fn pucks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let w = self.sim.world();
        let ps = &w.pucks;
        let n = ps.len();
        let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut state, mut robot, mut home) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for p in ps {
            let at = w.puck_position(p.id);
            x.push(at.x);
            y.push(at.y);
            let (s, r, h) = match p.state {
                PuckState::Free => (0i64, -1i64, -1i64),
                PuckState::Claimed(r) => (1, r.index() as i64, -1),
                PuckState::Carried(r) => (2, r.index() as i64, -1),
                PuckState::Delivered(h) => (3, -1, h.index() as i64),
            };
            state.push(s);
            robot.push(r);
            home.push(h);
        }
        let d = PyDict::new(py);
        d.set_item(
            "id",
            ps.iter()
                .map(|p| p.id.index() as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item("x", x.into_pyarray(py))?;
        d.set_item("y", y.into_pyarray(py))?;
        d.set_item(
            "kind",
            ps.iter()
                .map(|p| p.kind.index() as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item("state", state.into_pyarray(py))?;
        d.set_item("robot", robot.into_pyarray(py))?;
        d.set_item("home", home.into_pyarray(py))?;
        Ok(d)
    }

    /// What every robot perceives now, as numpy columns with one row per
    /// (robot, puck) pair: `robot`, `puck`, `kind`, `x`, `y`, `distance`
    /// (from the robot). A robot's rows are the pucks it senses and may take
    /// -- range, field of view, occlusion, claims it can hear of, its
    /// speciality -- in puck-id order: the candidates its next decision
    /// would get (a Python allocator's `candidates`).
    fn perceived<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let all = py.detach(|| self.sim.perceived());
        let robots = &self.sim.world().robots;
        let n: usize = all.iter().map(Vec::len).sum();
        let (mut robot, mut puck, mut kind) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let (mut x, mut y, mut distance) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (r, cands) in all.iter_ids() {
            for c in cands {
                robot.push(r.index() as i64);
                puck.push(c.puck.index() as i64);
                kind.push(c.kind.index() as i64);
                x.push(c.pos.x);
                y.push(c.pos.y);
                distance.push(c.pos.dist(robots[r].pos));
            }
        }
        let d = PyDict::new(py);
        d.set_item("robot", robot.into_pyarray(py))?;
        d.set_item("puck", puck.into_pyarray(py))?;
        d.set_item("kind", kind.into_pyarray(py))?;
        d.set_item("x", x.into_pyarray(py))?;
        d.set_item("y", y.into_pyarray(py))?;
        d.set_item("distance", distance.into_pyarray(py))?;
        Ok(d)
    }

    /// A live change, as the viewer makes them (`forage serve`):
    /// `inject("add_puck", kind=K, x=X, y=Y)` (K an index or a kind name),
    /// `inject("add_obstacle", min=(x, y), max=(x, y))` or
    /// `inject("add_obstacle", centre=(x, y), radius=R)`,
    /// `inject("fail_robot", robot=ID)`. Refused changes raise ValueError
    /// with the viewer's message and change nothing; an obstacle that traps
    /// a robot or puck (no free place nearby) is added with a UserWarning.
    #[pyo3(signature = (event, **fields))]
    fn inject(&mut self, py: Python<'_>, event: &str, fields: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let get = |k: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
            match fields {
                Some(f) => f.get_item(k),
                None => Ok(None),
            }
        };
        let known: &[&str] = match event {
            "add_puck" => &["kind", "x", "y"],
            "add_obstacle" => &["min", "max", "centre", "radius"],
            "fail_robot" => &["robot"],
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown event `{}`; expected add_puck, add_obstacle or fail_robot",
                    forage_core::text::escape(other)
                )))
            }
        };
        if let Some(f) = fields {
            for (k, _) in f.iter() {
                let k: String = k.extract()?;
                if !known.contains(&k.as_str()) {
                    return Err(PyTypeError::new_err(format!(
                        "{event} takes {}, not `{k}`",
                        known.join(", ")
                    )));
                }
            }
        }
        let num = |k: &str| -> PyResult<Option<f64>> { get(k)?.map(|v| v.extract::<f64>()).transpose() };
        let point = |k: &str| -> PyResult<Option<Vec2>> {
            get(k)?
                .map(|v| v.extract::<(f64, f64)>().map(|(x, y)| Vec2::new(x, y)))
                .transpose()
        };
        let change = match event {
            "add_puck" => {
                let (Some(kind), Some(x), Some(y)) = (get("kind")?, num("x")?, num("y")?) else {
                    return Err(PyTypeError::new_err("add_puck needs kind, x and y"));
                };
                let kind = match kind.extract::<String>() {
                    Ok(name) => self
                        .sim
                        .world()
                        .kinds
                        .iter_ids()
                        .find(|(_, k)| **k == name)
                        .map(|(k, _)| k)
                        .ok_or_else(|| {
                            PyValueError::new_err(format!(
                                "there is no kind `{}`; kinds are {}",
                                forage_core::text::escape(&name),
                                self.sim.world().kinds.as_slice().join(", ")
                            ))
                        })?,
                    Err(_) => KindId::saturating(kind.extract::<u64>().map_err(|_| {
                        PyTypeError::new_err("add_puck: kind is a kind index (int) or name (str)")
                    })?),
                };
                Change::add_puck(self.sim.scenario(), kind, Vec2::new(x, y))
            }
            "add_obstacle" => match (point("min")?, point("max")?, point("centre")?, num("radius")?) {
                (Some(a), Some(b), None, None) => Change::AddObstacle(rect_obstacle(a, b)),
                (None, None, Some(centre), Some(radius)) => {
                    Change::AddObstacle(Obstacle::Circle { centre, radius })
                }
                _ => {
                    return Err(PyTypeError::new_err(
                        "add_obstacle needs min and max, or centre and radius",
                    ))
                }
            },
            _ => {
                let Some(r) = get("robot")? else {
                    return Err(PyTypeError::new_err("fail_robot needs robot"));
                };
                let robot = r
                    .extract::<u64>()
                    .map_err(|_| PyTypeError::new_err("fail_robot: robot is a robot id (int >= 0)"))?;
                Change::FailRobot {
                    robot: RobotId::saturating(robot),
                }
            }
        };
        match self.sim.inject(change) {
            Ok(None) => Ok(()),
            // Applied: a warning, not an error (the change was made).
            Ok(Some(warning)) => {
                let message = std::ffi::CString::new(warning.replace('\0', " "))
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &message, 1)
            }
            Err(e) => Err(PyValueError::new_err(e.to_string())),
        }
    }

    /// The report as `forage run --json` prints it, parsed by `json.loads`.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let report = py.detach(|| self.sim.report());
        let text = serde_json::to_string(&report)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the report: {e}")))?;
        json_loads(py, &text)
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, seed={}, t={:.1} s, {})",
            self.sim.scenario().name,
            self.sim.scenario().seed,
            self.sim.time(),
            self.sim.ended().map_or("running", |e| e.name())
        )
    }
}
