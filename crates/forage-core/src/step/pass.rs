//! Phase 3: the per-robot pass, over contiguous blocks of robots (one per
//! thread): each robot senses, decides ([`super::decide`]) and, unless
//! another robot is within contact reach, moves ([`super::moves`]).

use super::decide::{decide_robot, Decide};
use super::moves::{move_free, Act};
use super::scratch::{Block, Contested, HomeCache, Intent, PassOut, Pool, RobotSnapshot, Shown, Wish};
use super::shared::{block_size, contact_reach, teammates, view};
use super::workers::{Shards, Workers};
use crate::allocation::{Allocator, Memory};
use crate::geom::Vec2;
use crate::grid::{Grid, ObstacleGrid};
use crate::id::{IdVec, PuckId, RobotId};
use crate::robot::motion;
use crate::scenario::Scenario;
use crate::world::{Robot, Scene, World};

/// For every robot: sense, fire at most one FSA transition, choose a
/// task, sum the motor schemas, drive, and (unless another robot is
/// within contact reach) move. Each robot reads only the snapshot and
/// writes only itself, its memory, its intent and its entries of the next
/// positions and parked flags, so blocks of robots run in parallel with
/// identical results; a robot is touched once per step, on one core.
pub(super) fn decide_and_move(
    now: f64,
    sc: &Scenario,
    world: &mut World,
    memories: &mut IdVec<RobotId, Memory>,
    allocator: &dyn Allocator,
    all_contested: bool,
    snap: &RobotSnapshot,
    home_cache: &HomeCache,
    puck_grid: (&Grid<PuckId>, f64),
    obstacle_grid: &ObstacleGrid,
    pool: &Pool,
    shown: &Shown,
    out: &mut PassOut,
    workers: Option<&Workers>,
) {
    let World {
        robots,
        pucks,
        homes,
        obstacles,
        kinds,
        arena,
        fsa,
        ..
    } = world;
    let scene = Scene {
        kinds,
        homes,
        obstacles: obstacles.as_slice(),
        pucks,
    };
    let mover = Act {
        dt: sc.dt,
        max_speed: sc.robots.body.max_speed,
        reach: contact_reach(sc),
        influence: motion::influence_radius(sc.robots.body.radius, &sc.motion),
        kinematics: sc.motion.kinematics,
        contacts: sc.physics.contacts,
        room: arena.shrink(sc.physics.wall_clearance),
        arena,
        obstacles: scene.obstacles,
        obstacle_grid,
        robot_grid: &snap.grid,
        behaviours: &fsa.behaviours,
        all_contested,
    };
    let ctx = Decide {
        view: view(
            now,
            scene,
            home_cache,
            puck_grid,
            obstacle_grid,
            &snap.positions,
            sc,
            (&pool.free_by_kind, &pool.claimed),
        ),
        fsa,
        allocator,
        observes: allocator.observes(),
        joint: allocator.joint(),
        team: teammates(snap, shown, sc),
        robot_grid: &snap.grid,
        parked: &snap.parked,
        arena,
        sc,
    };
    let n = robots.len();
    out.intents.resize(n, Intent::NONE);
    out.next_positions.resize(n, Vec2::ZERO);
    out.next_parked.resize(n, true);
    let threads = workers.map_or(1, Workers::threads);
    let size = block_size(n, threads);
    out.blocks.resize_with(threads, Block::default);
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
            *intent = Intent::NONE;
            let mut wish = Wish::STILL;
            if r.alive {
                let bids = b.bids.len();
                wish = decide_robot(
                    &ctx,
                    r,
                    memory,
                    intent,
                    &mut b.candidates,
                    &mut b.in_view,
                    &mut b.bids,
                    &mut b.events,
                    &mut b.near,
                );
                if intent.has_task() || b.bids.len() > bids {
                    b.tasks.push(r.id);
                }
            }
            let (w, s, contested) = move_free(&mover, r, &mut wish, pos, parked, &mut b.near);
            counts = (counts.0 + w, counts.1 + s);
            if contested {
                b.contested.push(Contested {
                    robot: r.id,
                    velocity: wish.velocity,
                    near_robot: wish.near_robot,
                });
            }
        }
        b.counts = counts;
    };
    match workers {
        Some(workers) => {
            let robots = Shards::new(robots.as_mut_slice(), size);
            let memories = Shards::new(memories.as_mut_slice(), size);
            let intents = Shards::new(out.intents.as_mut_slice(), size);
            let positions = Shards::new(out.next_positions.as_mut_slice(), size);
            let parked = Shards::new(out.next_parked.as_mut_slice(), size);
            let blocks = Shards::new(&mut out.blocks, 1);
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
                    (robots.as_mut_slice(), memories.as_mut_slice()),
                    out.intents.as_mut_slice(),
                ),
                (out.next_positions.as_mut_slice(), out.next_parked.as_mut_slice()),
            ),
            &mut out.blocks[0],
        )),
    }
    let (working, stopped) = out
        .blocks
        .iter()
        .fold((0, 0), |a, b| (a.0 + b.counts.0, a.1 + b.counts.1));
    out.working = working;
    out.stopped = stopped;
}
