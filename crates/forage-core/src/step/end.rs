//! Phase 7: whether the mission has ended, and the time series sample.

use super::scratch::{PassOut, Pool, PuckCache};
use crate::allocation::Memory;
use crate::id::{IdVec, RobotId};
use crate::mission::clock::{Clock, EndReason};
use crate::mission::log::EventLog;
use crate::mission::schedule::Schedule;
use crate::mission::series::Recorder;
use crate::scenario::{Scenario, Switch};
use crate::world::{PuckState, World};

/// Why the mission ends after this step, if it does: everything
/// delivered and every working robot stopped, no working robot left,
/// every robot stopped with nothing any of them may take, or time up.
pub(super) fn end_reason(
    clock: &Clock,
    sc: &Scenario,
    w: &World,
    schedule: &Schedule,
    pool: &Pool,
    pass: &PassOut,
) -> Option<EndReason> {
    let pending = schedule.pending();
    let all_delivered = pool.delivered == w.pucks.len();
    let (working, all_stopped) = (pass.working > 0, pass.stopped == pass.working);
    if !pending && all_delivered && all_stopped {
        return Some(EndReason::AllDelivered);
    }
    if !pending && !working {
        return Some(EndReason::NoRobotLeft);
    }
    if !pending && all_stopped && !all_delivered {
        // Stalled only if no stopped robot would take a free puck (rare: counted afresh).
        let mut free = vec![0usize; w.kinds.len()];
        for p in w.pucks.iter().filter(|p| p.state == PuckState::Free) {
            free[p.kind.index()] += 1;
        }
        let any_free = free.iter().any(|&n| n > 0);
        // A robot stopped in a state with no way out (the local stop
        // rule: stopped for good) will take nothing again.
        let anyone_can = w
            .robots
            .iter()
            .filter(|r| r.alive && !w.fsa.out[r.state].is_empty())
            .any(|r| match r.speciality {
                None => any_free,
                Some(s) => free[s.index()] > 0 || (sc.robots.switch == Switch::WhenExhausted && any_free),
            });
        if !anyone_can {
            return Some(EndReason::Stalled);
        }
    }
    if clock.time >= sc.max_time - 1e-9 {
        return Some(EndReason::MaxTime);
    }
    None
}

/// Samples the time series when one is due, and at the mission's end.
pub(super) fn record(
    clock: &Clock,
    w: &World,
    memories: &IdVec<RobotId, Memory>,
    log: &EventLog,
    pool: &Pool,
    pucks: &PuckCache,
    series: Option<&mut Recorder>,
) {
    let Some(rec) = series else { return };
    if rec.due(clock.time) || (clock.ended.is_some() && rec.last_t() != Some(clock.time)) {
        let free = (!pucks.dirty).then_some(&pool.free_by_kind[..]);
        rec.sample(clock.time, w, memories, log.deliveries(), free);
    }
}
