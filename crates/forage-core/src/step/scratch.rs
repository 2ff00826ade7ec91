//! What the step pipeline keeps between and within steps that is not the
//! mission's state: spatial indexes, dense copies of positions, the
//! robots' intents, per-thread blocks, running counts and the flags that
//! say which of them events made stale. Everything here can be rebuilt
//! from the [`World`]; dropping it would change no result, only the speed.
//! It is grouped by what reads it, so that a phase's arguments name the
//! groups it uses.

use crate::allocation::{Awards, Bid, Candidate};
use crate::geom::{Region, Vec2};
use crate::grid::{Grid, NearObstacles, ObstacleGrid};
use crate::id::{HomeId, Id, IdVec, KindId, PuckId, RobotId};
use crate::mission::log::Event;
use crate::scenario::Scenario;
use crate::world::{HomeIndex, PuckState, World};
use std::marker::PhantomData;

/// An optional id in four bytes (`u32::MAX` = none), for [`Intent`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Slot<I>(u32, PhantomData<fn(I) -> I>);

impl<I: Id> Slot<I> {
    pub const NONE: Slot<I> = Slot(u32::MAX, PhantomData);

    #[inline]
    pub fn get(self) -> Option<I> {
        (self.0 != u32::MAX).then(|| I::new(self.0 as usize))
    }

    #[inline]
    pub fn is_some(self) -> bool {
        self.0 != u32::MAX
    }
}

impl<I: Id> From<Option<I>> for Slot<I> {
    #[inline]
    fn from(id: Option<I>) -> Slot<I> {
        // Ids are u32 (`crate::id`), and u32::MAX is never one: sets are
        // capped far below it.
        id.map_or(Slot::NONE, |i| Slot(i.index() as u32, PhantomData))
    }
}

/// What one robot asks `apply` for this step, decided from the snapshot:
/// 16 bytes, so the dense array written every step is a quarter of the
/// 64-byte records it replaced. What only the robot's own move reads
/// (its wish, what avoidance found) stays in the pass ([`Wish`]); a
/// contested robot takes it along in its block's list.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Intent {
    pub claim: Slot<PuckId>,
    pub release: Slot<PuckId>,
    pub grasp: Slot<PuckId>,
    pub deliver: Slot<HomeId>,
}

impl Intent {
    pub const NONE: Intent = Intent {
        claim: Slot::NONE,
        release: Slot::NONE,
        grasp: Slot::NONE,
        deliver: Slot::NONE,
    };

    /// Whether `apply` has anything to do for this robot.
    #[inline]
    pub fn has_task(&self) -> bool {
        self.claim.is_some() || self.release.is_some() || self.grasp.is_some() || self.deliver.is_some()
    }
}

/// What deciding a robot hands its own move this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Wish {
    /// The motor schemas' wish; after driving, the velocity driven.
    pub velocity: Vec2,
    /// Another robot was within avoidance range.
    pub near_robot: bool,
    /// The smallest squared centre distance to another robot that
    /// avoidance found within the influence radius (infinite if none; NaN
    /// if avoidance did not run), so the move need not search again.
    pub nearest_sq: f64,
}

impl Wish {
    pub const STILL: Wish = Wish {
        velocity: Vec2::ZERO,
        near_robot: false,
        nearest_sq: f64::NAN,
    };
}

/// A robot left for the sequential contested pass, with what its move needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Contested {
    pub robot: RobotId,
    /// The velocity driven.
    pub velocity: Vec2,
    pub near_robot: bool,
}

