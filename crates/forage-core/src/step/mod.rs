//! The step pipeline: one step of every phase in order, each in its own
//! file, each a function whose arguments are what it reads (`&`) and
//! writes (`&mut`). Everything that reads other robots reads the snapshot
//! taken at the start of the step; everything that changes shared state
//! happens in "apply" and the contested moves, in robot-id order -- so
//! blocks of robots run in parallel with results identical for any thread
//! count.
//!
//! | phase | file | reads | writes |
//! |---|---|---|---|
//! | 1. scheduled events | [`events`] | clock, schedule | world, schedule, log, warnings, cache flags |
//! | 2. snapshot | [`snapshot`] | world, memories | robot snapshot, puck grid, pool counts, shown kinds; targets' copies, memories' length |
//! | 3. per-robot pass: sense, decide, drive, free moves | [`pass`] (+ [`decide`], [`moves`]) | snapshot | each robot itself, its memory, its intent and next position |
//! | 4. joint allocation | [`assign`] | bids, snapshot | the winners' targets, intents, message counts |
//! | 5. apply claims, grasps, deliveries; respawns | [`apply`] | intents | pucks, robots, pool counts, log |
//! | 6. contested moves | [`moves`] | intents, next positions | robots, snapshot positions |
//! | 7. end check, time series | [`end`] | pool counts, world | clock, series |
//!
//! [`Pipeline`] holds the caches and buffers ([`scratch`]) and runs the
//! phases over a [`Mission`].

// A phase's signature is its query -- every part of the mission and of the
// scratch it reads or writes -- so some take more than clippy's seven.
#![allow(clippy::too_many_arguments)]

mod apply;
mod assign;
mod decide;
mod end;
mod events;
mod moves;
mod pass;
pub(crate) mod scratch;
mod shared;
mod snapshot;
pub(crate) mod workers;

use crate::allocation::{self, Allocator};
use crate::geom::Vec2;
use crate::grid::{Grid, ObstacleGrid};
use crate::id::{IdVec, RobotId};
use crate::mission::Mission;
use scratch::StepScratch;
use shared::view;
use workers::Workers;

pub use moves::time_lost;

/// Robots below this count are decided on one thread: threads would cost more than they save.
pub const PARALLEL_MIN_ROBOTS: usize = 1024;

/// More threads than any machine this runs on has cores.
pub const MAX_THREADS: usize = 1024;

/// What steps a [`Mission`]: the caches and buffers of the phases, which
/// can always be rebuilt from the mission, and how many threads run the
/// parallel phases. After changing a mission's world between steps, call
/// [`Pipeline::touched`].
pub struct Pipeline {
    scratch: StepScratch,
    /// Threads for the parallel phases (1 = this thread only).
    threads: usize,
    /// Move every robot in the sequential contact pass (the reference
    /// algorithm the parallel pass must reproduce; for tests).
    reference_contacts: bool,
}

impl Pipeline {
    /// A pipeline for `mission`, every cache stale, one thread.
    pub fn new(mission: &Mission) -> Pipeline {
        Pipeline {
            scratch: StepScratch::new(&mission.scenario, &mission.world),
            threads: 1,
            reference_contacts: false,
        }
    }

