//! A live session: a running simulation, its recording, and the changes a
//! user made while it ran, kept as timed events so that the session can be
//! saved as a scenario file that reproduces it.

use crate::replay::{RecordOptions, Recorder};
use forage_core::geom::Obstacle;
use forage_core::scenario::Scenario;
use forage_core::Simulation;
use forage_scenario::limits::{Cost, Limits};

/// The largest seed a session can be saved with: a scenario file's seed is
/// a TOML integer, and TOML integers stop at `i64::MAX`.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// The most changes one session keeps. Each one stays in memory (and in the
/// saved scenario) for the rest of the session; a restart clears them.
pub const MAX_EDITS: usize = 100_000;

/// Why `seed` cannot start a session, if it cannot.
pub fn check_seed(seed: u64) -> Result<(), String> {
    if seed > MAX_SEED {
        return Err(format!(
            "seed {seed} is too large to save in a scenario file; use a seed from 0 to {MAX_SEED}"
        ));
    }
    Ok(())
}

pub use forage_core::edit::{puck_look, rect_obstacle, Edit};

pub struct Session {
    origin: String,
    text: String,
    base: Scenario,
    sim: Simulation,
    recorder: Recorder,
    opts: RecordOptions,
    /// (time, change), in the order they were made.
    edits: Vec<(f64, Edit)>,
    /// Changes applied since the last recorded frame (shown by [`Session::flush`]).
    unshown: bool,
    /// What the saved session will cost (see `forage_scenario::limits`),
    /// kept up to date as changes are made: a change with which the saved
    /// file would exceed a limit is refused, so the file always loads.
    cost: Cost,
}

