//! Phase 4: a joint strategy (auctions, the optimal assignment) decides
//! for every robot that bid in the pass.

use crate::allocation::{self, Teammates};
use crate::sim::Simulation;
use crate::world::World;

impl Simulation {
    /// A joint strategy decides for every robot that bid this step (bids
    /// gathered in robot-id order): the winners get their pucks as targets
    /// and claim them in `apply`; they chase them from the next step.
    pub(super) fn assign_jointly(&mut self) {
        let Some(joint) = self.allocator.joint() else {
            return;
        };
        self.scratch.bids.clear();
        self.scratch
            .bids
            .extend(self.scratch.blocks.iter().flat_map(|b| &b.bids).copied());
        if self.scratch.bids.is_empty() {
            return;
        }
        self.scratch.awards.awards.clear();
        self.scratch.awards.messages.clear();
        let team = Teammates {
            grid: &self.scratch.robot_grid,
            positions: &self.scratch.positions,
            shown: &self.scratch.shown,
            shown_by_kind: &self.scratch.shown_by_kind,
            sensor_range: self.scenario.robots.body.sensor_range,
            comm_range: allocation::comm_range(self.scenario.allocation.claims),
        };
        joint.assign(&self.scratch.bids, &team, &mut self.scratch.awards);
        let World { robots, pucks, .. } = &mut self.world;
        for &(i, p) in &self.scratch.awards.awards {
            robots[i].target = Some(p);
            robots[i].target_disc = (pucks[p].pos, pucks[p].radius);
            self.scratch.intents[i].claim = Some(p);
        }
        for &(i, n) in &self.scratch.awards.messages {
            robots[i].metrics.messages += n;
        }
    }
}
