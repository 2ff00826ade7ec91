//! `[arena]`: the arena's size and the start point (the home base).

use super::checker::{pt, Checker, Ctx, Short};
use super::obstacles::obstacle_name;
use crate::file::ArenaFile;
use forage_core::geom::Obstacle;
use forage_core::scenario::{defaults, Arena};

pub(super) fn check(c: &mut Checker, a: Option<&ArenaFile>) -> Arena {
    let (w, h, s) = a.map_or((None, None, None), |a| (a.width, a.height, a.start));
    let width = c.positive("arena.width", w, defaults::ARENA.0);
    let height = c.positive("arena.height", h, defaults::ARENA.1);
    let start = s
        .and_then(|p| c.point("arena.start", p))
        .unwrap_or(defaults::START);
    Arena { width, height, start }
}

/// The start point has room for a robot: inside the arena and clear of
/// every obstacle by a robot's radius (checked once the robots' size and
/// the obstacles are known).
pub(super) fn check_start(c: &mut Checker, ctx: &Ctx, obstacles: &[(usize, Obstacle)]) {
    let Arena { width, height, start } = ctx.arena;
    let r = ctx.robot_radius;
    if !ctx.circle_inside(start, r) {
        c.err(
            "arena.start",
            format!(
                "start point {0} must be inside the {1} with room for a robot (radius {2}): x in [{2}, {3}], y in [{2}, {4}]",
                pt(start),
                ctx.size(),
                Short(r),
                Short(width - r),
                Short(height - r)
            ),
        );
    }
    for (i, o) in obstacles {
        if o.surface(start).0 < r {
            c.err(
                "arena.start",
                format!(
                    "start point {} is inside or within a robot radius of {}",
                    pt(start),
                    obstacle_name(*i, o)
                ),
            );
        }
    }
}
