//! Response thresholds per kind, fixed or adaptive.

use super::choice::{nearest, Allocator, Candidate, Chooser, Memory, Observation};
use crate::id::{KindId, PuckId};
use crate::rng::RobotRng;
use crate::scenario::ThresholdParams;
use rand::RngExt;

/// Response thresholds (Bonabeau, Theraulaz & Deneubourg 1996; Krieger &
/// Billeter 2000): each robot has a threshold theta per kind; the stimulus
/// s of a kind is the number of its free pucks the robot sees; each step it
/// engages a kind with probability s^2 / (s^2 + theta^2) and takes the
/// nearest puck of the kinds it engaged. Adaptive thresholds (Theraulaz,
/// Bonabeau & Deneubourg 1998) fall while it works on a kind and rise
/// otherwise.
#[derive(Clone, Debug)]
pub struct Threshold(pub ThresholdParams);

impl Threshold {
    fn init(&self, memory: &mut Memory, kinds: usize, rng: &mut RobotRng) {
        if memory.levels.len() < kinds {
            let p = &self.0;
            memory.levels = (0..kinds)
                .map(|_| p.theta * (1.0 + p.spread * (2.0 * rng.random::<f64>() - 1.0)))
                .collect();
        }
    }

    /// P(engage) for stimulus `s` and threshold `theta`.
    pub fn response(s: f64, theta: f64) -> f64 {
        let s2 = s * s;
        if s2 == 0.0 {
            0.0
        } else {
            s2 / (s2 + theta * theta)
        }
    }
}

impl Allocator for Threshold {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        rng: &mut RobotRng,
    ) -> Option<PuckId> {
        let kinds = candidates.iter().map(|c| c.kind.index() + 1).max()?;
        self.init(memory, kinds, rng);
        let mut stimulus = vec![0usize; kinds];
        for c in candidates {
            stimulus[c.kind.index()] += 1;
        }
        let engaged: Vec<bool> = stimulus
            .iter()
            .enumerate()
            .map(|(k, &s)| s > 0 && rng.random::<f64>() < Threshold::response(s as f64, memory.levels[k]))
            .collect();
        nearest(robot, candidates, |c| engaged[c.kind.index()])
    }

    fn observes(&self) -> bool {
        self.0.adaptive
    }

    fn observe(&self, memory: &mut Memory, obs: &Observation, rng: &mut RobotRng) -> u64 {
        self.init(memory, obs.kinds, rng);
        let p = &self.0;
        for (k, theta) in memory.levels.iter_mut().enumerate() {
            let d = match obs.working_on == Some(KindId::new(k)) {
                true => -p.learning,
                false => p.forgetting,
            };
            *theta = (*theta + d * obs.dt).clamp(p.min, p.max);
        }
        0
    }
}
