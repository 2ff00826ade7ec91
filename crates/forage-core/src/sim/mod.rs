//! A running mission behind one handle: the [`Mission`] (its state), the
//! [`Pipeline`] that steps it (caches, buffers and threads) and the
//! allocator that decides for its robots. The CLI, the Python module and
//! the viewer use this facade; the state and the step are in
//! [`crate::mission`] and [`crate::step`].

use crate::allocation::{self, Allocator, Candidate, Memory};
use crate::id::{IdVec, RobotId};
use crate::metrics::Report;
use crate::mission::change::check::ChangeError;
use crate::mission::clock::EndReason;
use crate::mission::log::EventLog;
use crate::mission::series::Series;
use crate::mission::Mission;
use crate::scenario::{Change, Scenario};
use crate::step::Pipeline;
use crate::world::{BuildError, World};

pub use crate::step::{time_lost, MAX_THREADS, PARALLEL_MIN_ROBOTS};

/// A running mission: its state, the pipeline that steps it and the
/// allocator (see the module doc).
pub struct Simulation {
    mission: Mission,
    pipeline: Pipeline,
    allocator: Box<dyn Allocator>,
}

impl Simulation {
    /// Builds the mission with the allocator its `allocation.strategy`
    /// selects. A strategy the embedding program must supply (`python`) is
    /// refused here: use [`Simulation::with_allocator`].
    pub fn new(scenario: Scenario) -> Result<Simulation, BuildError> {
        let Some(allocator) = allocation::allocator(&scenario.allocation) else {
            return Err(BuildError::NoAllocator(format!(
                "`{}` needs an allocator supplied by the program running the scenario (the Python module: forage.Simulation(scenario, allocator=...)); the forage command has none. Use a built-in strategy: {}",
                scenario.allocation.strategy.name(),
                crate::scenario::Strategy::ALL
                    .iter()
                    .map(|s| s.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        Simulation::with_allocator(scenario, allocator)
    }

    /// Builds the mission with `allocator` instead of the one its
    /// `allocation.strategy` selects: the way a program embedding forage
    /// supplies its own (docs/allocation.md, "Adding a strategy").
    pub fn with_allocator(
        scenario: Scenario,
        allocator: Box<dyn Allocator>,
    ) -> Result<Simulation, BuildError> {
        let mission = Mission::new(scenario)?;
        Ok(Simulation {
            pipeline: Pipeline::new(&mission),
            mission,
            allocator,
        })
    }

    /// Run the per-robot pass on `threads` threads (1 = this thread only). Results
    /// are identical for any count; teams under [`PARALLEL_MIN_ROBOTS`]
    /// always run on one thread.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), String> {
        self.pipeline.set_threads(threads)
    }

    /// Replaces the allocator the scenario's `allocation.strategy` chose,
    /// e.g. with one of your own (docs/allocation.md, "Adding a
    /// strategy"). Call it before the first step.
    pub fn set_allocator(&mut self, allocator: Box<dyn Allocator>) {
        self.allocator = allocator;
    }

    /// Moves every robot one at a time in id order (the reference the
    /// parallel contact pass is tested against); slower, same results.
    #[doc(hidden)]
    pub fn set_reference_contacts(&mut self, on: bool) {
        self.pipeline.set_reference_contacts(on);
    }

    /// The mission's state: scenario, world, memories, clock, schedule,
    /// log, series.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn world(&self) -> &World {
        &self.mission.world
    }
    /// Each robot's allocation memory, by robot id (empty before the first
    /// step): what its strategy remembers, e.g. the kind a `lerman` robot
    /// forages and shows. Read by experiments that follow it over time.
    pub fn memories(&self) -> &[Memory] {
        self.mission.memories.as_slice()
    }

    pub fn scenario(&self) -> &Scenario {
        &self.mission.scenario
    }
    /// Simulated seconds elapsed.
    pub fn time(&self) -> f64 {
        self.mission.clock.time
    }
    pub fn steps(&self) -> u64 {
        self.mission.clock.step
    }
    pub fn ended(&self) -> Option<EndReason> {
        self.mission.clock.ended
    }
    /// Events that could not be carried out as written.
    pub fn warnings(&self) -> &[String] {
        &self.mission.warnings
    }
    /// What each robot perceives now, by robot id: the pucks it senses and
    /// may take (sensor range, field of view, occlusion, the claims it can
    /// hear of, its speciality and switch rule), in puck-id order -- the
    /// candidates the next step hands its allocator. Nothing for a failed
    /// robot. Read-only, for observers (the Python module's environment);
    /// builds its own puck grid: O(pucks + the pucks in the robots' view).
    pub fn perceived(&self) -> IdVec<RobotId, Vec<Candidate>> {
        self.pipeline.perceived(&self.mission)
    }

    /// Delivered pucks that came back as new ones (continuous missions).
    pub fn respawned(&self) -> usize {
        self.mission.schedule.respawned
    }

    /// Makes a change now, outside the scenario's schedule: live mode drops
    /// pucks, obstacles and robots into a running mission, or fails a robot.
    /// A mission that had ended with everything delivered (or stalled)
    /// resumes. Bad requests are refused by [`Mission::check`] -- the one
    /// check of a live change, holding it to a scenario file's rules -- and
    /// change nothing; never clamped. `Ok(Some(warning))`: applied, but a
    /// robot or puck a new obstacle covers found no free place nearby.
    pub fn inject(&mut self, change: Change) -> Result<Option<String>, ChangeError> {
        self.mission.check(&change)?;
        let applied = self.mission.apply_live(change);
        self.pipeline.touched();
        applied
    }

    /// Runs until the mission ends and returns the report.
    pub fn run(&mut self) -> Report {
        self.advance(u64::MAX);
        self.report()
    }

    /// Steps until the mission ends or `max_steps` steps have run; returns
    /// how many ran. With threads, one team of worker threads serves every step
    /// of this call (see `step::workers`): advance many steps per call.
    pub fn advance(&mut self, max_steps: u64) -> u64 {
        self.pipeline
            .advance(&mut self.mission, self.allocator.as_ref(), max_steps)
    }

    /// Advances the mission by one step of `dt`. Does nothing once it has ended.
    pub fn step(&mut self) {
        self.advance(1);
    }

    /// The report as of now (final once the mission has ended).
    pub fn report(&self) -> Report {
        crate::metrics::report(&self.mission)
    }

    /// What happened in the mission, step by step: the last step's events
    /// (and live changes made since), every delivery, and every event if
    /// [`Simulation::keep_log`] asked for them (see [`crate::mission::log`]).
    pub fn log(&self) -> &EventLog {
        &self.mission.log
    }

    /// Keep every event from now on (`true`), not only the last step's:
    /// for a reader that does not look after every step. The log then
    /// grows with the mission.
    pub fn keep_log(&mut self, on: bool) {
        self.mission.log.keep_all(on);
    }

    /// The time series recorded so far, when `output.every` asks for one.
    pub fn series(&self) -> Option<&Series> {
        self.mission.series.as_ref().map(|r| r.series())
    }
}
