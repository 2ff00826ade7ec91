//! Phase 5: claims, grasps and deliveries, in robot-id order against the
//! live task pool; continuous missions respawn what was delivered.

use crate::log::{Delivered, Event};
use crate::respawn;
use crate::scenario::{Claims, Mission};
use crate::sim::Simulation;
use crate::world::{Puck, PuckState, World};

impl Simulation {
    /// Claims, grasps and deliveries, in robot-id order against the live pool.
    pub(super) fn apply(&mut self) {
        let claims = self.scenario.allocation.claims;
        let continuous = self.scenario.mission == Mission::Continuous;
        let World { robots, pucks, .. } = &mut self.world;
        let free = &mut self.scratch.free_by_kind;
        // What the per-robot pass found (as of the start of the step), in
        // block order, so in id order; what happens here takes effect at
        // the end of the step.
        let (log, step, at) = (&mut self.log, self.step, self.time + self.scenario.dt);
        for e in self.scratch.blocks.iter().flat_map(|b| &b.events) {
            log.push(step, self.time, *e);
        }
        // Only robots with something to apply, listed per block by `decide`
        // (blocks in order, so in id order).
        for robot in self.scratch.blocks.iter().flat_map(|b| &b.tasks).copied() {
            let intent = &self.scratch.intents[robot];
            let r = &mut robots[robot];
            if let Some(puck) = intent.release {
                if pucks[puck].state == PuckState::Claimed(robot) {
                    pucks[puck].state = PuckState::Free;
                    free[pucks[puck].kind.index()] += 1;
                    log.push(step, at, Event::Released { robot, puck });
                }
            }
            if let Some(puck) = intent.claim {
                r.metrics.claims += 1;
                let p = &mut pucks[puck];
                let event = match (p.state, claims) {
                    (PuckState::Free, Claims::Global | Claims::Range(_)) => {
                        p.state = PuckState::Claimed(robot);
                        free[p.kind.index()] -= 1;
                        Event::Claimed { robot, puck }
                    }
                    // Someone earlier in this step's order claimed it first.
                    (PuckState::Claimed(_), Claims::Global) => {
                        r.target = None;
                        Event::ClaimRefused { robot, puck }
                    }
                    // Or grasped it: lost, as perceive would find next step.
                    (PuckState::Carried(_) | PuckState::Delivered(_), Claims::Global) => {
                        r.target = None;
                        r.metrics.conflicts += 1;
                        Event::Conflict { robot, puck }
                    }
                    // Positions as of the start of the step, when it decided.
                    (PuckState::Claimed(x), Claims::Range(range))
                        if self.scratch.positions[x].dist(self.scratch.positions[robot]) <= range =>
                    {
                        r.target = None;
                        Event::ClaimRefused { robot, puck }
                    }
                    // No claims, or a claim it cannot hear about: chase it privately.
                    _ => Event::Chasing { robot, puck },
                };
                log.push(step, at, event);
            }
            if let Some(puck) = intent.grasp {
                let p = &mut pucks[puck];
                let takeable = match p.state {
                    PuckState::Free => true,
                    PuckState::Claimed(x) => x == robot || claims != Claims::Global,
                    _ => false,
                };
                r.target = None;
                if takeable {
                    if p.state == PuckState::Free {
                        free[p.kind.index()] -= 1;
                    }
                    p.state = PuckState::Carried(robot);
                    r.carrying = Some(puck);
                    log.push(step, at, Event::Grasped { robot, puck });
                } else {
                    // Another robot grasped it first this step.
                    r.metrics.conflicts += 1;
                    log.push(step, at, Event::Conflict { robot, puck });
                }
            }
            if let (Some(home), Some(puck)) = (intent.deliver, r.carrying) {
                // Carried pucks' positions are not tracked step by step: it
                // lies where the gripper put it down.
                let p = &mut pucks[puck];
                p.pos = r.gripper_point(p.radius);
                p.state = PuckState::Delivered(home);
                r.carrying = None;
                r.metrics.delivered += 1;
                self.scratch.delivered += 1;
                if continuous {
                    self.scratch.to_respawn.push(puck);
                }
                log.deliver(Delivered {
                    step,
                    time: at,
                    robot,
                    puck,
                    kind: p.kind,
                    home,
                });
            }
        }
        if !self.scratch.to_respawn.is_empty() {
            self.respawn_delivered();
        }
    }

    /// Continuous missions: each puck delivered this step comes back as a
    /// new puck, in delivery (robot-id) order, at a clear random spot of
    /// its group's region, from the respawn stream (see `respawn`).
    pub(super) fn respawn_delivered(&mut self) {
        let at = self.time + self.scenario.dt;
        for i in 0..self.scratch.to_respawn.len() {
            let old = self.scratch.to_respawn[i];
            let (kind, spawn) = (self.world.pucks[old].kind, self.world.pucks[old].spawn);
            self.scratch.in_play[kind.index()] -= 1;
            let kind = respawn::respawn_kind(kind, &self.scratch.in_play, self.kind_fractions.as_deref());
            let ground = respawn::Ground {
                grid: &self.scratch.puck_grid,
                fresh_from: self.scratch.puck_grid_end,
                max_radius: self.scratch.max_puck_radius,
                homes: &self.scratch.home_index,
            };
            let w = &self.world;
            let region = w.spawns[spawn as usize];
            let radius = w.pucks[old].radius;
            match respawn::spot(w, &region, radius, &ground, &mut self.respawn_rng) {
                Some(pos) => {
                    let id = self.world.pucks.next_id();
                    let p = &self.world.pucks[old];
                    let puck = Puck {
                        id,
                        kind,
                        pos,
                        state: PuckState::Free,
                        appeared_at: at,
                        ..p.clone()
                    };
                    self.world.pucks.push(puck);
                    let event = Event::Respawned {
                        delivered: old,
                        new: id,
                        kind,
                    };
                    self.log.push(self.step, at, event);
                    self.scratch.in_play[kind.index()] += 1;
                    self.scratch.free_by_kind[kind.index()] += 1;
                    self.respawned += 1;
                    self.scratch.puck_grid_stale = true;
                }
                None => self.warnings.push(format!(
                    "t = {at:.1} s: puck {old} was not respawned: no clear spot in {}",
                    crate::world::describe(&region)
                )),
            }
        }
        self.scratch.to_respawn.clear();
    }
}
