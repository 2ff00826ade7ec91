//! The mission's timed events and the random streams that events and
//! respawns draw from.

use crate::events::{self, Scheduled};
use crate::rng::{self, SimRng};
use crate::scenario::Scenario;
use crate::world::{BuildError, World};

/// The scenario's events in firing order, with what they and respawns draw.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// Every timed event, in time order (file order on ties), random
    /// placements already resolved.
    pub events: Vec<Scheduled>,
    /// The next event to fire.
    pub next: usize,
    /// What events draw (robot placement, pushing things out of a new
    /// obstacle, redrawn kinds); live changes draw from it too.
    pub rng: SimRng,
    /// The mix of kinds set by the last step change, if any.
    pub kind_fractions: Option<Vec<f64>>,
    /// What respawns draw (continuous missions).
    pub respawn_rng: SimRng,
    /// Delivered pucks that came back as new ones.
    pub respawned: usize,
}

impl Schedule {
    /// The schedule of `scenario`, its random placements drawn against `world`.
    pub fn new(scenario: &Scenario, world: &World) -> Result<Schedule, BuildError> {
        let mut rng = rng::stream(scenario.seed, rng::STREAM_EVENTS);
        let events = events::schedule(scenario, world, &mut rng)?;
        Ok(Schedule {
            events,
            next: 0,
            rng,
            kind_fractions: None,
            respawn_rng: rng::stream(scenario.seed, rng::STREAM_RESPAWN),
            respawned: 0,
        })
    }

    /// Whether some event has yet to fire.
    pub fn pending(&self) -> bool {
        self.next < self.events.len()
    }
}
