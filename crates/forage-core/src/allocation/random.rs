//! A uniformly random candidate.

use super::choice::{Allocator, Candidate, Chooser, Memory};
use crate::id::PuckId;
use crate::rng::RobotRng;
use rand::RngExt;

/// A uniformly random visible free task of an allowed kind.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomChoice;

impl Allocator for RandomChoice {
    fn choose(
        &self,
        _: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        rng: &mut RobotRng,
    ) -> Option<PuckId> {
        match candidates.len() {
            0 => None,
            n => Some(candidates[rng.random_range(0..n)].puck),
        }
    }
}
