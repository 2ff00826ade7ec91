//! A running mission: the state that defines it and the calls that read,
//! change and advance it. The step itself is the pipeline in [`crate::step`];
//! its caches and buffers are [`scratch::StepScratch`]; the report is
//! [`crate::metrics::report`].

pub(crate) mod scratch;

use crate::allocation::{self, Allocator, Candidate, Memory};
use crate::edit::EditError;
use crate::events::{self, Scheduled};
use crate::geom::Vec2;
use crate::grid::Grid;
use crate::id::{IdVec, RobotId};
use crate::log::EventLog;
use crate::metrics::{EndReason, Report};
use crate::rng::{self, SimRng};
use crate::scenario::{EventAction, Scenario};
use crate::sensing::View;
use crate::series::{Recorder, Series};
use crate::step::workers::Workers;
use crate::world::{BuildError, PuckState, World};
use scratch::StepScratch;

/// More threads than any machine this runs on has cores.
pub const MAX_THREADS: usize = 1024;

pub use crate::step::{time_lost, PARALLEL_MIN_ROBOTS};

/// A running mission. It holds the mission's state -- the scenario, the
/// world, the allocator and its memories, the clock, the event schedule
/// and the log of what happened -- and the step pipeline's scratch, which
/// can always be rebuilt from the world.
pub struct Simulation {
    pub(crate) scenario: Scenario,
    pub(crate) world: World,
    pub(crate) allocator: Box<dyn Allocator>,
    /// Each robot's allocation memory, by id.
    pub(crate) memories: IdVec<RobotId, Memory>,

    // The clock.
    pub(crate) step: u64,
    pub(crate) time: f64,
    pub(crate) ended: Option<EndReason>,

    // The schedule: scenario events in time order, and the random streams
    // of what events and respawns draw.
    pub(crate) schedule: Vec<Scheduled>,
    pub(crate) next_event: usize,
    pub(crate) event_rng: SimRng,
    /// The mix of kinds set by the last step change, if any.
    pub(crate) kind_fractions: Option<Vec<f64>>,
    pub(crate) respawn_rng: SimRng,
    /// Delivered pucks that came back as new ones (continuous missions).
    pub(crate) respawned: usize,

    // The log.
    /// What happened, step by step (see [`crate::log`]).
    pub(crate) log: EventLog,
    pub(crate) warnings: Vec<String>,
    /// The time series, when `output.every` asks for one.
    pub(crate) series: Option<Recorder>,

