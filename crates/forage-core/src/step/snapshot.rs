//! Phase 2: positions, grids and the task-pool summary as of the start of
//! the step, read (never written) by the per-robot pass.

use super::PUCK_GRID_REFRESH;
use crate::allocation::{self, Memory};
use crate::fsa::Behaviour;
use crate::respawn;
use crate::scenario::Claims;
use crate::sim::Simulation;
use crate::world::{PuckState, World};

impl Simulation {
    /// Positions, grids and the task-pool summary as of the start of the step.
    pub(super) fn snapshot(&mut self) {
        let w = &self.world;
        if self.scratch.robots_dirty || self.scratch.positions.len() != w.robots.len() {
            self.scratch.positions.clear();
            self.scratch.positions.extend(w.robots.iter().map(|r| r.pos));
            self.scratch.parked.clear();
            self.scratch.parked.extend(
                w.robots
                    .iter()
                    .map(|r| !r.alive || w.fsa.behaviours[r.state] == Behaviour::Stop),
            );
            self.scratch.robots_dirty = false;
        }
        self.scratch
            .robot_grid
            .rebuild(self.scratch.positions.iter().copied().enumerate());
        // Pucks on the ground move only through events; grasped and delivered
        // ones are filtered out at query time, so the grid is rebuilt only
        // after events and now and then to drop stale entries.
        if self.scratch.pucks_dirty
            || self.scratch.puck_grid_stale
            || self.step.is_multiple_of(PUCK_GRID_REFRESH)
        {
            self.scratch.puck_grid.rebuild(
                w.pucks
                    .iter()
                    .filter(|p| p.state.on_ground())
                    .map(|p| (p.id, p.pos)),
            );
            self.scratch.puck_grid_len = w.pucks.len();
            self.scratch.puck_grid_stale = false;
        }
        if self.scratch.pucks_dirty {
            self.scratch.free_by_kind.iter_mut().for_each(|c| *c = 0);
            for p in w.pucks.iter().filter(|p| p.state == PuckState::Free) {
                self.scratch.free_by_kind[p.kind] += 1;
            }
            self.scratch.in_play = respawn::in_play(&w.pucks, w.kinds.len());
            self.scratch.max_puck_radius = w.pucks.iter().map(|p| p.radius).fold(0.0, f64::max);
            // Events may have moved pucks (pushed out of a new obstacle).
            let World { robots, pucks, .. } = &mut self.world;
            for r in robots.iter_mut() {
                if let Some(t) = r.target {
                    r.target_disc = (pucks[t].pos, pucks[t].radius);
                }
            }
            self.scratch.pucks_dirty = false;
        }
        let w = &self.world;
        self.memories.resize_with(w.robots.len(), Memory::default);
        if self.allocator.shows_kind() {
            self.scratch.shown.clear();
            self.scratch.shown_by_kind.iter_mut().for_each(|c| *c = 0);
            for (r, m) in w.robots.iter().zip(&self.memories) {
                match m
                    .kind
                    .filter(|_| r.alive && w.fsa.behaviours[r.state] != Behaviour::Stop)
                {
                    Some(k) => {
                        self.scratch.shown.push(k as u32);
                        self.scratch.shown_by_kind[k] += 1;
                    }
                    None => self.scratch.shown.push(allocation::SHOWS_NOTHING),
                }
            }
        }
        self.scratch.claimed.clear();
        if let Claims::Range(_) = self.scenario.allocation.claims {
            self.scratch
                .claimed
                .extend(w.pucks.iter().filter_map(|p| match p.state {
                    PuckState::Claimed(x) => Some((p.kind, x)),
                    _ => None,
                }));
        }
    }
}