/// A block's scratch space and what its robots leave for the sequential
/// phases, in id order. Aligned to its own cache lines: the threads write
/// their blocks' vector lengths constantly, and two blocks sharing a line
/// would bounce it between the cores (false sharing).
#[derive(Default)]
#[repr(align(128))]
pub(crate) struct Block {
    pub candidates: Vec<Candidate>,
    /// Every puck a robot sees, for the fair observation model.
    pub in_view: Vec<Candidate>,
    /// Bids of this block's idle robots (joint strategies), in id order.
    pub bids: Vec<Bid>,
    /// Robots with claims, releases, grasps or deliveries for `apply`.
    pub tasks: Vec<RobotId>,
    /// Robots that must move in the sequential contested pass.
    pub contested: Vec<Contested>,
    /// What its robots' pass did that the event log tells (targets found
    /// taken, targets given up), in id order; `apply` publishes it.
    pub events: Vec<Event>,
    /// Its robots alive, and alive in a Stop state, after its pass.
    pub counts: (usize, usize),
    /// The obstacles near the robot being decided or moved.
    pub near: NearObstacles,
}

/// The homes, indexed once: they never move.
pub(crate) struct HomeCache {
    pub grid: Grid<HomeId>,
    pub index: HomeIndex,
    /// The largest distance from a home's centre to its edge.
    pub max_radius: f64,
    /// Some home is a rectangle.
    pub rects: bool,
}

impl HomeCache {
    pub fn new(world: &World) -> HomeCache {
        let mut grid = Grid::new(world.arena.width(), world.arena.height(), 8.0);
        grid.rebuild(world.homes.iter().map(|h| (h.id, h.pos)));
        HomeCache {
            grid,
            index: HomeIndex::new(world),
            max_radius: world.homes.iter().map(|h| h.region.extent()).fold(0.0, f64::max),
            rects: world
                .homes
                .iter()
                .any(|h| matches!(h.region, Region::Rect { .. })),
        }
    }
}

/// The robots as of the start of the step: what everything that reads
/// other robots reads.
pub(crate) struct RobotSnapshot {
    pub grid: Grid<RobotId>,
    pub positions: IdVec<RobotId, Vec2>,
    /// Which robots are parked (in a Stop state, or failed).
    pub parked: IdVec<RobotId, bool>,
    /// Each robot's cell in `grid` and each thread's robots per cell (the
    /// parallel rebuild's counting sort, see `step::snapshot`).
    pub cells: Vec<u32>,
    pub cell_counts: Vec<Vec<u32>>,
    /// Events or live changes touched the robots: `positions` and `parked`
    /// must be read afresh from them (otherwise the move pass keeps both
    /// current).
    pub dirty: bool,
}

/// The pucks on the ground by position.
pub(crate) struct PuckCache {
    pub grid: Grid<PuckId>,
    /// Events changed the pucks: rebuild the grid and recount the pool.
    pub dirty: bool,
    /// Respawns added pucks the grid does not hold yet: rebuild it.
    pub stale: bool,
    /// The first puck the grid does not hold (it was rebuilt before that
    /// puck appeared).
    pub end: PuckId,
    /// The largest puck radius in the mission.
    pub max_radius: f64,
}

/// The obstacles by area (they change only through events and live changes).
pub(crate) struct ObstacleCache {
    pub grid: ObstacleGrid,
    /// Events or live changes may have added obstacles: rebuild the grid.
    pub dirty: bool,
    /// The grid has cells beyond this many obstacles
    /// ([`crate::grid::FEW_OBSTACLES`]; tests set 0 and `usize::MAX`).
    pub few: usize,
}

/// The task pool's running counts.
pub(crate) struct Pool {
    /// Free pucks per kind (by kind index), kept up to date by `apply`
    /// (recounted after events).
    pub free_by_kind: Vec<usize>,
    /// Pucks in play (not delivered) per kind (recounted after events).
    pub in_play: Vec<usize>,
    /// Delivered pucks, kept up to date by `apply`.
    pub delivered: usize,
    /// (kind, claimant) of every claimed puck (range claims only).
    pub claimed: Vec<(KindId, RobotId)>,
}

/// The kind each robot shows (`allocation::SHOWS_NOTHING` if none) and how
/// many show each kind, as of the start of the step; gathered only for
/// strategies that read them.
pub(crate) struct Shown {
    pub kinds: IdVec<RobotId, KindId>,
    pub by_kind: Vec<usize>,
}

