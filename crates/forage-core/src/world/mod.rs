//! The world: arena, obstacles, homes, pucks and robots, each a set indexed
//! by id. Building a world from a scenario places the random pucks and the
//! robots; nothing here steps time (see `sim`).

mod build;
mod checks;
mod home;
mod puck;
mod robot;

pub use build::{BuildError, OVERLAP_TOLERANCE};
pub use home::{describe, Home, HomeIndex};
pub use puck::{Puck, PuckState};
pub use robot::{Robot, RobotMetrics};

use crate::geom::{Obstacle, Rect, Region, Vec2};
use crate::id::{HomeId, IdVec, KindId, ObstacleId, PuckId, RobotId};
use crate::robot::fsa::CompiledFsa;

/// Everything that exists in the mission at one instant.
#[derive(Clone, Debug)]
pub struct World {
    pub arena: Rect,
    /// Tile 0's start point (the scenario's `arena.start`).
    pub start: Vec2,
    /// Every tile's start point: the home bases robots start and park around.
    pub bases: Vec<Vec2>,
    pub kinds: IdVec<KindId, String>,
    pub homes: IdVec<HomeId, Home>,
    pub obstacles: IdVec<ObstacleId, Obstacle>,
    pub pucks: IdVec<PuckId, Puck>,
    /// The regions pucks were placed in (a puck group's region, or a
    /// zero-radius disc at a fixed position), by [`Puck::spawn`].
    pub spawns: Vec<Region>,
    pub robots: IdVec<RobotId, Robot>,
    pub fsa: CompiledFsa,
}

/// What a robot senses of the world besides the other robots: the
/// world's parts a decision reads while the robots themselves are being
/// written.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    pub kinds: &'a IdVec<KindId, String>,
    pub homes: &'a IdVec<HomeId, Home>,
    pub obstacles: &'a [Obstacle],
    pub pucks: &'a IdVec<PuckId, Puck>,
}

impl World {
    /// Everything but the robots, as a robot senses it.
    pub fn scene(&self) -> Scene<'_> {
        Scene {
            kinds: &self.kinds,
            homes: &self.homes,
            obstacles: self.obstacles.as_slice(),
            pucks: &self.pucks,
        }
    }

    /// Counts of pucks by state: (free, claimed, carried, delivered).
    pub fn puck_counts(&self) -> (usize, usize, usize, usize) {
        let mut c = (0, 0, 0, 0);
        for p in &self.pucks {
            match p.state {
                PuckState::Free => c.0 += 1,
                PuckState::Claimed(_) => c.1 += 1,
                PuckState::Carried(_) => c.2 += 1,
                PuckState::Delivered(_) => c.3 += 1,
            }
        }
        c
    }

    /// Where puck `id` is now. A carried puck's stored `pos` is not updated
    /// while it is carried (the step loop would pay a cache miss per carrier
    /// per step); it rides at its carrier's gripper.
    pub fn puck_position(&self, id: PuckId) -> Vec2 {
        let p = &self.pucks[id];
        match p.state {
            PuckState::Carried(r) => self.robots[r].gripper_point(p.radius),
            _ => p.pos,
        }
    }
}
