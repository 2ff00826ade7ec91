//! Task allocation: which of the pucks a robot senses it takes on.
//!
//! The step loop hands an [`Allocator`] the robot's situation and the
//! candidate pucks (already filtered by what it may take and by the claims it
//! can see); the allocator returns one. Claims themselves -- the task pool
//! N and who sees what -- are the step loop's, set by `Claims`.

use crate::geom::Vec2;
use crate::scenario::Strategy;
use crate::world::PuckId;

/// A puck the robot may take, as it perceives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub puck: PuckId,
    pub pos: Vec2,
}

/// Where the robot is when it chooses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chooser {
    pub pos: Vec2,
    /// The home it is at, if any (it has usually just delivered there).
    pub at_home: Option<Vec2>,
}

/// A task-allocation strategy. Implementations must be deterministic given
/// their inputs (candidates arrive in a fixed order) and break ties by
/// the lower puck id, so results never depend on iteration accidents.
pub trait Allocator: Send + Sync {
    fn choose(&self, robot: &Chooser, candidates: &[Candidate]) -> Option<PuckId>;
}

/// The dissertation's `MaxPriority` (Algorithms 3.1 / 3.2): rule I, nearest
/// to the robot when it is away from home; rule II, nearest to the home when
/// it is at home.
#[derive(Clone, Copy, Debug, Default)]
pub struct MaxPriority;

impl Allocator for MaxPriority {
    fn choose(&self, robot: &Chooser, candidates: &[Candidate]) -> Option<PuckId> {
        let reference = robot.at_home.unwrap_or(robot.pos);
        candidates
            .iter()
            .min_by(|a, b| {
                a.pos
                    .dist_sq(reference)
                    .total_cmp(&b.pos.dist_sq(reference))
                    .then(a.puck.cmp(&b.puck))
            })
            .map(|c| c.puck)
    }
}

/// The allocator a scenario's strategy names.
pub fn allocator(strategy: Strategy) -> Box<dyn Allocator> {
    match strategy {
        Strategy::MaxPriority => Box::new(MaxPriority),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(puck: PuckId, x: f64, y: f64) -> Candidate {
        Candidate {
            puck,
            pos: Vec2::new(x, y),
        }
    }

    #[test]
    fn rule_one_nearest_to_robot_away_from_home() {
        // Robot at (10, 10); home at (0, 0). Puck 1 is nearest the robot,
        // puck 0 nearest the home.
        let cands = [c(0, 2.0, 2.0), c(1, 11.0, 10.5), c(2, 14.0, 14.0)];
        let away = Chooser {
            pos: Vec2::new(10.0, 10.0),
            at_home: None,
        };
        assert_eq!(MaxPriority.choose(&away, &cands), Some(1));
    }

    #[test]
    fn rule_two_nearest_to_home_when_at_home() {
        // Same pucks, robot standing in the home at (0, 0) but slightly
        // off-centre towards puck 1: rule II measures from the home centre.
        let cands = [c(0, 3.0, 1.0), c(1, 0.5, 3.5), c(2, 14.0, 14.0)];
        // |(3,1)| = 3.162, |(0.5,3.5)| = 3.536 from the home centre;
        // from the robot at (0.4, 1.0): 2.6 vs 2.51 -> rule I would pick 1.
        let robot = Chooser {
            pos: Vec2::new(0.4, 1.0),
            at_home: None,
        };
        assert_eq!(MaxPriority.choose(&robot, &cands), Some(1));
        let at_home = Chooser {
            pos: Vec2::new(0.4, 1.0),
            at_home: Some(Vec2::ZERO),
        };
        assert_eq!(MaxPriority.choose(&at_home, &cands), Some(0));
    }

    #[test]
    fn ties_go_to_the_lower_id_and_empty_gives_none() {
        let cands = [c(5, 1.0, 0.0), c(3, -1.0, 0.0)];
        let r = Chooser {
            pos: Vec2::ZERO,
            at_home: None,
        };
        assert_eq!(MaxPriority.choose(&r, &cands), Some(3));
        assert_eq!(MaxPriority.choose(&r, &[]), None);
    }
}
