//! Phase 5: claims, grasps and deliveries, in robot-id order against the
//! live task pool; continuous missions respawn what was delivered.

use super::scratch::{HomeCache, PassOut, Pool, PuckCache};
use crate::geom::Vec2;
use crate::id::{HomeId, IdVec, PuckId, RobotId};
use crate::mission::clock::Clock;
use crate::mission::log::{Delivered, Event, EventLog};
use crate::mission::respawn;
use crate::mission::schedule::Schedule;
use crate::scenario::{Claims, MissionMode, Pickup, Scenario};
use crate::world::{Home, Puck, PuckState, Robot, World};

/// Claims, grasps and deliveries, in robot-id order against the live
/// pool: publishes what the pass found, then applies each robot's intent.
/// Continuous missions list the delivered pucks in `to_respawn`; with
/// `pickup = "consume"` a grasped puck is delivered there and then.
pub(super) fn apply(
    clock: &Clock,
    sc: &Scenario,
    robots: &mut IdVec<RobotId, Robot>,
    pucks: &mut IdVec<PuckId, Puck>,
    homes: &IdVec<HomeId, Home>,
    pass: &PassOut,
    positions: &IdVec<RobotId, Vec2>,
    pool: &mut Pool,
    to_respawn: &mut Vec<PuckId>,
    log: &mut EventLog,
) {
    let claims = sc.allocation.claims;
    let continuous = sc.mission == MissionMode::Continuous;
    let free = &mut pool.free_by_kind;
    // What the per-robot pass found (as of the start of the step), in
    // block order, so in id order; what happens here takes effect at
    // the end of the step.
    let (step, at) = (clock.step, clock.time + sc.dt);
    for e in pass.blocks.iter().flat_map(|b| &b.events) {
        log.push(step, clock.time, *e);
    }
    // Only robots with something to apply, listed per block by `decide`
    // (blocks in order, so in id order).
    for robot in pass.blocks.iter().flat_map(|b| &b.tasks).copied() {
        let intent = &pass.intents[robot];
        let r = &mut robots[robot];
        if let Some(puck) = intent.release.get() {
            if pucks[puck].state == PuckState::Claimed(robot) {
                pucks[puck].state = PuckState::Free;
                free[pucks[puck].kind.index()] += 1;
                log.push(step, at, Event::Released { robot, puck });
            }
        }
        if let Some(puck) = intent.claim.get() {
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
                    if positions[x].dist(positions[robot]) <= range =>
                {
                    r.target = None;
                    Event::ClaimRefused { robot, puck }
                }
                // No claims, or a claim it cannot hear about: chase it privately.
                _ => Event::Chasing { robot, puck },
            };
            log.push(step, at, event);
        }
        if let Some(puck) = intent.grasp.get() {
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
                if sc.pickup == Pickup::Consume {
                    // Validation made every kind acceptable to some home.
                    if let Some(home) = homes.iter().find(|h| h.accepts(p.kind)).map(|h| h.id) {
                        p.state = PuckState::Delivered(home);
                        r.carrying = None;
                        r.metrics.delivered += 1;
                        pool.delivered += 1;
                        to_respawn.push(puck);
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
            } else {
                // Another robot grasped it first this step.
                r.metrics.conflicts += 1;
                log.push(step, at, Event::Conflict { robot, puck });
            }
        }
        if let (Some(home), Some(puck)) = (intent.deliver.get(), r.carrying) {
            // Carried pucks' positions are not tracked step by step: it
            // lies where the gripper put it down.
            let p = &mut pucks[puck];
            p.pos = r.gripper_point(p.radius);
            p.state = PuckState::Delivered(home);
            r.carrying = None;
            r.metrics.delivered += 1;
            pool.delivered += 1;
            if continuous {
                to_respawn.push(puck);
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
}

/// Continuous missions: each puck delivered this step comes back as a new
/// puck, in delivery (robot-id) order, at a clear random spot of its
/// group's region, from the respawn stream (see `respawn`).
pub(super) fn respawn_delivered(
    clock: &Clock,
    sc: &Scenario,
    world: &mut World,
    schedule: &mut Schedule,
    to_respawn: &mut Vec<PuckId>,
    pool: &mut Pool,
    cache: &mut PuckCache,
    homes: &HomeCache,
    log: &mut EventLog,
    warnings: &mut Vec<String>,
) {
    let at = clock.time + sc.dt;
    for &old in to_respawn.iter() {
        let (kind, spawn) = (world.pucks[old].kind, world.pucks[old].spawn);
        pool.in_play[kind.index()] -= 1;
        let kind = respawn::respawn_kind(kind, &pool.in_play, schedule.kind_fractions.as_deref());
        let ground = respawn::Ground {
            grid: &cache.grid,
            fresh_from: cache.end,
            max_radius: cache.max_radius,
            homes: &homes.index,
        };
        let region = world.spawns[spawn as usize];
        let radius = world.pucks[old].radius;
        match respawn::spot(world, &region, radius, &ground, &mut schedule.respawn_rng) {
            Some(pos) => {
                let id = world.pucks.next_id();
                let puck = Puck {
                    id,
                    kind,
                    pos,
                    state: PuckState::Free,
                    appeared_at: at,
                    ..world.pucks[old].clone()
                };
                world.pucks.push(puck);
                let event = Event::Respawned {
                    delivered: old,
                    new: id,
                    kind,
                };
                log.push(clock.step, at, event);
                pool.in_play[kind.index()] += 1;
                pool.free_by_kind[kind.index()] += 1;
                schedule.respawned += 1;
                cache.stale = true;
            }
            None => warnings.push(format!(
                "t = {at:.1} s: puck {old} was not respawned: no clear spot in {}",
                crate::world::describe(&region)
            )),
        }
    }
    to_respawn.clear();
}
