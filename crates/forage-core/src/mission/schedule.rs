//! The mission's timed events and the random streams that events and
//! respawns draw from.

use crate::id::IdVec;
use crate::rng::{self, SimRng};
use crate::scenario::{Change, Event, Placement, PuckGroup, Scenario};
use crate::world::{BuildError, World};

/// The scenario's events in firing order, with what they and respawns draw.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// Every timed event, in time order (file order on ties), random
    /// placements already drawn ([`Placement::Drawn`]).
    pub events: Vec<Event>,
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
        let events = schedule(scenario, world, &mut rng)?;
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

/// Sorts the events by time (stably, so same-time events keep file order)
/// and draws the positions of random pucks against a trial world, so a
/// scenario whose events cannot be placed fails up front.
fn schedule(sc: &Scenario, world: &World, rng: &mut SimRng) -> Result<Vec<Event>, BuildError> {
    let mut order: Vec<(usize, &Event)> = sc.events.iter().enumerate().collect();
    order.sort_by(|a, b| a.1.at.total_cmp(&b.1.at));
    // Puck placement needs the pucks, homes and obstacles, not the robots:
    // a copy without them, made only if some event adds pucks.
    let adds_pucks = sc.events.iter().any(|e| matches!(e.change, Change::AddPucks(_)));
    let mut trial = World {
        pucks: if adds_pucks {
            world.pucks.clone()
        } else {
            IdVec::new()
        },
        robots: IdVec::new(),
        homes: world.homes.clone(),
        obstacles: world.obstacles.clone(),
        bases: world.bases.clone(),
        spawns: Vec::new(),
        kinds: world.kinds.clone(),
        fsa: world.fsa.clone(),
        ..*world
    };
    let mut out = Vec::with_capacity(order.len());
    for (i, e) in order {
        let change = match &e.change {
            Change::AddPucks(g) => {
                let first = trial.pucks.next_id();
                trial
                    .add_pucks(g, e.at, rng)
                    .map_err(|detail| BuildError::NoRoom {
                        what: format!("events[{i}].add_pucks"),
                        detail,
                    })?;
                let at: Vec<_> = trial.pucks[first..].iter().map(|p| p.pos).collect();
                let placement = match g.placement {
                    Placement::Random { region, .. } => Placement::Drawn { at, from: region },
                    Placement::At(_) | Placement::Drawn { .. } => g.placement.clone(),
                };
                Change::AddPucks(PuckGroup {
                    placement,
                    ..g.clone()
                })
            }
            Change::AddObstacle(o) => {
                trial.obstacles.push(*o);
                Change::AddObstacle(*o)
            }
            other => other.clone(),
        };
        out.push(Event { at: e.at, change });
    }
    Ok(out)
}
