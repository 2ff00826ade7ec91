//! The centralised optimal assignment (Hungarian method), the upper reference.

use super::choice::{Awards, Bid, Joint, Teammates};
use crate::scenario::AuctionParams;

use super::assignment;
use super::bids::{award, award_messages, bid_messages, components, problem};

/// The centralised optimal assignment (Hungarian method) of visible free
/// pucks to idle robots, over the whole team at once whatever the claims
/// model: the instantaneous upper reference. Counted as the centralised
/// protocol that would run it: each bid one message up to the solver, each
/// award one message down to its robot (both counted on that robot).
#[derive(Clone, Debug)]
pub struct Optimal(pub AuctionParams);
impl Joint for Optimal {
    fn benefit(&self, distance: f64) -> f64 {
        self.0.value - self.0.distance_cost * distance
    }

    fn assign(&self, bids: &[Bid], _: &Teammates, out: &mut Awards) {
        let (mut persons, mut objects) = (Vec::new(), Vec::new());
        for group in components(bids) {
            let p = problem(&group, &mut persons, &mut objects);
            let first_award = out.awards.len();
            award(&assignment::hungarian(&p), &persons, &objects, out);
            bid_messages(&group, out);
            award_messages(first_award, out);
        }
    }
}
