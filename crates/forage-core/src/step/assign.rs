//! Phase 4: a joint strategy (auctions, the optimal assignment) decides
//! for every robot that bid in the pass.

use super::scratch::{JointScratch, PassOut, RobotSnapshot, Shown};
use super::shared::teammates;
use crate::allocation::Joint;
use crate::id::{IdVec, PuckId, RobotId};
use crate::scenario::Scenario;
use crate::world::{Puck, Robot};

/// A joint strategy decides for every robot that bid this step (bids
/// gathered in robot-id order): the winners get their pucks as targets
/// and claim them in `apply`; they chase them from the next step. The
/// messages it took are counted to the robots that sent them.
pub(super) fn assign_jointly(
    joint: &dyn Joint,
    sc: &Scenario,
    snap: &RobotSnapshot,
    shown: &Shown,
    scratch: &mut JointScratch,
    pass: &mut PassOut,
    robots: &mut IdVec<RobotId, Robot>,
    pucks: &IdVec<PuckId, Puck>,
) {
    scratch.bids.clear();
    scratch
        .bids
        .extend(pass.blocks.iter().flat_map(|b| &b.bids).copied());
    if scratch.bids.is_empty() {
        return;
    }
    scratch.awards.awards.clear();
    scratch.awards.messages.clear();
    joint.assign(&scratch.bids, &teammates(snap, shown, sc), &mut scratch.awards);
    for &(i, p) in &scratch.awards.awards {
        robots[i].target = Some(p);
        robots[i].target_disc = (pucks[p].pos, pucks[p].radius);
        pass.intents[i].claim = Some(p).into();
    }
    for &(i, n) in &scratch.awards.messages {
        robots[i].metrics.messages += n;
    }
}
