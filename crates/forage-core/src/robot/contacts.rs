//! Keeping bodies apart. With solid contacts each robot's move is cut short
//! where it would touch a wall, an obstacle or another robot, then slid along
//! the contact; robots move one at a time in id order against the others'
//! current positions, so no overlap can arise (and results are deterministic).

use crate::geom::{Obstacle, Rect, Vec2};

/// The deepest penetration of a robot body at `q`: (depth, outward normal,
/// whether the deepest blocker is a robot). Depth <= 0 means free.
fn penetration(
    q: Vec2,
    radius: f64,
    arena: &Rect,
    obstacles: &[Obstacle],
    others: &[Vec2],
    other_radius: f64,
) -> (f64, Vec2, bool) {
    let mut best = (f64::NEG_INFINITY, Vec2::ZERO, false);
    let mut consider = |depth: f64, n: Vec2, robot: bool| {
        if depth > best.0 {
            best = (depth, n, robot);
        }
    };
    consider(radius - (q.x - arena.min.x), Vec2::new(1.0, 0.0), false);
    consider(radius - (arena.max.x - q.x), Vec2::new(-1.0, 0.0), false);
    consider(radius - (q.y - arena.min.y), Vec2::new(0.0, 1.0), false);
    consider(radius - (arena.max.y - q.y), Vec2::new(0.0, -1.0), false);
    for o in obstacles {
        let (d, n) = o.surface(q);
        consider(radius - d, n, false);
    }
    for &o in others {
        let d = q.dist(o);
        consider(radius + other_radius - d, (q - o).normalized(), true);
    }
    best
}

/// The outcome of one robot's move.
pub struct Moved {
    pub pos: Vec2,
    /// The move was cut short by another robot.
    pub blocked_by_robot: bool,
}

/// Moves a body from `from` by `step`, stopping short of contact and sliding
/// along it. `others` are the current centres of the robots that could be
/// touched. A body that starts overlapping (it should not) may still move
/// as long as the overlap does not deepen.
#[inline]
pub fn solid_move(
    from: Vec2,
    step: Vec2,
    radius: f64,
    arena: &Rect,
    obstacles: &[Obstacle],
    others: &[Vec2],
) -> Moved {
    if step == Vec2::ZERO {
        return Moved {
            pos: from,
            blocked_by_robot: false,
        };
    }
    // The common case first, inlined into the caller: the whole move is
    // free, and only the walls are about (the four depths `penetration`
    // would take).
    let tolerance = crate::world::OVERLAP_TOLERANCE * 0.5;
    if obstacles.is_empty() && others.is_empty() {
        let q = from + step;
        // `&`, not `&&`: the four tests have no side effects, and without
        // the branches between them they compile to two packed compares.
        if (radius - (q.x - arena.min.x) <= tolerance)
            & (radius - (arena.max.x - q.x) <= tolerance)
            & (radius - (q.y - arena.min.y) <= tolerance)
            & (radius - (arena.max.y - q.y) <= tolerance)
        {
            return Moved {
                pos: q,
                blocked_by_robot: false,
            };
        }
    }
    contact_move(from, step, radius, arena, obstacles, others)
}

/// [`solid_move`] against obstacles, other robots or a wall within reach.
#[inline(never)]
fn contact_move(
    from: Vec2,
    step: Vec2,
    radius: f64,
    arena: &Rect,
    obstacles: &[Obstacle],
    others: &[Vec2],
) -> Moved {
    let pen = |q: Vec2| penetration(q, radius, arena, obstacles, others, radius);
    let tolerance = crate::world::OVERLAP_TOLERANCE * 0.5;
    let end = pen(from + step);
    if end.0 <= tolerance {
        return Moved {
            pos: from + step,
            blocked_by_robot: false,
        };
    }
    let allowed = pen(from).0.max(tolerance);
    let ok = |q: Vec2| pen(q).0 <= allowed;
    if end.0 <= allowed {
        return Moved {
            pos: from + step,
            blocked_by_robot: false,
        };
    }
    let (_, normal, by_robot) = end;
    let first = from + step * furthest(&ok, from, step);
    // Slide: drop the part of the remaining move that pushes into the blocker.
    let rest = from + step - first;
    let into = rest.dot(normal);
    let slide = if into < 0.0 { rest - normal * into } else { rest };
    let pos = if slide.norm_sq() > 1e-18 {
        first + slide * furthest(&ok, first, slide)
    } else {
        first
    };
    Moved {
        pos,
        blocked_by_robot: by_robot,
    }
}

/// The largest fraction t in [0, 1] (by bisection) with `ok(from + step * t)`,
/// given `ok(from)`.
fn furthest(ok: &impl Fn(Vec2) -> bool, from: Vec2, step: Vec2) -> f64 {
    if ok(from + step) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if ok(from + step * mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arena() -> Rect {
        Rect {
            min: Vec2::ZERO,
            max: Vec2::new(10.0, 10.0),
        }
    }

    #[test]
    fn stops_at_a_robot_and_slides_past() {
        let other = [Vec2::new(5.0, 5.0)];
        // Head-on: stops touching.
        let m = solid_move(
            Vec2::new(3.5, 5.0),
            Vec2::new(0.2, 0.0),
            0.7,
            &arena(),
            &[],
            &other,
        );
        assert!(m.blocked_by_robot);
        assert!((m.pos.dist(other[0]) - 1.4).abs() < 1e-3, "{:?}", m.pos);
        // Glancing: keeps moving sideways.
        let m = solid_move(
            Vec2::new(3.6, 5.5),
            Vec2::new(0.1, 0.1),
            0.7,
            &arena(),
            &[],
            &other,
        );
        assert!(m.pos.dist(other[0]) >= 1.4 - 1e-6);
        assert!(m.pos.y > 5.5);
    }

    #[test]
    fn walls_and_obstacles_are_solid() {
        let m = solid_move(Vec2::new(0.8, 5.0), Vec2::new(-0.5, 0.0), 0.7, &arena(), &[], &[]);
        assert!(m.pos.x >= 0.7 - 1e-9 && !m.blocked_by_robot);
        let obs = [Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(2.0, 0.0),
                max: Vec2::new(3.0, 10.0),
            },
        }];
        let m = solid_move(Vec2::new(1.2, 5.0), Vec2::new(0.3, 0.0), 0.7, &arena(), &obs, &[]);
        assert!(m.pos.x <= 1.3 + 1e-9);
    }
}
