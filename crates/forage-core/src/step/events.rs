//! Phase 1: the scenario's events that are due fire, in schedule order.

use super::scratch::{PuckCache, RobotSnapshot};
use crate::mission::change;
use crate::mission::clock::Clock;
use crate::mission::log::EventLog;
use crate::mission::schedule::Schedule;
use crate::scenario::{Change, Scenario};
use crate::world::World;

/// Fires every event due at `clock.time`; what could not be carried out
/// as written becomes a warning. The robots and pucks it touched are read
/// afresh by the snapshot.
pub(super) fn fire_due(
    clock: &Clock,
    sc: &Scenario,
    schedule: &mut Schedule,
    world: &mut World,
    log: &mut EventLog,
    warnings: &mut Vec<String>,
    robots: &mut RobotSnapshot,
    pucks: &mut PuckCache,
) {
    while let Some(e) = schedule.events.get(schedule.next) {
        if e.at > clock.time + 1e-9 {
            break;
        }
        if let Change::SetKindFractions { fractions, .. } = &e.change {
            schedule.kind_fractions = Some(fractions.clone());
        }
        if let Some(w) = change::apply(&e.change, sc, world, clock.time, &mut schedule.rng, &mut |e| {
            log.push(clock.step, clock.time, e)
        }) {
            warnings.push(format!("t = {:.1} s: {w}", clock.time));
        }
        schedule.next += 1;
        robots.dirty = true;
        pucks.dirty = true;
    }
}
