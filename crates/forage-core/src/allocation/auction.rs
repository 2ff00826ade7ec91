//! Market allocation: greedy or Bertsekas auctions within groups that hear each other.

use super::bids::{award_messages, bid_messages, components};
use super::choice::{Awards, Bid, Joint, Teammates};
use crate::scenario::{AuctionKind, AuctionParams};

use super::assignment;
use super::bids::{award, groups, problem};

/// Market allocation (Gerkey & Mataric 2002, 2004): each idle robot bids
/// value - distance_cost * distance for every puck it sees; within each
/// group of robots that can hear each other (claims range, relayed), a
/// sequential greedy auction or Bertsekas's auction assigns them. Re-run
/// every step over the robots still idle, so it reacts within a step to
/// pucks appearing, being taken, or returning from a failed robot.
#[derive(Clone, Debug)]
pub struct Auction(pub AuctionParams);
impl Joint for Auction {
    fn benefit(&self, distance: f64) -> f64 {
        self.0.value - self.0.distance_cost * distance
    }

    fn assign(&self, bids: &[Bid], team: &Teammates, out: &mut Awards) {
        let (mut persons, mut objects) = (Vec::new(), Vec::new());
        for group in groups(bids, team).iter().flat_map(|g| components(g)) {
            let p = problem(&group, &mut persons, &mut objects);
            let first_award = out.awards.len();
            match self.0.kind {
                AuctionKind::Greedy => {
                    award(&assignment::greedy(&p), &persons, &objects, out);
                    bid_messages(&group, out);
                }
                AuctionKind::Bertsekas => {
                    let (sol, rounds) = assignment::bertsekas(&p, self.0.epsilon);
                    award(&sol, &persons, &objects, out);
                    out.messages
                        .extend(persons.iter().zip(rounds).map(|(&r, n)| (r, n)));
                }
            }
            award_messages(first_award, out);
        }
    }
}
