//! The centralised optimal assignment (Hungarian method), the upper reference.

use super::choice::{Awards, Bid, Joint, Teammates};
use crate::scenario::AuctionParams;

use super::assignment;
use super::bids::{award, components, problem};

/// The centralised optimal assignment (Hungarian method) of visible free
/// pucks to idle robots, over the whole team at once whatever the claims
/// model: the instantaneous upper reference, not a deployable scheme.
/// Sends no messages (it is an oracle).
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
            award(&assignment::hungarian(&p), &persons, &objects, out);
        }
    }
}
