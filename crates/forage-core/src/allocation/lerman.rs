//! Lerman et al.'s (2006) adaptive switching from a window of observations.

use super::choice::{nearest, Allocator, Candidate, Chooser, Memory, Observation};
use crate::id::{KindId, PuckId};
use crate::rng::RobotRng;
use crate::scenario::LermanParams;
use rand::RngExt;

/// Lerman, Jones, Galstyan & Mataric (2006): no claims, no messages. Each
/// robot forages one kind (its colour, which teammates can see), remembers
/// the kinds of the last h pucks and the last h teammates it encountered
/// (a new nearest one in view, or the same one again after `observe_s`),
/// and on each new observation considers the other kind k most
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
        let mut fresh = false;
        if obs.now >= m.next_look - 1e-9 {
            // Long enough: the same puck or teammate counts again.
            m.next_look = obs.now + self.0.observe_s;
            m.last_puck = None;
            m.last_robot = None;
        }
        let seen = obs.candidates.iter().min_by(|a, b| {
            a.pos
                .dist_sq(obs.pos)
                .total_cmp(&b.pos.dist_sq(obs.pos))
                .then(a.puck.cmp(&b.puck))
        });
        if let Some(c) = seen {
            if m.last_puck != Some(c.puck) {
                m.last_puck = Some(c.puck);
                m.pucks_seen.push(c.kind, h);
                fresh = true;
            }
        }
        if let Some((j, k)) = obs.team.nearest_shown(obs.robot, obs.pos) {
            if m.last_robot != Some(j) {
                m.last_robot = Some(j);
                m.robots_seen.push(k, h);
                fresh = true;
            }
        }
        if fresh && !m.pucks_seen.is_empty() {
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
        0
    }
}
