//! Driving and moving: the free move in the per-robot pass (phase 3) and
//! the contested robots' moves, one at a time in id order (phase 6).

use super::scratch::{PassOut, RobotSnapshot, Wish};
use super::shared::contact_reach;
use crate::geom::{Rect, Vec2};
use crate::grid::{Grid, NearObstacles, ObstacleGrid};
use crate::id::RobotId;
use crate::robot::contacts;
use crate::robot::fsa::Behaviour;
use crate::robot::motion;
use crate::scenario::{Contacts, Scenario};
use crate::world::{Robot, World};

/// Moves the robots that were within contact reach of another, one at a
/// time in id order against the others' current positions. Contact reach
/// is symmetric, so none of them can touch a robot that already moved in
/// parallel: the result is that of moving every robot in id order. Then
/// the next positions become the snapshot's.
pub(super) fn move_contested(
    sc: &Scenario,
    world: &mut World,
    obstacle_grid: &ObstacleGrid,
    snap: &mut RobotSnapshot,
    pass: &mut PassOut,
    (neighbours, near): (&mut Vec<Vec2>, &mut NearObstacles),
) {
    let dt = sc.dt;
    let max_speed = sc.robots.body.max_speed;
    let reach = contact_reach(sc);
    let World {
        robots,
        obstacles,
        arena,
        ..
    } = world;
    for c in pass.blocks.iter().flat_map(|b| &b.contested).copied() {
        let (i, r) = (c.robot, &mut robots[c.robot]);
        neighbours.clear();
        let next = &pass.next_positions;
        snap.grid.for_each_within(r.pos, reach, |j, _| {
            if j != i {
                neighbours.push(next[j]);
            }
        });
        let step = c.velocity * dt;
        let m = contacts::solid_move(
            r.pos,
            step,
            r.radius,
            arena,
            obstacle_grid.near(obstacles.as_slice(), r.pos, contact_span(step, r.radius), near),
            neighbours,
        );
        finish_move(r, m.pos, c.near_robot || m.blocked_by_robot, dt, max_speed);
        pass.next_positions[i] = m.pos;
    }
    std::mem::swap(&mut snap.positions, &mut pass.next_positions);
    std::mem::swap(&mut snap.parked, &mut pass.next_parked);
}

/// What moving one robot may read.
pub(super) struct Act<'a> {
    pub dt: f64,
    pub max_speed: f64,
    /// Centre distance within which two robots' moves this step may touch.
    pub reach: f64,
    /// The radius avoidance searches (see `Wish::nearest_sq`).
    pub influence: f64,
    pub kinematics: crate::scenario::Kinematics,
    pub contacts: Contacts,
    /// The arena less the wall clearance (for `Contacts::None`).
    pub room: Rect,
    pub arena: &'a Rect,
    pub obstacles: &'a [crate::geom::Obstacle],
    pub obstacle_grid: &'a ObstacleGrid,
    pub robot_grid: &'a Grid<RobotId>,
    pub behaviours: &'a [Behaviour],
    /// Defer every moving robot to the sequential pass (the reference).
    pub all_contested: bool,
}

/// Drives robot `r` by its `wish` (left holding the velocity driven) and,
/// unless another robot is within contact reach, moves it. Writes its
/// entries of the next `positions` and `parked` arrays and returns (1 if
/// alive, 1 if alive and stopped) for the end-of-step counts, and whether
/// it is contested (to be moved later, in id order).
pub(super) fn move_free(
    ctx: &Act,
    r: &mut Robot,
    wish: &mut Wish,
    pos: &mut Vec2,
    parked: &mut bool,
    nearby: &mut NearObstacles,
) -> (usize, usize, bool) {
    *pos = r.pos;
    if !r.alive {
        *parked = true;
        return (0, 0, false);
    }
    let stopped = ctx.behaviours[r.state] == Behaviour::Stop;
    *parked = stopped;
    let vel = match ctx.kinematics {
        // Faces where it drives; the wish is driven as it is.
        crate::scenario::Kinematics::Holonomic => {
            let speed = wish.velocity.norm();
            if speed < motion::STANDSTILL {
                Vec2::ZERO
            } else {
                r.facing = wish.velocity * (1.0 / speed);
                wish.velocity
            }
        }
        k => {
            let before = r.heading();
            let (heading, vel) = motion::drive(before, wish.velocity, k, ctx.dt);
            if heading != before {
                r.facing = Vec2::from_angle(heading);
            }
            vel
        }
    };
    wish.velocity = vel;
    let from = r.pos;
    let to = match ctx.contacts {
        Contacts::Solid if vel == Vec2::ZERO => from,
        Contacts::Solid => {
            // Avoidance has usually searched a wider disc around the same
            // snapshot position already; the test is the grid's own
            // (squared distance within reach), so it stays symmetric.
            let near = match wish.nearest_sq {
                d2 if ctx.influence >= ctx.reach && !d2.is_nan() => d2 <= ctx.reach * ctx.reach,
                _ => {
                    let mut near = false;
                    ctx.robot_grid
                        .for_each_within(from, ctx.reach, |j, _| near |= j != r.id);
                    near
                }
            };
            if near || ctx.all_contested {
                return (1, stopped as usize, true);
            }
            let step = vel * ctx.dt;
            let obstacles = ctx
                .obstacle_grid
                .near(ctx.obstacles, from, contact_span(step, r.radius), nearby);
            contacts::solid_move(from, step, r.radius, ctx.arena, obstacles, &[]).pos
        }
        // Robots pass through each other: nobody contests the move.
        Contacts::StaticOnly if vel == Vec2::ZERO => from,
        Contacts::StaticOnly => {
            let step = vel * ctx.dt;
            let obstacles = ctx
                .obstacle_grid
                .near(ctx.obstacles, from, contact_span(step, r.radius), nearby);
            contacts::solid_move(from, step, r.radius, ctx.arena, obstacles, &[]).pos
        }
        Contacts::None => ctx.room.closest_point(from + vel * ctx.dt),
    };
    finish_move(r, to, wish.near_robot, ctx.dt, ctx.max_speed);
    *pos = to;
    (1, stopped as usize, false)
}

/// How far from its start a move of `step` by a body of `radius` can
/// touch anything: every point the contact search tries (cut short, then
/// slid) lies within `step`'s length of the start.
fn contact_span(step: Vec2, radius: f64) -> f64 {
    step.norm() + radius
}

/// Puts robot `r` at `to` and books the move's distance and, when another
/// robot was within avoidance range or blocked it, the proximity time and
/// the time lost.
fn finish_move(r: &mut Robot, to: Vec2, interfered: bool, dt: f64, max_speed: f64) {
    r.metrics.distance += to.dist(r.pos);
    if interfered {
        r.metrics.proximity += dt;
        r.metrics.interference += time_lost(r.free_velocity, to - r.pos, dt, max_speed);
    }
    r.pos = to;
}

/// Seconds lost in one step: how far the step `moved` fell short of the
/// unobstructed step `free * dt` along that step's direction, as time at
/// full speed. Nothing is lost when the robot had nowhere to go; a step
/// pushed backwards loses more than its own duration.
pub fn time_lost(free: Vec2, moved: Vec2, dt: f64, max_speed: f64) -> f64 {
    let speed = free.norm();
    if speed < motion::STANDSTILL || max_speed <= 0.0 {
        return 0.0;
    }
    let progress = moved.dot(free) / speed;
    (speed * dt - progress).max(0.0) / max_speed
}
