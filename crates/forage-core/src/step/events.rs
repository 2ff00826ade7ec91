//! Phase 1: the scenario's events that are due fire, in schedule order.

use crate::events;
use crate::sim::Simulation;

impl Simulation {
    pub(super) fn fire_events(&mut self) {
        while let Some(e) = self.schedule.get(self.next_event) {
            if e.at > self.time + 1e-9 {
                break;
            }
            if let events::Action::SetKindFractions { fractions, .. } = &e.action {
                self.kind_fractions = Some(fractions.clone());
            }
            let (log, step, time) = (&mut self.log, self.step, self.time);
            if let Some(w) = events::apply(
                &e.action,
                &self.scenario,
                &mut self.world,
                self.time,
                &mut self.event_rng,
                &mut |e| log.push(step, time, e),
            ) {
                self.warnings.push(format!("t = {:.1} s: {w}", self.time));
            }
            self.next_event += 1;
            self.scratch.pucks_dirty = true;
            self.scratch.robots_dirty = true;
        }
    }
}