impl Session {
    /// Starts `scenario` (read from `text`, named `origin` in messages).
    pub fn new(
        scenario: Scenario,
        text: String,
        origin: &str,
        opts: RecordOptions,
    ) -> Result<Session, String> {
        check_seed(scenario.seed).map_err(|e| format!("{origin}: {e}"))?;
        let sim = Simulation::new(scenario.clone()).map_err(|e| format!("{origin}: {e}"))?;
        let recorder = Recorder::new(&sim, opts);
        Ok(Session {
            origin: origin.to_string(),
            text,
            sim,
            recorder,
            opts,
            edits: Vec::new(),
            unshown: false,
            cost: Cost::of(&scenario),
            base: scenario,
        })
    }

    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The recording so far (header and frames, no end record).
    pub fn bytes(&self) -> &[u8] {
        self.recorder.bytes()
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> u32 {
        self.recorder.frames()
    }

    pub fn edits(&self) -> &[(f64, Edit)] {
        &self.edits
    }

    /// Advances one step; returns the bytes of a frame if one was recorded.
    pub fn step(&mut self) -> Option<Vec<u8>> {
        if self.sim.ended().is_some() {
            return None;
        }
        self.sim.step();
        let r = self.recorder.observe(&self.sim)?;
        self.unshown = false;
        Some(self.recorder.bytes()[r].to_vec())
    }

    /// Applies a change now; [`Session::flush`] (or the next recorded step)
    /// records a frame showing it. Recording a frame costs as much as the
    /// world is large, so a burst of changes is shown in one frame rather
    /// than one frame each. The change itself is checked by
    /// `Simulation::inject` (see `forage_core::edit::check`); the session
    /// adds its own limits: how many changes it keeps and what the saved file
    /// may cost. `Ok(Some(warning))`: applied (and kept), but something a new
    /// obstacle covers found no free place nearby.
    pub fn apply(&mut self, edit: Edit) -> Result<Option<String>, String> {
        if self.edits.len() >= MAX_EDITS {
            return Err(format!(
                "this session already holds {MAX_EDITS} changes, the most it keeps; save it and run the saved scenario, or restart"
            ));
        }
        let mut cost = self.cost;
        match edit {
            Edit::AddPuck { .. } => cost.pucks += 1.0,
            Edit::AddObstacle(_) => cost.obstacles += 1.0,
            Edit::FailRobot(_) => {}
        }
        let sc = self.sim.scenario();
        if let Some((_, why)) = cost
            .check(&Limits::current(), sc.tiles.count() > 1)
            .into_iter()
            .next()
        {
            return Err(format!("refused: the saved session would not load: {why}"));
        }
        let warning = self.sim.apply_edit(&edit).map_err(|e| e.to_string())?;
        self.cost = cost;
        self.edits.push((self.sim.time(), edit));
        self.unshown = true;
        Ok(warning)
    }

    /// Records a frame showing the changes applied since the last frame, if
    /// any, and returns its bytes.
    pub fn flush(&mut self) -> Option<Vec<u8>> {
        if !std::mem::take(&mut self.unshown) {
            return None;
        }
        let r = self.recorder.force_frame(&self.sim);
        Some(self.recorder.bytes()[r].to_vec())
    }

    /// The same scenario from the start with another seed; changes are dropped.
    pub fn restart(&mut self, seed: u64) -> Result<(), String> {
        check_seed(seed)?;
        let mut sc = self.base.clone();
        sc.seed = seed;
        let next = Session::new(sc, self.text.clone(), &self.origin, self.opts)?;
        *self = next;
        Ok(())
    }

    /// A scenario file that reproduces this session: the original text
    /// with its seed set and every change appended as an `[[events]]` entry.
    pub fn scenario_toml(&self) -> Result<String, String> {
        let mut doc: toml_edit::DocumentMut = self
            .text
            .parse()
            .map_err(|e| format!("{}: cannot edit the scenario: {e}", self.origin))?;
        let seed = self.sim.scenario().seed;
        check_seed(seed)?;
        doc["seed"] = toml_edit::value(seed as i64); // at most MAX_SEED: checked
        let sc = self.sim.scenario();
        let mut added = Vec::new();
        for (at, edit) in &self.edits {
            let action = match *edit {
                Edit::AddPuck { kind, x, y } => {
                    let (shape, size, radius) = puck_look(sc, kind);
                    format!(
                        "add_pucks = {{ kind = \"{}\", shape = \"{}\", size = {}, radius = {}, positions = [[{}, {}]] }}",
                        sc.kinds[kind].name,
                        shape.name(),
                        num(size),
                        num(radius),
                        num(x),
                        num(y)
                    )
                }
                Edit::AddObstacle(Obstacle::Circle { centre, radius }) => format!(
                    "add_obstacle = {{ circle = {{ centre = [{}, {}], radius = {} }} }}",
                    num(centre.x),
                    num(centre.y),
                    num(radius)
                ),
                Edit::AddObstacle(Obstacle::Rect { rect }) => format!(
                    "add_obstacle = {{ rect = {{ min = [{}, {}], max = [{}, {}] }} }}",
                    num(rect.min.x),
                    num(rect.min.y),
                    num(rect.max.x),
                    num(rect.max.y)
                ),
                Edit::FailRobot(r) => format!("fail_robot = {r}"),
            };
            let snippet: toml_edit::DocumentMut = format!("at = {}\n{action}\n", num(*at))
                .parse()
                .map_err(|e| format!("cannot write an event: {e}"))?;
            added.push(snippet.as_table().clone());
        }
        // The changes go first: an event at the same time as one of the
        // scenario's fires in file order, and a live change was made before
        // the scenario's events due at that time fired.
        if !added.is_empty() {
            match doc.get_mut("events") {
                None => {
                    let mut a = toml_edit::ArrayOfTables::new();
                    for t in added {
                        a.push(t);
                    }
                    doc["events"] = toml_edit::Item::ArrayOfTables(a);
                }
                Some(toml_edit::Item::ArrayOfTables(a)) => {
                    let old: Vec<toml_edit::Table> = a.iter().cloned().collect();
                    a.clear();
                    for mut t in added.into_iter().chain(old) {
                        t.set_position(None);
                        a.push(t);
                    }
                }
                Some(item) => match item.as_array_mut() {
                    Some(a) => {
                        for (i, t) in added.into_iter().enumerate() {
                            a.insert_formatted(i, toml_edit::Value::InlineTable(t.into_inline_table()));
                        }
                    }
                    None => return Err(format!("{}: `events` is not a list", self.origin)),
                },
            }
        }
        let mut out = format!(
            "# Saved by `forage serve` from {}: the live session's changes are the\n# [[events]] at the end, at the simulated times they were made.\n",
            self.origin
        );
        out += &doc.to_string();
        Ok(out)
    }
}

/// A number as TOML: always with a decimal point, shortest round-trip digits.
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}
