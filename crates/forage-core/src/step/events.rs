//! Phase 1: the scenario's events that are due fire, in schedule order.

use super::scratch::{PuckCache, RobotSnapshot};
use crate::events;
use crate::log::EventLog;
use crate::mission::clock::Clock;
use crate::mission::schedule::Schedule;
use crate::scenario::Scenario;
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
        if let events::Action::SetKindFractions { fractions, .. } = &e.action {
            schedule.kind_fractions = Some(fractions.clone());
        }
        if let Some(w) = events::apply(&e.action, sc, world, clock.time, &mut schedule.rng, &mut |e| {
            log.push(clock.step, clock.time, e)
        }) {
            warnings.push(format!("t = {:.1} s: {w}", clock.time));
        }
        schedule.next += 1;
        robots.dirty = true;
        pucks.dirty = true;
    }
}
