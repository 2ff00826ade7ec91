//! `forage.Simulation`: a running mission. Stepping releases the GIL
//! (unless a Python allocator needs it at every decision); the robots' and
//! pucks' state comes out as numpy columns filled in Rust, one array per
//! field, with no Python object per robot.

use crate::allocator::{step_holding_gil, PyAllocator, Shared};
use crate::picture;
use crate::scenario::{self, Scenario};
use crate::{json_loads, scenario_error};
use forage_core::geom::{Obstacle, Vec2};
use forage_core::id::{Id, KindId, RobotId};
use forage_core::mission::change::rect_obstacle;
use forage_core::scenario::{Change, Strategy};
use forage_core::world::PuckState;
use forage_view::replay::{RecordOptions, Recorder};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString, PyTuple};
use std::path::PathBuf;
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
    /// What it was built from, for pickling: the scenario as given (the
    /// seed is the simulation's) and the thread count.
    source: Scenario,
    threads: usize,
    /// What was done to it besides stepping, in order, with the step it was
    /// done at: live changes and the start of a recording. Pickling replays
    /// them (the simulation is deterministic), so an unpickled copy is in
    /// the same state.
    history: Vec<Done>,
    recording: Option<Recording>,
}

/// One thing done to a simulation besides stepping (see `history`).
enum Done {
    Inject {
        at: u64,
        event: String,
        fields: Py<PyDict>,
    },
    Record {
        at: u64,
        every: u32,
        path: Option<PathBuf>,
    },
}

/// A recording in progress: the replay so far, and where it goes when the
/// mission ends.
struct Recording {
    recorder: Recorder,
    path: Option<PathBuf>,
    /// Whether the file at `path` has been written.
    written: bool,
}