    // How to run the step.
    /// Threads for the parallel phases (1 = this thread only).
    pub(crate) threads: usize,
    /// Move every robot in the sequential contact pass (the reference
    /// algorithm the parallel pass must reproduce; for tests).
    pub(crate) reference_contacts: bool,
    pub(crate) scratch: StepScratch,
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
        let world = World::new(&scenario)?;
        let mut event_rng = rng::stream(scenario.seed, rng::STREAM_EVENTS);
        let schedule = events::schedule(&scenario, &world, &mut event_rng)?;
        let series = scenario.output.every.map(|every| {
            let mut rec = Recorder::new(every, &world);
            rec.sample(0.0, &world, &[], None);
            rec
        });
        Ok(Simulation {
            allocator,
            memories: IdVec::new(),
            step: 0,
            time: 0.0,
            ended: None,
            schedule,
            next_event: 0,
            event_rng,
            kind_fractions: None,
            respawn_rng: rng::stream(scenario.seed, rng::STREAM_RESPAWN),
            respawned: 0,
            log: EventLog::new(),
            warnings: Vec::new(),
            series,
            threads: 1,
            reference_contacts: false,
            scratch: StepScratch::new(&scenario, &world),
            world,
            scenario,
        })
    }

    /// Run the per-robot pass on `threads` threads (1 = this thread only). Results
    /// are identical for any count; teams under [`PARALLEL_MIN_ROBOTS`]
    /// always run on one thread.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), String> {
        if threads == 0 || threads > MAX_THREADS {
            return Err(format!("threads must be 1 to {MAX_THREADS}, not {threads}"));
        }
        self.threads = threads;
        Ok(())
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
        self.reference_contacts = on;
    }

    pub fn world(&self) -> &World {
        &self.world
    }
    /// Each robot's allocation memory, by robot id (empty before the first
    /// step): what its strategy remembers, e.g. the kind a `lerman` robot
    /// forages and shows. Read by experiments that follow it over time.
    pub fn memories(&self) -> &[crate::allocation::Memory] {
        self.memories.as_slice()
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// Simulated seconds elapsed.
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn steps(&self) -> u64 {
        self.step
    }
    pub fn ended(&self) -> Option<EndReason> {
        self.ended
    }
    /// Events that could not be carried out as written.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// What each robot perceives now, by robot id: the pucks it senses and
    /// may take (sensor range, field of view, occlusion, the claims it can
    /// hear of, its speciality and switch rule), in puck-id order -- the
    /// candidates the next step hands its allocator. Nothing for a failed
    /// robot. Read-only, for observers (the Python module's environment);
    /// builds its own puck grid: O(pucks + the pucks in the robots' view).
    pub fn perceived(&self) -> IdVec<RobotId, Vec<Candidate>> {
        let (w, sc) = (&self.world, &self.scenario);
        let on_ground = || w.pucks.iter().filter(|p| p.state.on_ground());
        let cell = (sc.robots.body.sensor_range / 2.0)
            .max(1.0)
            .max((w.arena.width() * w.arena.height() / w.pucks.len().max(1) as f64).sqrt());
        let mut puck_grid = Grid::new(w.arena.width(), w.arena.height(), cell);
        puck_grid.rebuild(on_ground().map(|p| (p.id, p.pos)));
        let positions: IdVec<RobotId, Vec2> = w.robots.iter().map(|r| r.pos).collect();
        let mut free_by_kind = vec![0; w.kinds.len()];
        let mut claimed = Vec::new();
        for p in &w.pucks {
            match p.state {
                PuckState::Free => free_by_kind[p.kind.index()] += 1,
                PuckState::Claimed(r) => claimed.push((p.kind, r)),
                _ => {}
            }
        }
        let view = View {
            now: self.time,
            kinds: &w.kinds,
            homes: &w.homes,
            home_grid: &self.scratch.home_grid,
            max_home_radius: self.scratch.max_home_radius,
            rect_homes: self.scratch.rect_homes,
            obstacles: w.obstacles.as_slice(),
            pucks: &w.pucks,
            puck_grid: &puck_grid,
            positions: &positions,
            body: &sc.robots.body,
            physics: &sc.physics,
            claims: sc.allocation.claims,
            switch: sc.robots.switch,
            free_by_kind: &free_by_kind,
            claimed: &claimed,
        };
        w.robots
            .iter()
            .map(|r| {
                let mut out = Vec::new();
                if r.alive {
                    view.candidates(r, &mut out);
                }
                out
            })
            .collect()
    }

    /// Delivered pucks that came back as new ones (continuous missions).
    pub fn respawned(&self) -> usize {
        self.respawned
    }

    /// Applies an event now, outside the scenario's schedule: live mode drops
    /// pucks, obstacles and robots into a running mission, or fails a robot.
    /// A mission that had ended with everything delivered (or stalled)
    /// resumes. Bad requests are refused by [`crate::edit::check`] -- the one
    /// check of a live change -- and change nothing; never clamped.
    /// `Ok(Some(warning))`: applied, but a robot or puck a new obstacle
    /// covers found no free place nearby.
    pub fn inject(&mut self, action: EventAction) -> Result<Option<String>, EditError> {
        crate::edit::check(self, &action)?;
        let scheduled = match action {
            EventAction::AddPucks(group) => events::Action::AddPucks { group, spawn: None },
            EventAction::AddObstacle(o) => events::Action::AddObstacle(o),
            EventAction::AddRobots { count, near } => events::Action::AddRobots { count, near },
            EventAction::FailRobot { robot } => events::Action::FailRobot { robot },
            EventAction::SetKindFractions { fractions, redraw } => {
                events::Action::SetKindFractions { fractions, redraw }
            }
        };
        if let events::Action::SetKindFractions { fractions, .. } = &scheduled {
            self.kind_fractions = Some(fractions.clone());
        }
        // A change between steps belongs to the step that runs next.
        let (log, step, time) = (&mut self.log, self.step, self.time);
        let warning = events::apply(
            &scheduled,
            &self.scenario,
            &mut self.world,
            self.time,
            &mut self.event_rng,
            &mut |e| log.push(step, time, e),
        );
        self.scratch.touched();
        match warning {
            // The obstacle stands; what it covers stayed where it was.
            Some(w) if !matches!(scheduled, events::Action::AddObstacle(_)) => {
                return Err(EditError::NotCarriedOut(w))
            }
            _ => {}
        }
        if matches!(self.ended, Some(EndReason::AllDelivered | EndReason::Stalled)) {
            self.ended = None;
        }
        Ok(warning)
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
        if self.threads > 1 && self.world.robots.len() >= PARALLEL_MIN_ROBOTS && self.allocator.parallel() {
            Workers::with(self.threads, |workers| self.steps_here(max_steps, Some(workers)))
        } else {
            self.steps_here(max_steps, None)
        }
    }

    /// Advances the mission by one step of `dt`. Does nothing once it has ended.
    pub fn step(&mut self) {
        self.advance(1);
    }

    /// The report as of now (final once the mission has ended).
    pub fn report(&self) -> Report {
        crate::metrics::report(self)
    }

    /// What happened in the mission, step by step: the last step's events
    /// (and live changes made since), every delivery, and every event if
    /// [`Simulation::keep_log`] asked for them (see [`crate::log`]).
    pub fn log(&self) -> &EventLog {
        &self.log
    }

    /// Keep every event from now on (`true`), not only the last step's:
    /// for a reader that does not look after every step. The log then
    /// grows with the mission.
    pub fn keep_log(&mut self, on: bool) {
        self.log.keep_all(on);
    }

    /// The time series recorded so far, when `output.every` asks for one.
    pub fn series(&self) -> Option<&Series> {
        self.series.as_ref().map(|r| r.series())
    }
}

#[cfg(test)]
mod tests;
