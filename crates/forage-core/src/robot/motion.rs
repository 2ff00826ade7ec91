//! Motor schemas (MissionLab style): each active behaviour contributes a
//! vector, they are summed with gains and clamped to the robot's max speed;
//! then the kinematic model turns the wish into a velocity.

use crate::geom::{wrap_angle, Obstacle, Rect, Vec2};
use crate::grid::Grid;
use crate::id::{HomeId, IdVec, PuckId, RobotId};
use crate::rng::RobotRng;
use crate::scenario::{Kinematics, MotionParams};
use rand::RngExt;

/// Magnitude of the avoid vector inside the safety margin ("infinite" in
/// MissionLab): large enough to dominate every other schema.
const INSIDE_MARGIN: f64 = 1e3;

/// Move-to-goal: unit vector towards `goal` times `gain`, slowed over the
/// last `slow_within` metres so the robot does not overshoot.
pub fn move_to(pos: Vec2, goal: Vec2, gain: f64, slow_within: f64) -> Vec2 {
    let d = goal - pos;
    let n = d.norm();
    if n < 1e-9 {
        return Vec2::ZERO;
    }
    let scale = if slow_within > 0.0 {
        (n / slow_within).min(1.0)
    } else {
        1.0
    };
    d * (gain * scale / n)
}

/// Wander: a random direction held for `persistence` steps, from the robot's own stream.
pub fn wander(vector: &mut Vec2, left: &mut u32, rng: &mut RobotRng, p: &MotionParams) -> Vec2 {
    if *left == 0 {
        *vector =
            Vec2::from_angle(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)) * p.wander_gain;
        *left = p.wander_persistence.max(1);
    }
    *left -= 1;
    *vector
}

/// The magnitude of one obstacle's repulsion at surface distance `d`.
fn repulsion(d: f64, p: &MotionParams) -> f64 {
    if d >= p.sphere_of_influence {
        0.0
    } else if d <= p.safety_margin {
        INSIDE_MARGIN
    } else {
        (p.sphere_of_influence - d) / (p.sphere_of_influence - p.safety_margin)
    }
}

/// Avoid walls and obstacles. Returns the summed (un-gained) vector.
#[inline]
pub fn avoid_static(pos: Vec2, radius: f64, arena: &Rect, obstacles: &[Obstacle], p: &MotionParams) -> Vec2 {
    // Far from every wall and no obstacles: every repulsion is zero.
    // (`&` for the walls: no branches between four side-effect-free tests.)
    if obstacles.is_empty()
        && (pos.x - arena.min.x - radius >= p.sphere_of_influence)
            & (arena.max.x - pos.x - radius >= p.sphere_of_influence)
            & (pos.y - arena.min.y - radius >= p.sphere_of_influence)
            & (arena.max.y - pos.y - radius >= p.sphere_of_influence)
    {
        return Vec2::ZERO;
    }
    avoid_walls_and_obstacles(pos, radius, arena, obstacles, p)
}

/// [`avoid_static`] near a wall or with obstacles about.
#[inline(never)]
fn avoid_walls_and_obstacles(
    pos: Vec2,
    radius: f64,
    arena: &Rect,
    obstacles: &[Obstacle],
    p: &MotionParams,
) -> Vec2 {
    let mut v = Vec2::ZERO;
    let walls = [
        (pos.x - arena.min.x, Vec2::new(1.0, 0.0)),
        (arena.max.x - pos.x, Vec2::new(-1.0, 0.0)),
        (pos.y - arena.min.y, Vec2::new(0.0, 1.0)),
        (arena.max.y - pos.y, Vec2::new(0.0, -1.0)),
    ];
    for (dist, inward) in walls {
        v += inward * repulsion(dist - radius, p);
    }
    for o in obstacles {
        let (d, normal) = o.surface(pos);
        v += normal * repulsion(d - radius, p);
    }
    v
}

