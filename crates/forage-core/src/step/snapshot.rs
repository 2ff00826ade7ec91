//! Phase 2: positions, grids and the task-pool summary as of the start of
//! the step, read (never written) by the per-robot pass.

use super::scratch::{ObstacleCache, Pool, PuckCache, RobotSnapshot, Shown};
use super::shared::{block_size, PUCK_GRID_REFRESH};
use super::workers::{Scatter, Shards, Workers};
use crate::allocation::{self, Allocator, Memory};
use crate::geom::Vec2;
use crate::grid::{Grid, ObstacleGrid};
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::mission::respawn;
use crate::robot::fsa::{Behaviour, CompiledFsa};
use crate::scenario::{Claims, Scenario};
use crate::world::{Puck, PuckState, Robot, World};

/// Positions, grids and the task-pool summary as of the start of step
/// `step`: re-read what events touched, rebuild the robot grid (on the
/// team if there is one), the obstacle grid after events, and the puck
/// grid when due.
pub(super) fn take(
    step: u64,
    sc: &Scenario,
    world: &mut World,
    memories: &mut IdVec<RobotId, Memory>,
    allocator: &dyn Allocator,
    snap: &mut RobotSnapshot,
    pucks: &mut PuckCache,
    obstacles: &mut ObstacleCache,
    pool: &mut Pool,
    shown: &mut Shown,
    workers: Option<&Workers>,
) {
    read_robots(&world.robots, &world.fsa, snap);
    if obstacles.dirty || obstacles.grid.indexed() != world.obstacles.len() {
        let (w, h) = (world.arena.width(), world.arena.height());
        obstacles.grid = ObstacleGrid::beyond(w, h, world.obstacles.as_slice(), obstacles.few);
        obstacles.dirty = false;
    }
    match workers {
        Some(team) => rebuild_on(
            team,
            &mut snap.grid,
            &snap.positions,
            &mut snap.cells,
            &mut snap.cell_counts,
        ),
        None => snap.grid.rebuild(snap.positions.iter_ids().map(|(i, &p)| (i, p))),
    }
    index_pucks(step, &world.pucks, pucks);
    if pucks.dirty {
        recount(world, pool, pucks);
        // Events may have moved pucks (pushed out of a new obstacle).
        refresh_targets(&mut world.robots, &world.pucks);
        pucks.dirty = false;
    }
    memories.resize_with(world.robots.len(), Memory::default);
    if allocator.shows_kind() {
        gather_shown(&world.robots, &world.fsa, memories, shown);
    }
    gather_claims(&world.pucks, sc.allocation.claims, &mut pool.claimed);
}

/// The snapshot's positions and parked flags, read afresh from the robots
/// when events touched them (otherwise the move pass keeps both current).
fn read_robots(robots: &IdVec<RobotId, Robot>, fsa: &CompiledFsa, snap: &mut RobotSnapshot) {
    if snap.dirty || snap.positions.len() != robots.len() {
        snap.positions.clear();
        snap.positions.extend(robots.iter().map(|r| r.pos));
        snap.parked.clear();
        snap.parked.extend(
            robots
                .iter()
                .map(|r| !r.alive || fsa.behaviours[r.state] == Behaviour::Stop),
        );
        snap.dirty = false;
    }
}

/// Pucks on the ground move only through events; grasped and delivered
/// ones are filtered out at query time, so the grid is rebuilt only after
/// events, after respawns, and now and then to drop stale entries.
fn index_pucks(step: u64, pucks: &IdVec<PuckId, Puck>, cache: &mut PuckCache) {
    if cache.dirty || cache.stale || step.is_multiple_of(PUCK_GRID_REFRESH) {
        cache.grid.rebuild(
            pucks
                .iter()
                .filter(|p| p.state.on_ground())
                .map(|p| (p.id, p.pos)),
        );
        cache.end = pucks.next_id();
        cache.stale = false;
    }
}

/// The pool's counts from the pucks themselves (after events).
fn recount(world: &World, pool: &mut Pool, cache: &mut PuckCache) {
    pool.free_by_kind.iter_mut().for_each(|c| *c = 0);
    for p in world.pucks.iter().filter(|p| p.state == PuckState::Free) {
        pool.free_by_kind[p.kind.index()] += 1;
    }
    pool.in_play = respawn::in_play(&world.pucks, world.kinds.len());
    cache.max_radius = world.pucks.iter().map(|p| p.radius).fold(0.0, f64::max);
}

/// Every robot's copy of its target's position and radius, from the pucks.
fn refresh_targets(robots: &mut IdVec<RobotId, Robot>, pucks: &IdVec<PuckId, Puck>) {
    for r in robots.iter_mut() {
        if let Some(t) = r.target {
            r.target_disc = (pucks[t].pos, pucks[t].radius);
        }
    }
}

/// The kind each working robot shows (its memory's), and how many show each.
fn gather_shown(
    robots: &IdVec<RobotId, Robot>,
    fsa: &CompiledFsa,
    memories: &IdVec<RobotId, Memory>,
    shown: &mut Shown,
) {
    shown.kinds.clear();
    shown.by_kind.iter_mut().for_each(|c| *c = 0);
    for (r, m) in robots.iter().zip(memories) {
        match m
            .kind
            .filter(|_| r.alive && fsa.behaviours[r.state] != Behaviour::Stop)
        {
            Some(k) => {
                shown.kinds.push(k);
                shown.by_kind[k.index()] += 1;
            }
            None => {
                shown.kinds.push(allocation::SHOWS_NOTHING);
            }
        }
    }
}

