//! A puck and where it is in its life.

use crate::geom::Vec2;
use crate::id::{HomeId, KindId, PuckId, RobotId};
use crate::scenario::Shape;

/// Where a puck is in its life. Exactly one at any time: the invariant
/// "no puck lost or duplicated" is this enum plus the robots agreeing with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PuckState {
    Free,
    Claimed(RobotId),
    Carried(RobotId),
    Delivered(HomeId),
}

impl PuckState {
    /// Lying in the arena (free or claimed), so it can be seen and grasped.
    pub fn on_ground(self) -> bool {
        matches!(self, PuckState::Free | PuckState::Claimed(_))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Puck {
    pub id: PuckId,
    pub kind: KindId,
    pub shape: Shape,
    pub size: f64,
    pub radius: f64,
    /// Where it lies; while carried, where it was picked up (see
    /// [`World::puck_position`]).
    pub pos: Vec2,
    pub state: PuckState,
    /// When the puck entered the mission (0, its event's time, or when it
    /// respawned).
    pub appeared_at: f64,
    /// Where it was placed from: an index into [`World::spawns`]. In a
    /// continuous mission a delivered puck comes back there.
    pub spawn: u32,
}
