//! A live session: a running simulation, its recording, and the changes a
//! user made while it ran, kept as timed events so that the session can be
//! saved as a scenario file that reproduces it.

use crate::replay::{RecordOptions, Recorder};
use forage_core::scenario::Scenario;
use forage_core::Simulation;
use forage_scenario::limits::{Cost, Limits};

/// The largest seed a session can be saved with, and the check: the saved
/// file's seed is a TOML integer.
pub use forage_scenario::save::{check_seed, MAX_SEED};

/// The most changes one session keeps. Each one stays in memory (and in the
/// saved scenario) for the rest of the session; a restart clears them.
pub const MAX_EDITS: usize = 100_000;

pub use forage_core::mission::change::{puck_look, rect_obstacle};
use forage_core::scenario::Change;

pub struct Session {
    origin: String,
    text: String,
    base: Scenario,
    sim: Simulation,
    recorder: Recorder,
    opts: RecordOptions,
    /// (time, change), in the order they were made.
    edits: Vec<(f64, Change)>,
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

    pub fn edits(&self) -> &[(f64, Change)] {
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
    /// `Simulation::inject` (see `forage_core::mission::change::check`); the session
    /// adds its own limits: how many changes it keeps and what the saved file
    /// may cost. `Ok(Some(warning))`: applied (and kept), but something a new
    /// obstacle covers found no free place nearby.
    pub fn apply(&mut self, change: Change) -> Result<Option<String>, String> {
        if self.edits.len() >= MAX_EDITS {
            return Err(format!(
                "this session already holds {MAX_EDITS} changes, the most it keeps; save it and run the saved scenario, or restart"
            ));
        }
        let mut cost = self.cost;
        match &change {
            Change::AddPucks(g) => cost.pucks += g.count() as f64,
            Change::AddRobots { count, .. } => cost.robots += *count as f64,
            Change::AddObstacle(_) => cost.obstacles += 1.0,
            Change::FailRobot { .. } | Change::SetKindFractions { .. } => {}
        }
        let sc = self.sim.scenario();
        if let Some((_, why)) = cost
            .check(&Limits::current(), sc.tiles.count() > 1)
            .into_iter()
            .next()
        {
            return Err(format!("refused: the saved session would not load: {why}"));
        }
        let warning = self.sim.inject(change.clone()).map_err(|e| e.to_string())?;
        self.cost = cost;
        self.edits.push((self.sim.time(), change));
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
    /// with its seed set and every change appended as an `[[events]]` entry
    /// (see `forage_scenario::save`).
    pub fn scenario_toml(&self) -> Result<String, String> {
        forage_scenario::save::session_toml(&self.text, &self.origin, self.sim.scenario(), &self.edits)
    }
}
