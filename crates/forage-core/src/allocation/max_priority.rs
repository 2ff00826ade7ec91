//! The dissertation's MaxPriority: the nearest candidate (rules I and II).

use super::choice::{nearest, Allocator, Candidate, Chooser, Memory};
use crate::id::PuckId;
use crate::rng::RobotRng;

/// The dissertation's `MaxPriority` (Algorithms 3.1 / 3.2): rule I, nearest
/// to the robot when it is away from home; rule II, nearest to the home when
/// it is at home.
#[derive(Clone, Copy, Debug, Default)]
pub struct MaxPriority;

impl Allocator for MaxPriority {
    fn choose(
        &self,
        robot: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        nearest(robot, candidates, |_| true)
    }
}
