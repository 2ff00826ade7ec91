//! What several phases compute alike, as of the start of the step: the
//! [`View`] a robot senses and the [`Teammates`] it sees and hears (each
//! built only here), the robots' blocks, and the reach within which two
//! robots' moves may touch.

use super::scratch::{HomeCache, RobotSnapshot, Shown};
use crate::allocation::{self, Teammates};
use crate::geom::Vec2;
use crate::grid::{Grid, ObstacleGrid};
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::robot::sensing::View;
use crate::scenario::Scenario;
use crate::world::Scene;

/// Steps between rebuilds of the puck grid when no event forced one.
pub(super) const PUCK_GRID_REFRESH: u64 = 64;

/// What a robot senses while deciding, as of the start of the step: the
/// one place a [`View`] is built: the pucks on the ground by position
/// with the largest puck radius, the obstacles by area, and `pool`, the free pucks per kind and
/// the (kind, claimant) of every claimed puck.
pub(super) fn view<'a>(
    now: f64,
    scene: Scene<'a>,
    homes: &'a HomeCache,
    (puck_grid, max_puck_radius): (&'a Grid<PuckId>, f64),
    obstacle_grid: &'a ObstacleGrid,
    positions: &'a IdVec<RobotId, Vec2>,
    sc: &'a Scenario,
    pool: (&'a [usize], &'a [(KindId, RobotId)]),
) -> View<'a> {
    View {
        now,
        kinds: scene.kinds,
        homes: scene.homes,
        home_grid: &homes.grid,
        max_home_radius: homes.max_radius,
        rect_homes: homes.rects,
        obstacles: scene.obstacles,
        obstacle_grid,
        pucks: scene.pucks,
        puck_grid,
        max_puck_radius,
        positions,
        body: &sc.robots.body,
        physics: &sc.physics,
        claims: sc.allocation.claims,
        switch: sc.robots.switch,
        free_by_kind: pool.0,
        claimed: pool.1,
    }
}

/// What a robot sees and hears of its teammates, as of the start of the
/// step: the one place [`Teammates`] are built.
pub(super) fn teammates<'a>(robots: &'a RobotSnapshot, shown: &'a Shown, sc: &Scenario) -> Teammates<'a> {
    Teammates {
        grid: &robots.grid,
        positions: &robots.positions,
        shown: &shown.kinds,
        shown_by_kind: &shown.by_kind,
        sensor_range: sc.robots.body.sensor_range,
        comm_range: allocation::comm_range(sc.allocation.claims),
    }
}

/// The robots are split into contiguous blocks of ids, one per thread, and
/// each robot is touched once per step, in its block's pass, so its state
/// stays in one core's cache (the same worker takes the same block step
/// after step within one `advance`).
pub(super) fn block_size(robots: usize, threads: usize) -> usize {
    robots.div_ceil(threads.max(1)).max(1)
}

/// Centre distance within which two robots' moves in one step may touch:
/// two radii plus both robots' longest step.
pub(super) fn contact_reach(sc: &Scenario) -> f64 {
    2.0 * sc.robots.body.radius + 2.0 * sc.robots.body.max_speed * sc.dt + 1e-6
}
