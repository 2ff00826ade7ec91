//! Phase 5: claims, grasps and deliveries, in robot-id order against the
//! live task pool; continuous missions respawn what was delivered.

use crate::id::{HomeId, KindId, PuckId, RobotId};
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
        for i in self
            .scratch
            .blocks
            .iter()
            .flat_map(|b| &b.tasks)
            .map(|&i| i as usize)
        {
            let intent = &self.scratch.intents[i];
            let r = &mut robots[i];
            let robot = RobotId::new(i);
            if let Some(p) = intent.release.map(|p| p as usize) {
                if pucks[p].state == PuckState::Claimed(i) {
                    pucks[p].state = PuckState::Free;
                    free[pucks[p].kind] += 1;
                    let puck = PuckId::new(p);
                    log.push(step, at, Event::Released { robot, puck });
                }
            }
            if let Some(p) = intent.claim.map(|p| p as usize) {
                r.metrics.claims += 1;
                let puck = PuckId::new(p);
                let event = match (pucks[p].state, claims) {
                    (PuckState::Free, Claims::Global | Claims::Range(_)) => {
                        pucks[p].state = PuckState::Claimed(i);
                        free[pucks[p].kind] -= 1;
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
                        if self.scratch.positions[x].dist(self.scratch.positions[i]) <= range =>
                    {
                        r.target = None;
                        Event::ClaimRefused { robot, puck }
                    }
                    // No claims, or a claim it cannot hear about: chase it privately.
                    _ => Event::Chasing { robot, puck },
                };
                log.push(step, at, event);
            }
            if let Some(p) = intent.grasp.map(|p| p as usize) {
                let takeable = match pucks[p].state {
                    PuckState::Free => true,
                    PuckState::Claimed(x) => x == i || claims != Claims::Global,
                    _ => false,
                };
                r.target = None;
                if takeable {
                    if pucks[p].state == PuckState::Free {
                        free[pucks[p].kind] -= 1;
                    }
                    pucks[p].state = PuckState::Carried(i);
                    r.carrying = Some(p);
                    log.push(
                        step,
                        at,
                        Event::Grasped {
                            robot,
                            puck: PuckId::new(p),
                        },
                    );
                } else {
                    // Another robot grasped it first this step.
                    r.metrics.conflicts += 1;
                    log.push(
                        step,
                        at,
                        Event::Conflict {
                            robot,
                            puck: PuckId::new(p),
                        },
                    );
                }
            }
            if let (Some(h), Some(c)) = (intent.deliver.map(|h| h as usize), r.carrying) {
                // Carried pucks' positions are not tracked step by step: it
                // lies where the gripper put it down.
                pucks[c].pos = r.gripper_point(pucks[c].radius);
                pucks[c].state = PuckState::Delivered(h);
                r.carrying = None;
                r.metrics.delivered += 1;
                self.scratch.delivered += 1;
                if continuous {
                    self.scratch.to_respawn.push(c);
                }
                log.deliver(Delivered {
                    step,
                    time: at,
                    robot,
                    puck: PuckId::new(c),
                    kind: KindId::new(pucks[c].kind),
                    home: HomeId::new(h),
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
            self.scratch.in_play[kind] -= 1;
            let kind = respawn::respawn_kind(kind, &self.scratch.in_play, self.kind_fractions.as_deref());
            let ground = respawn::Ground {
                grid: &self.scratch.puck_grid,
                fresh_from: self.scratch.puck_grid_len,
                max_radius: self.scratch.max_puck_radius,
                homes: &self.scratch.home_index,
            };
            let w = &self.world;
            let region = w.spawns[spawn as usize];
            let radius = w.pucks[old].radius;
            match respawn::spot(w, &region, radius, &ground, &mut self.respawn_rng) {
                Some(pos) => {
                    let id = self.world.pucks.len();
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
                        delivered: PuckId::new(old),
                        new: PuckId::new(id),
                        kind: KindId::new(kind),
                    };
                    self.log.push(self.step, at, event);
                    self.scratch.in_play[kind] += 1;
                    self.scratch.free_by_kind[kind] += 1;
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
