//! A mission as plain state: the scenario, the world, the robots'
//! allocation memories, the clock, the schedule of timed events with the
//! random streams events and respawns draw, the event log and the time
//! series. Nothing here steps time: the step pipeline
//! ([`crate::step::Pipeline`]) advances a `Mission`, and
//! [`crate::Simulation`] holds the two with the allocator.

pub mod change;
pub mod clock;
pub mod log;
pub mod respawn;
pub mod schedule;
pub mod series;

use crate::allocation::Memory;
use crate::id::{IdVec, RobotId};
use crate::scenario::{Change, Scenario};
use crate::world::{BuildError, World};
use change::check::ChangeError;
use clock::{Clock, EndReason};
use log::EventLog;
use schedule::Schedule;
use series::Recorder;

/// Everything that defines a running mission (see the module doc).
#[derive(Clone, Debug)]
pub struct Mission {
    pub scenario: Scenario,
    pub world: World,
    /// Each robot's allocation memory, by id (filled on the first step).
    pub memories: IdVec<RobotId, Memory>,
    pub clock: Clock,
    pub schedule: Schedule,
    /// What happened, step by step (see [`log`]).
    pub log: EventLog,
    /// Events that could not be carried out as written.
    pub warnings: Vec<String>,
    /// The time series, when `output.every` asks for one.
    pub series: Option<Recorder>,
}

impl Mission {
    /// The mission `scenario` describes, at time 0: the world built, the
    /// events scheduled (random placements drawn), the first sample of
    /// the time series taken.
    pub fn new(scenario: Scenario) -> Result<Mission, BuildError> {
        let world = World::new(&scenario)?;
        let schedule = Schedule::new(&scenario, &world)?;
        let series = scenario.output.every.map(|every| {
            let mut rec = Recorder::new(every, &world);
            rec.sample(0.0, &world, &IdVec::new(), &[], None);
            rec
        });
        Ok(Mission {
            memories: IdVec::new(),
            clock: Clock::default(),
            schedule,
            log: EventLog::new(),
            warnings: Vec::new(),
            series,
            world,
            scenario,
        })
    }

    /// Whether the mission takes `change` now (see [`change::check`]).
    pub fn check(&self, change: &Change) -> Result<(), ChangeError> {
        change::check::check(&self.clock, &self.scenario, &self.world, change)
    }

    /// Carries out a live change that [`Mission::check`] accepted, now,
    /// as part of the step that runs next. A mission that had ended with
    /// everything delivered (or stalled) resumes. `Ok(Some(warning))`: a
    /// new obstacle stands, but something it covers found no free place.
    pub(crate) fn apply_live(&mut self, change: Change) -> Result<Option<String>, ChangeError> {
        if let Change::SetKindFractions { fractions, .. } = &change {
            self.schedule.kind_fractions = Some(fractions.clone());
        }
        // A change between steps belongs to the step that runs next.
        let (log, clock) = (&mut self.log, self.clock);
        let warning = change::apply(
            &change,
            &self.scenario,
            &mut self.world,
            clock.time,
            &mut self.schedule.rng,
            &mut |e| log.push(clock.step, clock.time, e),
        );
        match warning {
            // The obstacle stands; what it covers stayed where it was.
            Some(w) if !matches!(change, Change::AddObstacle(_)) => {
                return Err(ChangeError::NotCarriedOut(w))
            }
            _ => {}
        }
        if matches!(
            self.clock.ended,
            Some(EndReason::AllDelivered | EndReason::Stalled)
        ) {
            self.clock.ended = None;
        }
        Ok(warning)
    }
}