/// What a robot found out about the robots around it while avoiding them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbours {
    /// Whether any robot was within the sphere of influence.
    pub near: bool,
    /// The smallest squared centre distance to another robot within the
    /// [`influence_radius`] (infinite if none), so the contact move need
    /// not search again.
    pub nearest_sq: f64,
}

/// The radius robot avoidance searches: centres closer than this can influence.
pub fn influence_radius(radius: f64, p: &MotionParams) -> f64 {
    2.0 * radius + p.sphere_of_influence
}

/// Avoid other robots found in `grid` (positions from the step's snapshot).
/// Returns the vector and what it saw of its neighbours.
pub fn avoid_robots(
    id: RobotId,
    pos: Vec2,
    radius: f64,
    grid: &Grid<RobotId>,
    p: &MotionParams,
) -> (Vec2, Neighbours) {
    let mut v = Vec2::ZERO;
    let mut any = false;
    let reach = influence_radius(radius, p);
    let mut nearest_sq = f64::INFINITY;
    // `d2` is `q.dist_sq(pos)`, so `dist` is `pos.dist(q)` and the norm
    // `(pos - q).normalized()` would take: one square root per neighbour.
    grid.for_each_within_sq(pos, reach, |j, q, d2| {
        if j == id {
            return;
        }
        nearest_sq = nearest_sq.min(d2);
        let dist = d2.sqrt();
        let m = repulsion(dist - 2.0 * radius, p);
        if m > 0.0 {
            any = true;
            v += away(pos, q, dist, id, j) * m;
        }
    });
    (
        v,
        Neighbours {
            near: any,
            nearest_sq,
        },
    )
}

/// The unit vector from `q` to `pos`, `dist` apart (what
/// `(pos - q).normalized()` gives); for coincident centres (possible
/// without contacts) a direction split by id, so the two robots part.
#[inline]
fn away(pos: Vec2, q: Vec2, dist: f64, id: RobotId, j: RobotId) -> Vec2 {
    if dist > 1e-12 {
        (pos - q) * (1.0 / dist)
    } else {
        Vec2::from_angle(if id < j { 0.0 } else { std::f64::consts::PI })
    }
}

/// Make way, for a robot otherwise standing still: the unit push away from
/// every working robot within the sphere of influence and every parked one
/// within the safety margin (surface to surface). `parked[j]` says which
/// robots are parked.
pub fn make_way(
    id: RobotId,
    pos: Vec2,
    radius: f64,
    grid: &Grid<RobotId>,
    parked: &IdVec<RobotId, bool>,
    p: &MotionParams,
) -> (Vec2, Neighbours) {
    let mut v = Vec2::ZERO;
    let reach = influence_radius(radius, p);
    let mut nearest_sq = f64::INFINITY;
    grid.for_each_within_sq(pos, reach, |j, q, d2| {
        if j == id {
            return;
        }
        nearest_sq = nearest_sq.min(d2);
        let dist = d2.sqrt();
        let limit = if parked[j] {
            p.safety_margin
        } else {
            p.sphere_of_influence
        };
        if dist - 2.0 * radius <= limit {
            v += away(pos, q, dist, id, j);
        }
    });
    (
        v.normalized() * p.goal_gain,
        Neighbours {
            near: false,
            nearest_sq,
        },
    )
}

/// Wishes slower than this (m/s) leave a robot standing.
pub const STANDSTILL: f64 = 1e-9;