/// What the per-robot pass leaves for the sequential phases.
pub(crate) struct PassOut {
    pub intents: IdVec<RobotId, Intent>,
    /// Positions and parked flags being written by this step's moves
    /// (swapped with the snapshot's at its end).
    pub next_positions: IdVec<RobotId, Vec2>,
    pub next_parked: IdVec<RobotId, bool>,
    /// One per block of robots (see `step::shared::block_size`).
    pub blocks: Vec<Block>,
    /// Robots alive, and alive in a Stop state, as of the last move pass.
    pub working: usize,
    pub stopped: usize,
}

/// A joint strategy's bids and decision this step (reused).
#[derive(Default)]
pub(crate) struct JointScratch {
    pub bids: Vec<Bid>,
    pub awards: Awards,
}

/// The step pipeline's caches and buffers (see the module doc).
pub(crate) struct StepScratch {
    pub homes: HomeCache,
    pub robots: RobotSnapshot,
    pub pucks: PuckCache,
    pub obstacles: ObstacleCache,
    pub pool: Pool,
    pub shown: Shown,
    pub pass: PassOut,
    pub joint: JointScratch,
    /// The contested pass's neighbour positions (reused).
    pub neighbours: Vec<Vec2>,
    /// The obstacles near the contested robot being moved (reused).
    pub near: NearObstacles,
    /// Continuous missions: the pucks delivered this step, to respawn.
    pub to_respawn: Vec<PuckId>,
}

impl StepScratch {
    /// Empty buffers and every cache marked stale, for `world`.
    pub fn new(scenario: &Scenario, world: &World) -> StepScratch {
        let (w, h) = (world.arena.width(), world.arena.height());
        let body = &scenario.robots.body;
        let robot_cell = 2.0 * body.radius + scenario.motion.sphere_of_influence;
        let puck_cell = (body.sensor_range / 2.0).max(1.0);
        let kinds = scenario.kinds.len();
        StepScratch {
            homes: HomeCache::new(world),
            robots: RobotSnapshot {
                // About one robot per cell (smaller cells cost more to
                // rebuild than they save in queries, measured with
                // callgrind), and never smaller than avoidance's reach.
                grid: Grid::new(
                    w,
                    h,
                    robot_cell.max((w * h / world.robots.len().max(1) as f64).sqrt()),
                ),
                positions: IdVec::new(),
                parked: IdVec::new(),
                cells: Vec::new(),
                cell_counts: Vec::new(),
                dirty: true,
            },
            pucks: PuckCache {
                grid: Grid::new(
                    w,
                    h,
                    puck_cell.max((w * h / world.pucks.len().max(1) as f64).sqrt()),
                ),
                dirty: true,
                stale: false,
                end: PuckId(0),
                max_radius: 0.0,
            },
            obstacles: ObstacleCache {
                grid: ObstacleGrid::default(),
                dirty: true,
                few: crate::grid::FEW_OBSTACLES,
            },
            pool: Pool {
                free_by_kind: vec![0; kinds],
                in_play: vec![0; kinds],
                delivered: world
                    .pucks
                    .iter()
                    .filter(|p| matches!(p.state, PuckState::Delivered(_)))
                    .count(),
                claimed: Vec::new(),
            },
            shown: Shown {
                kinds: IdVec::new(),
                by_kind: vec![0; kinds],
            },
            pass: PassOut {
                intents: IdVec::new(),
                next_positions: IdVec::new(),
                next_parked: IdVec::new(),
                blocks: Vec::new(),
                working: 0,
                stopped: 0,
            },
            joint: JointScratch::default(),
            neighbours: Vec::new(),
            near: NearObstacles::default(),
            to_respawn: Vec::new(),
        }
    }

    /// Events or live changes touched the world: re-read robots and pucks.
    pub fn touched(&mut self) {
        self.pucks.dirty = true;
        self.robots.dirty = true;
        self.obstacles.dirty = true;
    }
}
