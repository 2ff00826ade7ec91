//! The step pipeline: one step of every phase in order, each in its own
//! file. Everything that reads other robots reads the snapshot taken at the
//! start of the step; everything that changes shared state happens in
//! "apply" and the contested moves, in robot-id order -- so blocks of
//! robots run in parallel with results identical for any thread count.
//!
//! | phase | file | reads | writes |
//! |---|---|---|---|
//! | scheduled events | [`events`] | schedule | world, scratch flags, warnings |
//! | snapshot | [`snapshot`] | world | scratch: positions, grids, counts |
//! | per-robot pass: sense, decide, drive, free moves | [`pass`] (+ [`decide`], [`moves`]) | snapshot | each robot itself, its intent and next position |
//! | joint allocation | [`assign`] | bids | targets, claims |
//! | apply claims, grasps, deliveries; respawns | [`apply`] | intents | pucks, robots, log |
//! | contested moves | [`moves`] | intents, next positions | robots, positions |
//! | end check, time series | [`end`] | counts, world | clock, series |

mod apply;
mod assign;
mod decide;
mod end;
mod events;
mod moves;
mod pass;
mod snapshot;
pub(crate) mod workers;

use crate::scenario::Scenario;
use crate::sim::Simulation;
use workers::Workers;

pub use moves::time_lost;

/// Steps between rebuilds of the puck grid when no event forced one.
const PUCK_GRID_REFRESH: u64 = 64;

/// Robots below this count are decided on one thread: threads would cost more than they save.
pub const PARALLEL_MIN_ROBOTS: usize = 1024;

impl Simulation {
    /// Runs up to `max_steps` steps on this thread, the parallel phases
    /// shared with `workers` if there is one.
    pub(crate) fn steps_here(&mut self, max_steps: u64, workers: Option<&Workers>) -> u64 {
        let mut done = 0;
        while done < max_steps && self.ended.is_none() {
            self.step_here(workers);
            done += 1;
        }
        done
    }

    fn step_here(&mut self, workers: Option<&Workers>) {
        if self.ended.is_some() {
            return;
        }
        self.log.begin_step();
        self.fire_events();
        self.snapshot(workers);
        self.decide_and_move(workers);
        self.assign_jointly();
        self.apply();
        self.move_contested();
        self.step += 1;
        self.time = self.step as f64 * self.scenario.dt;
        self.ended = self.end_reason();
        self.log.end_step();
        self.record();
    }
}

/// The robots are split into contiguous blocks of ids, one per thread, and
/// each robot is touched once per step, in its block's pass, so its state
/// stays in one core's cache (the same worker takes the same block step
/// after step within one `advance`).
pub(crate) fn block_size(robots: usize, threads: usize) -> usize {
    robots.div_ceil(threads.max(1)).max(1)
}

/// Centre distance within which two robots' moves in one step may touch:
/// two radii plus both robots' longest step.
pub(crate) fn contact_reach(sc: &Scenario) -> f64 {
    2.0 * sc.robots.body.radius + 2.0 * sc.robots.body.max_speed * sc.dt + 1e-6
}
