//! Phase 7: whether the mission has ended, and the time series sample.

use crate::metrics::EndReason;
use crate::scenario::Switch;
use crate::sim::Simulation;
use crate::world::PuckState;

impl Simulation {
    pub(super) fn end_reason(&self) -> Option<EndReason> {
        let w = &self.world;
        let pending = self.next_event < self.schedule.len();
        let all_delivered = self.scratch.delivered == w.pucks.len();
        let (working, all_stopped) = (
            self.scratch.working > 0,
            self.scratch.stopped == self.scratch.working,
        );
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
                    Some(s) => {
                        free[s.index()] > 0
                            || (self.scenario.robots.switch == Switch::WhenExhausted && any_free)
                    }
                });
            if !anyone_can {
                return Some(EndReason::Stalled);
            }
        }
        if self.time >= self.scenario.max_time - 1e-9 {
            return Some(EndReason::MaxTime);
        }
        None
    }
    /// Samples the time series when one is due, and at the mission's end.
    pub(super) fn record(&mut self) {
        let Some(rec) = &mut self.series else { return };
        if rec.due(self.time) || (self.ended.is_some() && rec.last_t() != Some(self.time)) {
            let free = (!self.scratch.pucks_dirty).then_some(&self.scratch.free_by_kind[..]);
            rec.sample(self.time, &self.world, self.log.deliveries(), free);
        }
    }
}
