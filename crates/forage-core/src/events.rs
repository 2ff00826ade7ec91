//! Timed events: things a user drops into a running mission (MissionLab's
//! run-time overlays). Random puck positions are drawn when the simulation
//! is built, so a scenario whose events cannot be placed fails up front.

use crate::geom::{Obstacle, Region, Vec2};
use crate::id::{IdVec, RobotId};
use crate::log;
use crate::rng::SimRng;
use crate::scenario::{Event, EventAction, Placement, PuckGroup, Scenario};
use crate::world::{BuildError, PuckState, World};

/// An event ready to fire: puck placements already resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Scheduled {
    pub at: f64,
    pub action: Action,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Pucks at resolved positions; `spawn` is the region they came from
    /// (a continuous mission respawns them there), `None` for fixed ones.
    AddPucks {
        group: PuckGroup,
        spawn: Option<Region>,
    },
    AddObstacle(Obstacle),
    AddRobots {
        count: usize,
        near: Vec2,
    },
    FailRobot {
        robot: RobotId,
    },
    /// See [`EventAction::SetKindFractions`]; the simulation keeps the
    /// fractions for later respawns.
    SetKindFractions {
        fractions: Vec<f64>,
        redraw: bool,
    },
}

/// Sorts the events by time (stably, so same-time events keep file order)
/// and fixes the positions of random pucks against a trial world.
pub fn schedule(sc: &Scenario, world: &World, rng: &mut SimRng) -> Result<Vec<Scheduled>, BuildError> {
    let mut order: Vec<(usize, &Event)> = sc.events.iter().enumerate().collect();
    order.sort_by(|a, b| a.1.at.total_cmp(&b.1.at));
    // Puck placement needs the pucks, homes and obstacles, not the robots:
    // a copy without them, made only if some event adds pucks.
    let adds_pucks = sc
        .events
        .iter()
        .any(|e| matches!(e.action, EventAction::AddPucks(_)));
    let mut trial = World {
        pucks: if adds_pucks {
            world.pucks.clone()
        } else {
            IdVec::new()
        },
        robots: IdVec::new(),
        homes: world.homes.clone(),
        obstacles: world.obstacles.clone(),
        bases: world.bases.clone(),
        spawns: Vec::new(),
        kinds: world.kinds.clone(),
        fsa: world.fsa.clone(),
        ..*world
    };
    let mut out = Vec::with_capacity(order.len());
    for (i, e) in order {
        let action = match &e.action {
            EventAction::AddPucks(g) => {
                let first = trial.pucks.next_id();
                trial
                    .add_pucks(g, None, e.at, rng)
                    .map_err(|detail| BuildError::NoRoom {
                        what: format!("events[{i}].add_pucks"),
                        detail,
                    })?;
                let positions = trial.pucks[first..].iter().map(|p| p.pos).collect();
                let spawn = match g.placement {
                    Placement::Random { region, .. } => Some(region),
                    Placement::At(_) => None,
                };
                Action::AddPucks {
                    group: PuckGroup {
                        placement: Placement::At(positions),
                        ..g.clone()
                    },
                    spawn,
                }
            }
            EventAction::AddObstacle(o) => {
                trial.obstacles.push(*o);
                Action::AddObstacle(*o)
            }
            EventAction::AddRobots { count, near } => Action::AddRobots {
                count: *count,
                near: *near,
            },
            EventAction::FailRobot { robot } => Action::FailRobot { robot: *robot },
            EventAction::SetKindFractions { fractions, redraw } => Action::SetKindFractions {
                fractions: fractions.clone(),
                redraw: *redraw,
            },
        };
        out.push(Scheduled { at: e.at, action });
    }
    Ok(out)
}

