//! What a robot counts of what it sees, for the strategies that learn
//! from sightings: the fair model and the nearest-only one it replaced
//! (`allocation.observe`; docs/allocation.md, "What a robot observes").
//! One function for every strategy, and for an embedding program's own
//! allocator, so all count alike.

use super::choice::{Memory, Observation};
use crate::id::KindId;
use crate::rng::RobotRng;
use crate::scenario::{Expiry, Observe};
use rand::RngExt;

/// The new sightings of one step: the kinds of the pucks and of the
/// teammates counted, in random order (so a window shorter than one
/// step's sightings keeps a random sample of them, not the lowest ids).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sightings {
    pub pucks: Vec<KindId>,
    pub robots: Vec<KindId>,
}

impl Sightings {
    pub fn is_empty(&self) -> bool {
        self.pucks.is_empty() && self.robots.is_empty()
    }
}

/// Counts what the robot sees this step into `memory` and returns the new
/// sightings. `again_s` is the nearest-only model's re-count interval (the
/// same nearest puck or teammate counts again after it).
pub fn sightings(memory: &mut Memory, obs: &Observation, again_s: f64, rng: &mut RobotRng) -> Sightings {
    let s = match obs.observe {
        Observe::Fair => fair(memory, obs, rng),
        Observe::Nearest => nearest_only(memory, obs, again_s),
    };
    memory.sightings.0 += s.pucks.len() as u64;
    memory.sightings.1 += s.robots.len() as u64;
    s
}

/// Every distinct puck on the ground in view and every distinct teammate
/// in sensor range showing a kind, unless counted within its memory span
/// (`forget_s`, or with [`Expiry::Staggered`] `forget_s` plus an
/// exponential draw of that mean made when it was counted, in puck-id then
/// robot-id order).
fn fair(m: &mut Memory, obs: &Observation, rng: &mut RobotRng) -> Sightings {
    let now = obs.now;
    let fresh = |t: f64, span: f64| now - t < span - 1e-9;
    m.counted_pucks.retain(|&(_, t, span)| fresh(t, span));
    m.counted_robots.retain(|&(_, t, span)| fresh(t, span));
    let span = |rng: &mut RobotRng| match obs.expiry {
        Expiry::Fixed => obs.forget_s,
        // Inverse transform: 1 - u lies in (0, 1], so the span is finite.
        Expiry::Staggered => obs.forget_s * (1.0 - (1.0 - rng.random::<f64>()).ln()),
    };
    let mut out = Sightings::default();
    for c in obs.in_view {
        if let Err(i) = m.counted_pucks.binary_search_by_key(&c.puck, |e| e.0) {
            m.counted_pucks.insert(i, (c.puck, now, span(rng)));
            out.pucks.push(c.kind);
        }
    }
    let mut team = Vec::new();
    obs.team.shown_in_view(obs.robot, obs.pos, &mut team);
    for (j, k) in team {
        if let Err(i) = m.counted_robots.binary_search_by_key(&j, |e| e.0) {
            m.counted_robots.insert(i, (j, now, span(rng)));
            out.robots.push(k);
        }
    }
    shuffle(&mut out.pucks, rng);
    shuffle(&mut out.robots, rng);
    out
}

/// Fisher-Yates with the robot's own stream (no draw for 0 or 1 items).
fn shuffle(v: &mut [KindId], rng: &mut RobotRng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// The nearest candidate puck (so only while the robot looks for one) and
/// the nearest teammate showing a kind; a new one counts at once, the same
/// one again after `again_s`.
fn nearest_only(m: &mut Memory, obs: &Observation, again_s: f64) -> Sightings {
    let mut out = Sightings::default();
    if obs.now >= m.next_look - 1e-9 {
        m.next_look = obs.now + again_s;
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
            out.pucks.push(c.kind);
        }
    }
    if let Some((j, k)) = obs.team.nearest_shown(obs.robot, obs.pos) {
        if m.last_robot != Some(j) {
            m.last_robot = Some(j);
            out.robots.push(k);
        }
    }
    out
}