    /// Run the parallel phases on `threads` threads (1 = this thread only).
    /// Results are identical for any count; teams under
    /// [`PARALLEL_MIN_ROBOTS`] always run on one thread.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), String> {
        if threads == 0 || threads > MAX_THREADS {
            return Err(format!("threads must be 1 to {MAX_THREADS}, not {threads}"));
        }
        self.threads = threads;
        Ok(())
    }

    /// Moves every robot one at a time in id order (the reference the
    /// parallel contact pass is tested against); slower, same results.
    pub(crate) fn set_reference_contacts(&mut self, on: bool) {
        self.reference_contacts = on;
    }

    /// The mission's world changed outside the step (a live change):
    /// robots and pucks are read afresh by the next step.
    pub fn touched(&mut self) {
        self.scratch.touched();
    }

    /// Steps `mission` until it ends or `max_steps` steps have run, with
    /// `allocator` deciding; returns how many ran. With threads, one team
    /// of worker threads serves every step of this call (see
    /// `step::workers`): advance many steps per call.
    pub fn advance(&mut self, mission: &mut Mission, allocator: &dyn Allocator, max_steps: u64) -> u64 {
        if self.threads > 1 && mission.world.robots.len() >= PARALLEL_MIN_ROBOTS && allocator.parallel() {
            Workers::with(self.threads, |workers| {
                self.steps_on(mission, allocator, max_steps, Some(workers))
            })
        } else {
            self.steps_on(mission, allocator, max_steps, None)
        }
    }

    /// One step of `mission` on this thread. Does nothing once it has ended.
    pub fn step(&mut self, mission: &mut Mission, allocator: &dyn Allocator) {
        self.step_on(mission, allocator, None);
    }

    fn steps_on(
        &mut self,
        mission: &mut Mission,
        allocator: &dyn Allocator,
        max_steps: u64,
        workers: Option<&Workers>,
    ) -> u64 {
        let mut done = 0;
        while done < max_steps && mission.clock.ended.is_none() {
            self.step_on(mission, allocator, workers);
            done += 1;
        }
        done
    }

    /// One step: the phases in order, each handed what it reads and writes.
    fn step_on(&mut self, mission: &mut Mission, allocator: &dyn Allocator, workers: Option<&Workers>) {
        let Mission {
            scenario,
            world,
            memories,
            clock,
            schedule,
            log,
            warnings,
            series,
        } = mission;
        if clock.ended.is_some() {
            return;
        }
        let s = &mut self.scratch;
        log.begin_step();
        events::fire_due(
            clock,
            scenario,
            schedule,
            world,
            log,
            warnings,
            &mut s.robots,
            &mut s.pucks,
        );
        snapshot::take(
            clock.step,
            scenario,
            world,
            memories,
            allocator,
            &mut s.robots,
            &mut s.pucks,
            &mut s.obstacles,
            &mut s.pool,
            &mut s.shown,
            workers,
        );
        pass::decide_and_move(
            clock.time,
            scenario,
            world,
            memories,
            allocator,
            self.reference_contacts,
            &s.robots,
            &s.homes,
            (&s.pucks.grid, s.pucks.max_radius),
            &s.obstacles.grid,
            &s.pool,
            &s.shown,
            &mut s.pass,
            workers,
        );
        if let Some(joint) = allocator.joint() {
            assign::assign_jointly(
                joint,
                scenario,
                &s.robots,
                &s.shown,
                &mut s.joint,
                &mut s.pass,
                &mut world.robots,
                &world.pucks,
            );
        }
        apply::apply(
            clock,
            scenario,
            &mut world.robots,
            &mut world.pucks,
            &world.homes,
            &s.pass,
            &s.robots.positions,
            &mut s.pool,
            &mut s.to_respawn,
            log,
        );
        if !s.to_respawn.is_empty() {
            apply::respawn_delivered(
                clock,
                scenario,
                world,
                schedule,
                &mut s.to_respawn,
                &mut s.pool,
                &mut s.pucks,
                &s.homes,
                log,
                warnings,
            );
        }
        moves::move_contested(
            scenario,
            world,
            &s.obstacles.grid,
            &mut s.robots,
            &mut s.pass,
            (&mut s.neighbours, &mut s.near),
        );
        clock.tick(scenario.dt);
        clock.ended = end::end_reason(clock, scenario, world, schedule, &s.pool, &s.pass);
        log.end_step();
        end::record(clock, world, memories, log, &s.pool, &s.pucks, series.as_mut());
    }

    /// What each robot perceives now, by robot id (see
    /// `Simulation::perceived`): builds its own puck grid and counts, so
    /// it is exact between steps too.
    pub fn perceived(&self, mission: &Mission) -> IdVec<RobotId, Vec<allocation::Candidate>> {
        let (w, sc) = (&mission.world, &mission.scenario);
        let cell = (sc.robots.body.sensor_range / 2.0)
            .max(1.0)
            .max((w.arena.width() * w.arena.height() / w.pucks.len().max(1) as f64).sqrt());
        let mut puck_grid = Grid::new(w.arena.width(), w.arena.height(), cell);
        puck_grid.rebuild(
            w.pucks
                .iter()
                .filter(|p| p.state.on_ground())
                .map(|p| (p.id, p.pos)),
        );
        let positions: IdVec<RobotId, Vec2> = w.robots.iter().map(|r| r.pos).collect();
        let mut free_by_kind = vec![0; w.kinds.len()];
        let mut claimed = Vec::new();
        for p in &w.pucks {
            match p.state {
                crate::world::PuckState::Free => free_by_kind[p.kind.index()] += 1,
                crate::world::PuckState::Claimed(r) => claimed.push((p.kind, r)),
                _ => {}
            }
        }
        // Built afresh: a live change may have added obstacles since the step.
        let obstacle_grid = ObstacleGrid::new(w.arena.width(), w.arena.height(), w.obstacles.as_slice());
        let view = view(
            mission.clock.time,
            w.scene(),
            &self.scratch.homes,
            (&puck_grid, w.pucks.iter().map(|p| p.radius).fold(0.0, f64::max)),
            &obstacle_grid,
            &positions,
            sc,
            (&free_by_kind, &claimed),
        );
        w.robots
            .iter()
            .map(|r| {
                let mut out = Vec::new();
                if r.alive {
                    view.candidates(r, &mut out);
                }
                out
            })
            .collect()
    }
}

#[cfg(test)]
mod tests;