/// (kind, claimant) of every claimed puck, for range-limited claims.
fn gather_claims(pucks: &IdVec<PuckId, Puck>, claims: Claims, claimed: &mut Vec<(KindId, RobotId)>) {
    claimed.clear();
    if let Claims::Range(_) = claims {
        claimed.extend(pucks.iter().filter_map(|p| match p.state {
            PuckState::Claimed(x) => Some((p.kind, x)),
            _ => None,
        }));
    }
}

/// `grid` from `positions`, as `Grid::rebuild` would build it,
/// by a counting sort split over the team: each thread finds its
/// robots' cells and counts them per cell; one pass over the cells turns
/// the counts into each thread's first slot per cell (thread 0's robots
/// first: lower ids, so each cell lists its robots in id order); each
/// thread then writes its robots into its slots.
fn rebuild_on(
    team: &Workers,
    grid: &mut Grid<RobotId>,
    positions: &IdVec<RobotId, Vec2>,
    robot_cells: &mut Vec<u32>,
    cell_counts: &mut Vec<Vec<u32>>,
) {
    let n = positions.len();
    let positions = positions.as_slice();
    let threads = team.threads();
    let size = block_size(n, threads);
    let cells = grid.cell_count();
    cell_counts.resize_with(threads, Vec::new);
    robot_cells.resize(n, 0);
    {
        let grid = &*grid;
        let robot_cells = Shards::new(robot_cells, size);
        let counts = Shards::new(cell_counts, 1);
        team.run(&|t| {
            // SAFETY: thread t takes chunk t of each, once.
            let (mine, count) = unsafe { (robot_cells.chunk(t), &mut counts.chunk(t)[0]) };
            count.clear();
            count.resize(cells, 0);
            let first = t * size;
            for (k, cell) in mine.iter_mut().enumerate() {
                *cell = grid.cell_index(positions[first + k]);
                count[*cell as usize] += 1;
            }
        });
    }
    let (start, ids, grid_positions) = grid.refill(n);
    let mut at = 0;
    for (c, s) in start.iter_mut().enumerate().take(cells) {
        *s = at;
        for count in cell_counts.iter_mut() {
            let k = count[c];
            count[c] = at;
            at += k;
        }
    }
    start[cells] = at;
    let (ids, grid_positions) = (Scatter::new(ids), Scatter::new(grid_positions));
    let robot_cells = &*robot_cells;
    let counts = Shards::new(cell_counts, 1);
    team.run(&|t| {
        // SAFETY: thread t takes its own counts once; the slots they
        // reserve are its own (the prefix pass above).
        let next = unsafe { &mut counts.chunk(t)[0] };
        let first = (t * size).min(n);
        for i in first..(first + size).min(n) {
            let slot = &mut next[robot_cells[i] as usize];
            unsafe {
                ids.write(*slot as usize, i as u32);
                grid_positions.write(*slot as usize, positions[i]);
            }
            *slot += 1;
        }
    });
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng;
    use rand::RngExt;

    /// The split rebuild lists every query's robots exactly as the
    /// sequential one does, in the same order, for any thread count --
    /// robots outside the arena and piled in one cell included.
    #[test]
    fn split_rebuild_equals_the_sequential_one() {
        let mut r = rng::stream(7, 0);
        for case in 0..20 {
            let n = [0, 1, 5, 100, 1000][case % 5];
            let positions: Vec<Vec2> = (0..n)
                .map(|k| match k % 7 {
                    0 => Vec2::new(3.0, 3.0),
                    1 => Vec2::new(-2.0, r.random_range(0.0..40.0)),
                    _ => Vec2::new(r.random_range(0.0..50.0), r.random_range(0.0..40.0)),
                })
                .collect();
            let positions: IdVec<RobotId, Vec2> = IdVec::from(positions);
            let mut want = Grid::new(50.0, 40.0, 2.5);
            want.rebuild(positions.iter_ids().map(|(i, &p)| (i, p)));
            for threads in 1..=3 {
                let mut got = Grid::new(50.0, 40.0, 2.5);
                let (mut cells, mut counts) = (Vec::new(), Vec::new());
                Workers::with(threads, |team| {
                    // Twice: the second rebuild reuses the buffers.
                    rebuild_on(team, &mut got, &positions, &mut cells, &mut counts);
                    rebuild_on(team, &mut got, &positions, &mut cells, &mut counts);
                });
                for _ in 0..50 {
                    let c = Vec2::new(r.random_range(-5.0..55.0), r.random_range(-5.0..45.0));
                    let radius = r.random_range(0.0..12.0);
                    let (mut a, mut b) = (Vec::new(), Vec::new());
                    want.for_each_within(c, radius, |i, p| a.push((i, p)));
                    got.for_each_within(c, radius, |i, p| b.push((i, p)));
                    assert_eq!(a, b, "{n} robots, {threads} threads");
                }
                assert_eq!(got.len(), n);
            }
        }
    }
}