/// Applies the kinematic model to a desired velocity: returns the new
/// heading and the velocity actually driven.
pub fn drive(heading: f64, desired: Vec2, kinematics: Kinematics, dt: f64) -> (f64, Vec2) {
    let speed = desired.norm();
    if speed < STANDSTILL {
        return (heading, Vec2::ZERO);
    }
    match kinematics {
        Kinematics::Holonomic => (desired.angle(), desired),
        Kinematics::Unicycle { max_turn_rate } => {
            let err = wrap_angle(desired.angle() - heading);
            let max_turn = max_turn_rate * dt;
            let turn = err.clamp(-max_turn, max_turn);
            let h = wrap_angle(heading + turn);
            let forward = speed * (err - turn).cos().max(0.0);
            (h, Vec2::from_angle(h) * forward)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::defaults;

    #[test]
    fn repulsion_is_zero_outside_sphere_and_maximal_inside_margin() {
        let p = defaults::motion();
        assert_eq!(repulsion(2.5, &p), 0.0);
        assert_eq!(repulsion(0.1, &p), INSIDE_MARGIN);
        assert!((repulsion(1.15, &p) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn unicycle_turns_at_most_its_rate() {
        let (h, v) = drive(
            0.0,
            Vec2::new(0.0, 1.0),
            Kinematics::Unicycle { max_turn_rate: 1.0 },
            0.1,
        );
        assert!((h - 0.1).abs() < 1e-12);
        // Still 1.47 rad off: cos < 0.1, crawl forward.
        assert!(v.norm() < 0.11 && v.norm() > 0.0);
        let (h, v) = drive(0.3, Vec2::new(-1.0, 0.0), Kinematics::Holonomic, 0.1);
        assert!((h - std::f64::consts::PI).abs() < 1e-12 && v == Vec2::new(-1.0, 0.0));
    }

    #[test]
    fn move_to_slows_near_goal() {
        let v = move_to(Vec2::ZERO, Vec2::new(0.05, 0.0), 1.0, 0.1);
        assert!((v.x - 0.5).abs() < 1e-12);
        let v = move_to(Vec2::ZERO, Vec2::new(5.0, 0.0), 1.0, 0.1);
        assert!((v.x - 1.0).abs() < 1e-12);
    }
}

/// A robot seeking a goal that has not got closer for this long is stuck
/// (typically in a local minimum of goal + avoid behind an obstacle).
pub const STUCK_AFTER_S: f64 = 5.0;
/// A stuck robot wanders this long before seeking the goal again.
pub const ESCAPE_S: f64 = 8.0;
/// After this many escapes without reaching a puck, the robot gives it up
/// (the task returns to the pool) and ignores it for `IGNORE_S`.
pub const GIVE_UP_AFTER_ESCAPES: u32 = 3;
pub const IGNORE_S: f64 = 120.0;
/// Getting this much closer than ever before counts as progress.
const PROGRESS_M: f64 = 0.2;

/// What a goal-seeking robot should do this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seek {
    Goal,
    /// Wander to get out of a local minimum.
    Escape,
    /// The goal seems unreachable.
    GiveUp,
}

/// The goal a robot is seeking, to notice when it changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalKey {
    Puck(PuckId),
    Home(HomeId),
    Base,
}

/// Progress monitor for move-to behaviours.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Progress {
    goal: Option<GoalKey>,
    best: f64,
    since: f64,
    escape_until: f64,
    escapes: u32,
    /// An escape has just begun: the wander direction should be redrawn.
    fresh: bool,
}

impl Progress {
    /// Updates the monitor with the distance to `goal` at time `now`.
    pub fn update(&mut self, goal: GoalKey, dist: f64, now: f64) -> Seek {
        if self.goal != Some(goal) {
            *self = Progress {
                goal: Some(goal),
                best: dist,
                since: now,
                ..Progress::default()
            };
        }
        if now < self.escape_until {
            return Seek::Escape;
        }
        if dist < self.best - PROGRESS_M {
            self.best = dist;
            self.since = now;
            return Seek::Goal;
        }
        if now - self.since < STUCK_AFTER_S {
            return Seek::Goal;
        }
        self.escapes += 1;
        if self.escapes > GIVE_UP_AFTER_ESCAPES {
            self.goal = None;
            return Seek::GiveUp;
        }
        self.escape_until = now + ESCAPE_S;
        self.since = self.escape_until;
        self.fresh = true;
        self.best = f64::INFINITY;
        Seek::Escape
    }

    /// Whether an escape has just begun (true once per escape).
    pub fn take_fresh(&mut self) -> bool {
        std::mem::take(&mut self.fresh)
    }

    /// Forget the goal (it was reached or dropped).
    pub fn reset(&mut self) {
        self.goal = None;
    }
}