/// Applies one event to the world at time `now`, telling `publish` what
/// happened (see [`crate::log`]). Returns a warning when the event could
/// not be carried out as written (it is also reported).
pub fn apply(
    action: &Action,
    sc: &Scenario,
    world: &mut World,
    now: f64,
    rng: &mut SimRng,
    publish: &mut impl FnMut(log::Event),
) -> Option<String> {
    match action {
        Action::AddPucks { group, spawn } => {
            let first = world.pucks.next_id();
            let warning = world.add_pucks(group, spawn.as_ref(), now, rng).err();
            if world.pucks.next_id() > first {
                publish(log::Event::PucksAdded {
                    first,
                    count: world.pucks[first..].len() as u32,
                });
            }
            warning
        }
        Action::AddObstacle(o) => {
            let obstacle = world.obstacles.push(*o);
            publish(log::Event::ObstacleAdded { obstacle });
            displace_from_obstacle(world, o, rng)
        }
        Action::AddRobots { count, near } => {
            let first = world.robots.next_id();
            let warning = world.add_robots(sc, *count, Some(*near), now, rng).err();
            if world.robots.next_id() > first {
                publish(log::Event::RobotsAdded {
                    first,
                    count: world.robots[first..].len() as u32,
                });
            }
            warning
        }
        Action::FailRobot { robot } => fail_robot(world, *robot, now, rng, publish),
        Action::SetKindFractions { fractions, redraw } => {
            let redrawn = match *redraw {
                true => crate::respawn::redraw(world, fractions, rng),
                false => 0,
            };
            publish(log::Event::KindFractionsChanged {
                redrawn: redrawn as u32,
            });
            None
        }
    }
}

/// A new obstacle pushes the robots and the lying pucks it covers to the
/// nearest free place, so nothing is trapped inside it.
fn displace_from_obstacle(world: &mut World, o: &Obstacle, rng: &mut SimRng) -> Option<String> {
    let mut warnings = Vec::new();
    for i in world.robots.ids() {
        let (pos, radius) = (world.robots[i].pos, world.robots[i].radius);
        if o.surface(pos).0 < radius {
            match world.free_spot_near(pos, radius, Some(i), rng) {
                Some(p) => world.robots[i].pos = p,
                None => warnings.push(format!("robot {i} is trapped by the new obstacle")),
            }
        }
    }
    for i in world.pucks.ids() {
        let p = &world.pucks[i];
        if p.state.on_ground() && o.surface(p.pos).0 < p.radius {
            let (pos, radius) = (p.pos, p.radius);
            match world.puck_spot_near(pos, radius, rng) {
                Some(q) => world.pucks[i].pos = q,
                None => warnings.push(format!("puck {i} is trapped by the new obstacle")),
            }
        }
    }
    (!warnings.is_empty()).then(|| warnings.join("; "))
}

/// The robot stops for good where it is; its claim is released and the puck
/// it carried is put down at its gripper (just in front of it, or the
/// nearest clear spot around it) for another robot to deliver.
fn fail_robot(
    world: &mut World,
    id: RobotId,
    now: f64,
    rng: &mut SimRng,
    publish: &mut impl FnMut(log::Event),
) -> Option<String> {
    let Some(r) = world.robots.get_mut(id) else {
        return Some(format!("fail_robot: there is no robot {id}"));
    };
    if !r.alive {
        return Some(format!("fail_robot: robot {id} has already failed"));
    }
    r.close_state(now);
    r.alive = false;
    r.metrics.failed_at = Some(now);
    let (pos, heading, radius) = (r.pos, r.heading(), r.radius);
    let target = r.target.take();
    let carried = r.carrying.take();
    publish(log::Event::RobotFailed { robot: id });
    if let Some(t) = target {
        if world.pucks[t].state == PuckState::Claimed(id) {
            world.pucks[t].state = PuckState::Free;
            publish(log::Event::Released { robot: id, puck: t });
        }
    }
    if let Some(c) = carried {
        publish(log::Event::Dropped { robot: id, puck: c });
        let pr = world.pucks[c].radius;
        let d = radius + pr + 0.05;
        let spot = (0..16)
            .map(|k| {
                let turn =
                    if k % 2 == 0 { 1.0 } else { -1.0 } * ((k + 1) / 2) as f64 * std::f64::consts::PI / 8.0;
                pos + Vec2::from_angle(heading + turn) * d
            })
            .find(|&p| world.clear_of_walls(p, pr))
            .or_else(|| world.puck_spot_near(pos, pr, rng));
        let puck = &mut world.pucks[c];
        puck.state = PuckState::Free;
        match spot {
            Some(p) => puck.pos = p,
            None => return Some(format!("robot {id} failed; no clear spot to put down puck {c}")),
        }
    }
    None
}