#[pymethods]
impl Simulation {
    /// `scenario` is a `Scenario`, a scenario file's path or a built-in's
    /// name. `seed` replaces the scenario's (None keeps it; an int in
    /// 0..=2**64-1). `allocator` is the object whose `choose(robot,
    /// candidates)` decides when the scenario sets `allocation.strategy =
    /// "python"`. `threads` is for the per-robot pass (results are
    /// identical for any count; a Python allocator always decides on one
    /// thread).
    #[new]
    #[pyo3(signature = (scenario, seed = None, allocator = None, threads = 1))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        allocator: Option<Py<PyAny>>,
        threads: usize,
    ) -> PyResult<Simulation> {
        let source = Scenario::resolve(scenario)?;
        let mut sc = source.scenario.clone();
        if let Some(s) = seed {
            sc.seed = scenario::seed(s)?;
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
                &source.text,
                &source.origin,
                &e,
            ))
        })?;
        sim.set_threads(threads).map_err(PyRuntimeError::new_err)?;
        Ok(Simulation {
            sim,
            python,
            source,
            threads,
            history: Vec::new(),
            recording: None,
        })
    }

    /// Runs up to `n` steps (fewer if the mission ends); returns how many
    /// ran. An exception raised by a Python allocator ends the step it was
    /// raised in and is raised here. A recording gets every step; its file
    /// (`record(path)`) is written when the mission ends.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let done = match (self.python.clone(), self.recording.as_mut()) {
            // In pieces of about 0.2 M robot-steps, so Ctrl-C is noticed.
            (None, None) => {
                let piece = (200_000 / self.sim.world().robots.len().max(1)).max(1) as u64;
                let mut done = 0;
                while done < n && self.sim.ended().is_none() {
                    let k = piece.min(n - done);
                    done += py.detach(|| self.sim.advance(k));
                    py.check_signals()?;
                }
                done
            }
            (None, Some(rec)) => {
                let piece = (200_000 / self.sim.world().robots.len().max(1)).max(1) as u64;
                let sim = &mut self.sim;
                let mut done = 0;
                while done < n && sim.ended().is_none() {
                    let k = piece.min(n - done);
                    done += py.detach(|| {
                        let mut ran = 0;
                        while ran < k && sim.ended().is_none() {
                            sim.step();
                            rec.recorder.observe(sim);
                            ran += 1;
                        }
                        ran
                    });
                    py.check_signals()?;
                }
                done
            }
            (Some(shared), rec) => {
                let mut rec = rec.map(|r| &mut r.recorder);
                step_holding_gil(py, &mut self.sim, &shared, n, |sim| {
                    if let Some(r) = rec.as_deref_mut() {
                        r.observe(sim);
                    }
                })?
            }
        };
        self.write_recording_if_ended()?;
        Ok(done)
    }

    /// Runs to the end of the mission and returns the report.
    fn run<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.step(py, u64::MAX)?;
        self.report(py)
    }

    /// Simulated seconds elapsed, as the step makes them (rounded to the
    /// decimals of dt: 380.4, not 380.40000000000003).
    #[getter]
    fn time(&self) -> f64 {
        forage_core::time::round(self.sim.time(), self.sim.scenario().dt)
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

    /// The scenario's `max_time`, seconds.
    #[getter]
    fn max_time(&self) -> f64 {
        self.sim.scenario().max_time
    }

    /// The seed it runs with.
    #[getter]
    fn seed(&self) -> u64 {
        self.sim.scenario().seed
    }

    /// The scenario it was built from, as given (`seed` is the one it runs
    /// with).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.source.clone()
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
                    Ok(name) => forage_core::mission::change::kind_named(&self.sim, &name)
                        .map_err(|e| PyValueError::new_err(e.to_string()))?,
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
        let at = self.sim.steps();
        let applied = self.sim.inject(change);
        if applied.is_ok() {
            let fields = match fields {
                Some(f) => f.copy()?,
                None => PyDict::new(py),
            };
            self.history.push(Done::Inject {
                at,
                event: event.to_string(),
                fields: fields.unbind(),
            });
        }
        match applied {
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

    /// Records the mission from now on, a frame every `every` steps, as
    /// `forage run --record` does: `replay()` gives the replay so far at
    /// any time, and with `path` the file is written when the mission ends
    /// (replaced whole, as every output of forage is).
    #[pyo3(signature = (path = None, every = 1))]
    fn record(&mut self, path: Option<PathBuf>, every: u32) -> PyResult<()> {
        if every == 0 {
            return Err(PyValueError::new_err(
                "every must be at least 1 (a frame every N steps)",
            ));
        }
        if self.recording.is_some() {
            return Err(PyRuntimeError::new_err(
                "this Simulation is recording already (one recording per simulation)",
            ));
        }
        forage_scenario::limits::Cost::of(self.sim.scenario())
            .check_replay(every, &forage_scenario::limits::Limits::current())
            .map_err(PyValueError::new_err)?;
        self.history.push(Done::Record {
            at: self.sim.steps(),
            every,
            path: path.clone(),
        });
        self.recording = Some(Recording {
            recorder: Recorder::new(&self.sim, RecordOptions { every }),
            path,
            written: false,
        });
        self.write_recording_if_ended()
    }

    /// Whether `record()` was called.
    #[getter]
    fn recording(&self) -> bool {
        self.recording.is_some()
    }

    /// The replay recorded so far, as the bytes of a `.frg` file (docs/
    /// replay-format.md): complete, so `forage view`, `forage.html` and
    /// `forage snapshot` read it; a mission still running ends it as
    /// "interrupted".
    fn replay<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.replay_bytes()?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The world now as an image: `target` "svg" returns the SVG text,
    /// "png" the PNG bytes; a path ending in .svg or .png writes that file
    /// and returns None. `width` in pixels; `caption` draws the time,
    /// deliveries and a scale bar under the arena (as `forage snapshot`
    /// does unless `--no-caption`).
    #[pyo3(signature = (target = None, width = 800, caption = true))]
    fn snapshot<'py>(
        &self,
        py: Python<'py>,
        target: Option<&Bound<'py, PyAny>>,
        width: u32,
        caption: bool,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let scene = picture::scene_of(&self.sim, caption);
        let svg = PyString::new(py, "svg").into_any();
        let target = target.unwrap_or(&svg);
        picture::snapshot(py, &scene, &picture::title_of(&self.sim), target, width)
    }

    /// The world now as an (H, W, 3) uint8 array (RGB), drawn by forage's
    /// own renderer (`forage snapshot`'s PNG): what
    /// `ForagingEnv(render_mode="rgb_array").render()` returns.
    #[pyo3(signature = (width = 640, caption = true))]
    fn image<'py>(&self, py: Python<'py>, width: u32, caption: bool) -> PyResult<Bound<'py, PyAny>> {
        let scene = picture::scene_of(&self.sim, caption);
        picture::rgb_array(py, &scene, width)
    }

    /// A notebook shows a Simulation as its arena now (SVG).
    fn _repr_svg_(&self) -> String {
        let scene = picture::scene_of(&self.sim, true);
        forage_view::draw::to_svg(&scene, 640, &picture::title_of(&self.sim))
    }

    /// A recording Simulation shows in a notebook as the replay viewer (the
    /// page of `forage run --html`, in a frame); one that is not recording
    /// as its SVG (None here lets the notebook pick `_repr_svg_`).
    fn _repr_html_(&self) -> PyResult<Option<String>> {
        if self.recording.is_none() {
            return Ok(None);
        }
        let page = forage_view::html::replay_page(&self.replay_bytes()?, &picture::title_of(&self.sim));
        Ok(Some(picture::iframe(&page)))
    }

    /// The robots as a pandas DataFrame, one row per robot: the columns of
    /// `robots()`, with `state` and `speciality` as categoricals (state
    /// names, kind names; a robot for any kind has a missing speciality)
    /// and `carrying` / `target` as nullable ints (missing for none).
    fn robots_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let columns = self.robots(py)?;
        py.import("forage._frames")?
            .call_method1("robots_frame", (columns, self.state_names(), self.kinds()))
    }

    /// The pucks as a pandas DataFrame, one row per puck: `kind` and
    /// `state` as categoricals, `robot` and `home` as nullable ints
    /// (missing for none; `home` a home index).
    fn pucks_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let columns = self.pucks(py)?;
        py.import("forage._frames")?
            .call_method1("pucks_frame", (columns, PUCK_STATES.to_vec(), self.kinds()))
    }

    /// Pickled as what rebuilds it: the scenario, the seed, the thread
    /// count, the steps run and the live changes and recording made on the
    /// way; unpickling runs the mission again to the same step (the same
    /// seed gives the same run), so the copy is in the same state and goes
    /// on identically. Costs the steps again. A Python allocator cannot be
    /// rebuilt that way (its object's state is its own): that is refused.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        if self.python.is_some() {
            return Err(PyTypeError::new_err(
                "cannot pickle a Simulation with a Python allocator: unpickling replays the run, and the allocator object's own state cannot be replayed; pickle the Scenario and the seed instead and build forage.Simulation(scenario, seed=..., allocator=...) where it is needed",
            ));
        }
        let state = PyDict::new(py);
        state.set_item("scenario", self.source.clone())?;
        state.set_item("seed", self.sim.scenario().seed)?;
        state.set_item("threads", self.threads)?;
        state.set_item("steps", self.sim.steps())?;
        let history = PyList::empty(py);
        for d in &self.history {
            let item: Bound<'py, PyTuple> = match d {
                Done::Inject { at, event, fields } => {
                    ("inject", *at, event.as_str(), fields.bind(py).clone()).into_pyobject(py)?
                }
                Done::Record { at, every, path } => {
                    // A file already written is not written again.
                    let written = self.recording.as_ref().is_some_and(|r| r.written);
                    let path = if written { None } else { path.clone() };
                    ("record", *at, *every, path).into_pyobject(py)?
                }
            };
            history.append(item)?;
        }
        state.set_item("history", history)?;
        let rebuild = py.import("forage")?.getattr("_simulation_from_pickle")?;
        Ok((rebuild, (state,)))
    }

    /// Rebuilds a pickled Simulation (see `__reduce__`).
    #[staticmethod]
    fn _restore(py: Python<'_>, state: &Bound<'_, PyDict>) -> PyResult<Simulation> {
        let item = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(k)?
                .ok_or_else(|| PyValueError::new_err(format!("a pickled Simulation has no `{k}`")))
        };
        let scenario = item("scenario")?;
        let seed = item("seed")?;
        let threads: usize = item("threads")?.extract()?;
        let steps: u64 = item("steps")?.extract()?;
        let mut sim = Simulation::new(&scenario, Some(&seed), None, threads)?;
        for d in item("history")?.try_iter()? {
            let d = d?;
            let what: String = d.get_item(0)?.extract()?;
            let at: u64 = d.get_item(1)?.extract()?;
            sim.step(py, at.saturating_sub(sim.sim.steps()))?;
            if what == "inject" {
                let event: String = d.get_item(2)?.extract()?;
                let fields = d.get_item(3)?;
                sim.inject(py, &event, Some(fields.cast::<PyDict>()?))?;
            } else {
                let every: u32 = d.get_item(2)?.extract()?;
                let path: Option<PathBuf> = d.get_item(3)?.extract()?;
                sim.record(path, every)?;
            }
        }
        sim.step(py, steps.saturating_sub(sim.sim.steps()))?;
        if sim.sim.steps() != steps {
            return Err(PyRuntimeError::new_err(format!(
                "the pickled Simulation was at step {steps}, but its run ended at step {}",
                sim.sim.steps()
            )));
        }
        Ok(sim)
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

impl Simulation {
    /// The replay so far: the recorder's bytes with an end record.
    fn replay_bytes(&self) -> PyResult<Vec<u8>> {
        match &self.recording {
            Some(r) => Ok(r.recorder.clone().finish(&self.sim)),
            None => Err(PyRuntimeError::new_err(
                "this Simulation is not recording: call sim.record() (or sim.record(path)) before stepping",
            )),
        }
    }

    /// Writes the recording's file once the mission has ended.
    fn write_recording_if_ended(&mut self) -> PyResult<()> {
        if self.sim.ended().is_none() {
            return Ok(());
        }
        let Some(r) = self.recording.as_mut() else {
            return Ok(());
        };
        if r.written {
            return Ok(());
        }
        let Some(path) = r.path.clone() else {
            return Ok(());
        };
        let bytes = r.recorder.clone().finish(&self.sim);
        forage_scenario::output::write(&path, &bytes)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        r.written = true;
        Ok(())
    }
}
