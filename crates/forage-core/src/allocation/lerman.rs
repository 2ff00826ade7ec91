//! Lerman et al.'s (2006) adaptive switching from a window of observations.

use super::choice::{nearest, Allocator, Candidate, Chooser, Memory, Observation};
use super::observe::sightings;
use crate::id::{KindId, PuckId};
use crate::rng::RobotRng;
use crate::scenario::{LermanDecide, LermanParams};
use rand::RngExt;

/// Lerman, Jones, Galstyan & Mataric (2006): no claims, no messages. Each
/// robot forages one kind (its colour, which teammates can see), remembers
/// the kinds of the last h pucks and the last h teammates it encountered
/// (as `allocation.observe` counts them: [`super::observe::sightings`]),
/// and on each step with a new sighting considers the other kind k most
/// under-served in its window -- the largest d = m_k - n_k, m_k the
/// fraction of remembered pucks of kind k, n_k of remembered robots on it
/// -- and switches to it with probability f(d)
/// ([`LermanParams::switch_probability`]; by default f(d) = [d]+).
#[derive(Clone, Debug)]
pub struct Lerman(pub LermanParams);

impl Allocator for Lerman {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        match memory.kind {
            Some(k) => nearest(robot, candidates, |c| c.kind == k),
            None => nearest(robot, candidates, |_| true),
        }
    }

    fn observes(&self) -> bool {
        true
    }

    fn shows_kind(&self) -> bool {
        true
    }

    fn observe(&self, m: &mut Memory, obs: &Observation, rng: &mut RobotRng) -> u64 {
        let h = self.0.history;
        if m.kind.is_none_or(|k| !(obs.may_take)(k)) {
            // Start on (or fall back to) a kind it may take, spread by id.
            m.kind = (0..obs.kinds)
                .map(|i| KindId::new((obs.robot.index() + i) % obs.kinds))
                .find(|&k| (obs.may_take)(k));
        }
        let seen = sightings(m, obs, self.0.observe_s, rng);
        let pucks = seen.pucks.iter().map(|&k| (k, true));
        let sighted = pucks.chain(seen.robots.iter().map(|&k| (k, false)));
        match self.0.decide {
            LermanDecide::Sighting => {
                for (k, puck) in sighted {
                    remember(m, k, puck, h);
                    self.consider(m, obs, rng);
                }
            }
            LermanDecide::Step => {
                let fresh = !seen.is_empty();
                for (k, puck) in sighted {
                    remember(m, k, puck, h);
                }
                if fresh {
                    self.consider(m, obs, rng);
                }
            }
        }
        0
    }
}

/// One sighting into its window: a puck's kind or a teammate's.
fn remember(m: &mut Memory, kind: KindId, puck: bool, h: usize) {
    if puck {
        m.pucks_seen.push(kind, h);
    } else {
        m.robots_seen.push(kind, h);
    }
}

impl Lerman {
    /// One decision: the other kind k it may take with the largest deficit
    /// d = m_k - n_k in its windows, switched to with probability f(d)
    /// (none before it has seen a puck).
    fn consider(&self, m: &mut Memory, obs: &Observation, rng: &mut RobotRng) {
        if m.pucks_seen.is_empty() {
            return;
        }
        let deficit = |k: KindId| m.pucks_seen.fraction(k) - m.robots_seen.fraction(k);
        let best = (0..obs.kinds)
            .map(KindId::new)
            .filter(|&k| Some(k) != m.kind && (obs.may_take)(k))
            .map(|k| (k, deficit(k)))
            .fold(None, |b: Option<(KindId, f64)>, (k, d)| match b {
                Some((_, bd)) if bd >= d => b,
                _ => Some((k, d)),
            });
        if let Some((k, d)) = best {
            let p = self.0.switch_probability(d);
            if p > 0.0 && rng.random::<f64>() < p {
                m.kind = Some(k);
            }
        }
    }
}
