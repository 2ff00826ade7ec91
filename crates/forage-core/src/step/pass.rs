//! Phase 3: the per-robot pass, over contiguous blocks of robots (one per
//! thread): each robot senses, decides ([`super::decide`]) and, unless
//! another robot is within contact reach, moves ([`super::moves`]).

use super::decide::{decide_robot, Decide};
use super::moves::{move_free, Act};
use super::workers::{Shards, Workers};
use super::{block_size, contact_reach};
use crate::allocation::{self, Memory, Teammates};
use crate::geom::Vec2;
use crate::motion;
use crate::sensing::View;
use crate::sim::scratch::{Block, Intent};
use crate::sim::Simulation;
use crate::world::{Robot, World};

impl Simulation {
    /// For every robot: sense, fire at most one FSA transition, choose a
    /// task, sum the motor schemas, drive, and (unless another robot is
    /// within contact reach) move. Each robot reads only the snapshot and
    /// writes only itself, its intent and its entries of the next
    /// positions and parked flags, so blocks of robots run in parallel with
    /// identical results; a robot is touched once per step, on one core.
    pub(super) fn decide_and_move(&mut self, workers: Option<&Workers>) {
        let sc = &self.scenario;
        let World {
            robots,
            pucks,
            homes,
            obstacles,
            kinds,
            arena,
            fsa,
            ..
        } = &mut self.world;
        let mover = Act {
            dt: sc.dt,
            max_speed: sc.robots.body.max_speed,
            reach: contact_reach(sc),
            influence: motion::influence_radius(sc.robots.body.radius, &sc.motion),
            kinematics: sc.motion.kinematics,
            contacts: sc.physics.contacts,
            room: arena.shrink(sc.physics.wall_clearance),
            arena,
            obstacles: obstacles.as_slice(),
            robot_grid: &self.scratch.robot_grid,
            behaviours: &fsa.behaviours,
            all_contested: self.reference_contacts,
        };
        let ctx = Decide {
            view: View {
                now: self.time,
                kinds,
                homes,
                home_grid: &self.scratch.home_grid,
                max_home_radius: self.scratch.max_home_radius,
                rect_homes: self.scratch.rect_homes,
                obstacles: obstacles.as_slice(),
                pucks,
                puck_grid: &self.scratch.puck_grid,
                positions: &self.scratch.positions,
                body: &sc.robots.body,
                physics: &sc.physics,
                claims: sc.allocation.claims,
                switch: sc.robots.switch,
                free_by_kind: &self.scratch.free_by_kind,
                claimed: &self.scratch.claimed,
            },
            fsa,
            allocator: self.allocator.as_ref(),
            observes: self.allocator.observes(),
            joint: self.allocator.joint(),
            team: Teammates {
                grid: &self.scratch.robot_grid,
                positions: &self.scratch.positions,
                shown: &self.scratch.shown,
                shown_by_kind: &self.scratch.shown_by_kind,
                sensor_range: sc.robots.body.sensor_range,
                comm_range: allocation::comm_range(sc.allocation.claims),
            },
            robot_grid: &self.scratch.robot_grid,
            parked: &self.scratch.parked,
            arena,
            sc,
        };
        let n = robots.len();
        self.scratch.intents.resize(n, Intent::default());
        self.scratch.next_positions.resize(n, Vec2::ZERO);
        self.scratch.next_parked.resize(n, true);
        let threads = workers.map_or(1, Workers::threads);
        let size = block_size(n, threads);
        self.scratch.blocks.resize_with(threads, Block::default);
        type Part<'p> = (
            (
                ((&'p mut [Robot], &'p mut [Memory]), &'p mut [Intent]),
                (&'p mut [Vec2], &'p mut [bool]),
            ),
            &'p mut Block,
        );
        let work = |((((rs, ms), is), (ps, pk)), b): Part| {
            b.tasks.clear();
            b.contested.clear();
            b.bids.clear();
            b.events.clear();
            let mut counts = (0, 0);
            for ((((r, memory), intent), pos), parked) in rs
                .iter_mut()
                .zip(ms.iter_mut())
                .zip(is.iter_mut())
                .zip(ps.iter_mut())
                .zip(pk.iter_mut())
            {
                // Reset here, by the thread that owns the robot, so the
                // intent's cache line stays on that core.
                *intent = Intent::default();
                if r.alive {
                    let bids = b.bids.len();
                    decide_robot(
                        &ctx,
                        r,
                        memory,
                        intent,
                        &mut b.candidates,
                        &mut b.bids,
                        &mut b.events,
                    );
                    if intent.has_task() || b.bids.len() > bids {
                        b.tasks.push(r.id);
                    }
                }
                let (w, s) = move_free(&mover, r, intent, pos, parked);
                counts = (counts.0 + w, counts.1 + s);
                if intent.contested {
                    b.contested.push(r.id);
                }
            }
            b.counts = counts;
        };
        match workers {
            Some(workers) => {
                let robots = Shards::new(robots.as_mut_slice(), size);
                let memories = Shards::new(self.memories.as_mut_slice(), size);
                let intents = Shards::new(self.scratch.intents.as_mut_slice(), size);
                let positions = Shards::new(self.scratch.next_positions.as_mut_slice(), size);
                let parked = Shards::new(self.scratch.next_parked.as_mut_slice(), size);
                let blocks = Shards::new(&mut self.scratch.blocks, 1);
                // SAFETY: thread t takes chunk t of each, once.
                workers.run(&|t| unsafe {
                    work((
                        (
                            ((robots.chunk(t), memories.chunk(t)), intents.chunk(t)),
                            (positions.chunk(t), parked.chunk(t)),
                        ),
                        &mut blocks.chunk(t)[0],
                    ))
                });
            }
            None => work((
                (
                    (
                        (robots.as_mut_slice(), self.memories.as_mut_slice()),
                        self.scratch.intents.as_mut_slice(),
                    ),
                    (
                        self.scratch.next_positions.as_mut_slice(),
                        self.scratch.next_parked.as_mut_slice(),
                    ),
                ),
                &mut self.scratch.blocks[0],
            )),
        }
        let (working, stopped) = self
            .scratch
            .blocks
            .iter()
            .fold((0, 0), |a, b| (a.0 + b.counts.0, a.1 + b.counts.1));
        self.scratch.working = working;
        self.scratch.stopped = stopped;
    }
}
