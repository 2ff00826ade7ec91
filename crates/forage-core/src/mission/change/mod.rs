//! One vocabulary for a change to a mission: a scenario's timed events
//! (`[[events]]`) and the changes made while it runs (the viewer's live
//! mode, the Python module's `inject`) are both a [`Change`], checked by
//! the same [`rules`] -- by forage-scenario's validator for a file, by
//! [`check`] for a live one -- and carried out here, by [`apply`].

pub mod check;
pub mod rules;

pub use check::{check, kind_named, ChangeError};

use crate::geom::{Obstacle, Rect, Vec2};
use crate::id::{KindId, RobotId};
use crate::mission::log;
use crate::rng::SimRng;
use crate::scenario::{defaults, Change, Placement, PuckGroup, Scenario, Shape};
use crate::world::{PuckState, World};

impl Change {
    /// Adding one puck of `kind` at `at`, shaped like the scenario's first
    /// group of that kind (else the default puck): the viewer's and the
    /// Python module's "add a puck".
    pub fn add_puck(sc: &Scenario, kind: KindId, at: Vec2) -> Change {
        let (shape, size, radius) = puck_look(sc, kind);
        Change::AddPucks(PuckGroup {
            kind,
            shape,
            size,
            radius,
            placement: Placement::At(vec![at]),
        })
    }
}

/// The shape, size and radius of an added puck of `kind`: those of the
/// scenario's first group of that kind, else the defaults.
pub fn puck_look(sc: &Scenario, kind: KindId) -> (Shape, f64, f64) {
    sc.pucks
        .iter()
        .find(|g| g.kind == kind)
        .map(|g| (g.shape, g.size, g.radius))
        .unwrap_or((
            Shape::Circle,
            defaults::PUCK_SIZE.min(sc.robots.body.capacity),
            defaults::PUCK_RADIUS,
        ))
}

/// A rectangle obstacle from two corners in any order.
pub fn rect_obstacle(a: Vec2, b: Vec2) -> Obstacle {
    Obstacle::Rect {
        rect: Rect {
            min: Vec2::new(a.x.min(b.x), a.y.min(b.y)),
            max: Vec2::new(a.x.max(b.x), a.y.max(b.y)),
        },
    }
}

/// Carries `change` out in `world` at time `now`, telling `publish` what
/// happened (see [`crate::mission::log`]). Returns a warning when it could not be
/// carried out as written (it is also reported). Checking is not done
/// here: a scenario's events were checked when its file was read, a live
/// change by [`check::check`].
pub fn apply(
    change: &Change,
    sc: &Scenario,
    world: &mut World,
    now: f64,
    rng: &mut SimRng,
    publish: &mut impl FnMut(log::Event),
) -> Option<String> {
    match change {
        Change::AddPucks(group) => {
            let first = world.pucks.next_id();
            let warning = world.add_pucks(group, now, rng).err();
            if world.pucks.next_id() > first {
                publish(log::Event::PucksAdded {
                    first,
                    count: world.pucks[first..].len() as u32,
                });
            }
            warning
        }
        Change::AddObstacle(o) => {
            let obstacle = world.obstacles.push(*o);
            publish(log::Event::ObstacleAdded { obstacle });
            displace_from_obstacle(world, o, rng)
        }
        Change::AddRobots { count, near } => {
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
        Change::FailRobot { robot } => fail_robot(world, *robot, now, rng, publish),
        Change::SetKindFractions { fractions, redraw } => {
            let redrawn = match *redraw {
                true => crate::mission::respawn::redraw(world, fractions, rng),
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
