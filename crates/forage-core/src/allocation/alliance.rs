//! Parker's ALLIANCE: motivations per kind, broadcasts, acquiescence.

use super::choice::{nearest, Allocator, Candidate, Chooser, Memory, Observation};
use crate::id::{KindId, PuckId};
use crate::rng::RobotRng;
use crate::scenario::AllianceParams;

/// Parker's ALLIANCE (1998): a motivation per kind grows with impatience --
/// fast while no teammate in communication range reports that kind, slow
/// while one does -- and resets when a teammate takes the kind on. At the
/// threshold the robot activates that kind (broadcasting it every
/// `broadcast_s`, one message each); it acquiesces (gives the kind up,
/// motivation reset) after `acquiescence_s` without a delivery.
#[derive(Clone, Debug)]
pub struct Alliance(pub AllianceParams);

impl Allocator for Alliance {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        let k = memory.kind?;
        nearest(robot, candidates, |c| c.kind == k)
    }

    fn observes(&self) -> bool {
        true
    }

    fn shows_kind(&self) -> bool {
        true
    }

    fn observe(&self, m: &mut Memory, obs: &Observation, _: &mut RobotRng) -> u64 {
        let p = &self.0;
        if m.levels.len() < obs.kinds {
            m.levels = vec![0.0; obs.kinds];
            m.flags = vec![false; obs.kinds];
        }
        if obs.delivered != m.delivered {
            m.delivered = obs.delivered;
            m.since = obs.now;
        }
        if let Some(k) = m.kind {
            let gave_up = obs.now - m.since >= p.acquiescence_s - 1e-9 && obs.working_on != Some(k);
            if gave_up || !(obs.may_take)(k) {
                m.levels[k.index()] = 0.0;
                m.kind = None;
            } else if obs.now >= m.next_message - 1e-9 && obs.team.comm_range > 0.0 {
                m.next_message = obs.now + p.broadcast_s;
                return 1;
            } else {
                return 0;
            }
        }
        let mut heard = std::mem::take(&mut m.flags);
        let before = heard.clone();
        obs.team.heard(obs.robot, obs.pos, None, &mut heard);
        for k in 0..obs.kinds {
            if !(obs.may_take)(KindId::new(k)) {
                continue;
            }
            m.levels[k] = match (heard[k], before[k]) {
                // A teammate has just taken it on.
                (true, false) => 0.0,
                (true, true) => m.levels[k] + p.slow_rate * obs.dt,
                (false, _) => m.levels[k] + p.fast_rate * obs.dt,
            };
        }
        m.flags = heard;
        let best = (0..obs.kinds)
            .map(KindId::new)
            .filter(|&k| (obs.may_take)(k) && m.levels[k.index()] >= p.threshold)
            .fold(None, |b: Option<KindId>, k| match b {
                Some(bk) if m.levels[bk.index()] >= m.levels[k.index()] => b,
                _ => Some(k),
            });
        if let Some(k) = best {
            m.kind = Some(k);
            m.since = obs.now;
            m.next_message = obs.now;
        }
        0
    }
}
