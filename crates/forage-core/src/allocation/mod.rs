//! Task allocation: which of the pucks a robot senses it takes on.
//!
//! The step loop hands an [`Allocator`] what one robot perceives -- the
//! candidate pucks (already filtered by what it may take and by the claims
//! it can see), its position, its own [`Memory`] -- and, for strategies that
//! use them, what it sees and hears of its teammates ([`Teammates`]). An
//! *individual* strategy answers in [`Allocator::choose`], on the robot's
//! own thread; a *joint* one (auctions, the optimal assignment) collects
//! every idle robot's bids and decides for all of them once per step in
//! [`Joint::assign`]. Claims themselves -- the task pool N and who sees
//! what -- are the step loop's, set by `Claims`. docs/allocation.md
//! describes every strategy and how to add one.

mod alliance;
pub mod assignment;
mod auction;
mod bids;
mod choice;
mod lerman;
mod max_priority;
pub mod observe;
mod optimal;
mod random;
#[cfg(test)]
mod tests;
mod threshold;

pub use alliance::Alliance;
pub use auction::Auction;
pub use choice::{
    nearest, Allocator, Awards, Bid, Candidate, Chooser, Joint, Memory, Observation, Teammates, Window,
    SHOWS_NOTHING,
};
pub use lerman::Lerman;
pub use max_priority::MaxPriority;
pub use optimal::Optimal;
pub use random::RandomChoice;
pub use threshold::Threshold;

use crate::id::PuckId;
use crate::rng::RobotRng;
use crate::scenario::{AllocationSpec, Claims, Strategy};

/// The joint strategies' per-robot side, one impl for both: idle robots
/// bid and [`Joint::assign`] decides for them. The step loop never calls
/// `choose` for a joint strategy; it answers the nearest candidate to a
/// caller that asks one robot alone.
macro_rules! joint_allocator {
    ($($t:ty),*) => {$(
        impl Allocator for $t {
            fn choose(
                &self,
                robot: &Chooser,
                _: &mut Memory,
                candidates: &[Candidate],
                _: &mut RobotRng,
            ) -> Option<PuckId> {
                nearest(robot, candidates, |_| true)
            }
            fn joint(&self) -> Option<&dyn Joint> {
                Some(self)
            }
        }
    )*};
}
joint_allocator!(Auction, Optimal);

/// The allocator a scenario's allocation section selects; `None` for a
/// strategy the embedding program supplies ([`Strategy::Python`]).
pub fn allocator(spec: &AllocationSpec) -> Option<Box<dyn Allocator>> {
    Some(match spec.strategy {
        Strategy::MaxPriority => Box::new(MaxPriority),
        Strategy::Random => Box::new(RandomChoice),
        Strategy::Threshold => Box::new(Threshold(spec.threshold.clone())),
        Strategy::Lerman => Box::new(Lerman(spec.lerman.clone())),
        Strategy::Alliance => Box::new(Alliance(spec.alliance.clone())),
        Strategy::Auction => Box::new(Auction(spec.auction.clone())),
        Strategy::Optimal => Box::new(Optimal(spec.auction.clone())),
        Strategy::Python => return None,
    })
}

/// How far a strategy's messages reach under a claims model.
pub fn comm_range(claims: Claims) -> f64 {
    match claims {
        Claims::Global => f64::INFINITY,
        Claims::Range(r) => r,
        Claims::None => 0.0,
    }
}
