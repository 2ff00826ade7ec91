//! Phase 2: positions, grids and the task-pool summary as of the start of
//! the step, read (never written) by the per-robot pass.

use super::workers::{Scatter, Shards, Workers};
use super::{block_size, PUCK_GRID_REFRESH};
use crate::allocation::{self, Memory};
use crate::fsa::Behaviour;
use crate::geom::Vec2;
use crate::grid::Grid;
use crate::id::{IdVec, RobotId};
use crate::respawn;
use crate::scenario::Claims;
use crate::sim::scratch::StepScratch;
use crate::sim::Simulation;
use crate::world::{PuckState, World};

impl Simulation {
    /// Positions, grids and the task-pool summary as of the start of the step.
    pub(super) fn snapshot(&mut self, workers: Option<&Workers>) {
        let w = &self.world;
        if self.scratch.robots_dirty || self.scratch.positions.len() != w.robots.len() {
            self.scratch.positions.clear();
            self.scratch.positions.extend(w.robots.iter().map(|r| r.pos));
            self.scratch.parked.clear();
            self.scratch.parked.extend(
                w.robots
                    .iter()
                    .map(|r| !r.alive || w.fsa.behaviours[r.state] == Behaviour::Stop),
            );
            self.scratch.robots_dirty = false;
        }
        match workers {
            Some(team) => self.scratch.rebuild_robot_grid(team),
            None => self
                .scratch
                .robot_grid
                .rebuild(self.scratch.positions.iter_ids().map(|(i, &p)| (i, p))),
        }
        // Pucks on the ground move only through events; grasped and delivered
        // ones are filtered out at query time, so the grid is rebuilt only
        // after events and now and then to drop stale entries.
        if self.scratch.pucks_dirty
            || self.scratch.puck_grid_stale
            || self.step.is_multiple_of(PUCK_GRID_REFRESH)
        {
            self.scratch.puck_grid.rebuild(
                w.pucks
                    .iter()
                    .filter(|p| p.state.on_ground())
                    .map(|p| (p.id, p.pos)),
            );
            self.scratch.puck_grid_end = w.pucks.next_id();
            self.scratch.puck_grid_stale = false;
        }
        if self.scratch.pucks_dirty {
            self.scratch.free_by_kind.iter_mut().for_each(|c| *c = 0);
            for p in w.pucks.iter().filter(|p| p.state == PuckState::Free) {
                self.scratch.free_by_kind[p.kind.index()] += 1;
            }
            self.scratch.in_play = respawn::in_play(&w.pucks, w.kinds.len());
            self.scratch.max_puck_radius = w.pucks.iter().map(|p| p.radius).fold(0.0, f64::max);
            // Events may have moved pucks (pushed out of a new obstacle).
            let World { robots, pucks, .. } = &mut self.world;
            for r in robots.iter_mut() {
                if let Some(t) = r.target {
                    r.target_disc = (pucks[t].pos, pucks[t].radius);
                }
            }
            self.scratch.pucks_dirty = false;
        }
        let w = &self.world;
        self.memories.resize_with(w.robots.len(), Memory::default);
        if self.allocator.shows_kind() {
            self.scratch.shown.clear();
            self.scratch.shown_by_kind.iter_mut().for_each(|c| *c = 0);
            for (r, m) in w.robots.iter().zip(&self.memories) {
                match m
                    .kind
                    .filter(|_| r.alive && w.fsa.behaviours[r.state] != Behaviour::Stop)
                {
                    Some(k) => {
                        self.scratch.shown.push(k);
                        self.scratch.shown_by_kind[k.index()] += 1;
                    }
                    None => {
                        self.scratch.shown.push(allocation::SHOWS_NOTHING);
                    }
                }
            }
        }
        self.scratch.claimed.clear();
        if let Claims::Range(_) = self.scenario.allocation.claims {
            self.scratch
                .claimed
                .extend(w.pucks.iter().filter_map(|p| match p.state {
                    PuckState::Claimed(x) => Some((p.kind, x)),
                    _ => None,
                }));
        }
    }
}

impl StepScratch {
    /// The robot grid, rebuilt by the team (see [`rebuild_on`]).
    fn rebuild_robot_grid(&mut self, team: &Workers) {
        rebuild_on(
            team,
            &mut self.robot_grid,
            &self.positions,
            &mut self.robot_cells,
            &mut self.cell_counts,
        );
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
