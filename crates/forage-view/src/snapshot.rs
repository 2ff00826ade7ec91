//! Frames to draw: read from a replay, or sampled while running a scenario;
//! with the trails the page draws (each robot's last `TRAIL_SECONDS`).

use crate::draw::{self, Scene};
use crate::replay::{self, FrameState, Header, Replay};
use forage_core::Simulation;

pub struct Frames {
    pub header: Header,
    pub frames: Vec<FrameState>,
}

impl Frames {
    /// Every frame of a replay.
    pub fn from_replay(r: &Replay) -> Frames {
        let mut frames = Vec::new();
        let mut it = r.states();
        while let Some(s) = it.next_state() {
            frames.push(s.clone());
        }
        Frames {
            header: r.header.clone(),
            frames,
        }
    }

    /// Runs `sim` until `until` (or its end), sampling a frame every half
    /// second of simulated time and at the last step.
    pub fn run(sim: &mut Simulation, until: f64) -> Frames {
        let header = replay::header_of(sim);
        let every = ((0.5 / sim.scenario().dt).round() as u64).max(1);
        let mut frames = vec![replay::frame_of(sim)];
        while sim.ended().is_none() && sim.time() < until - 1e-9 {
            sim.step();
            if sim.steps().is_multiple_of(every) || sim.ended().is_some() || sim.time() >= until - 1e-9 {
                frames.push(replay::frame_of(sim));
            }
        }
        Frames { header, frames }
    }

    /// The last frame at or before `t`.
    pub fn index_at(&self, t: f64) -> usize {
        let dt = self.header.dt;
        self.frames
            .iter()
            .rposition(|f| f.step as f64 * dt <= t + 1e-9)
            .unwrap_or(0)
    }

    pub fn time(&self, i: usize) -> f64 {
        self.frames[i].step as f64 * self.header.dt
    }

    /// Each robot's positions over the last `TRAIL_SECONDS` up to frame `i`.
    pub fn trails(&self, i: usize) -> Vec<Vec<(f64, f64)>> {
        let t = self.time(i);
        let mut out = vec![Vec::new(); self.frames[i].robots.len()];
        for g in &self.frames[..=i] {
            if t - g.step as f64 * self.header.dt > draw::style::TRAIL_SECONDS + 1e-9 {
                continue;
            }
            for (k, r) in g.robots.iter().enumerate() {
                out[k].push((r.x as f64 * replay::QUANTUM, r.y as f64 * replay::QUANTUM));
            }
        }
        out
    }

    /// The scene of frame `i`, with trails.
    pub fn scene(&self, i: usize) -> Scene {
        draw::scene(&self.header, &self.frames[i], &self.trails(i))
    }

    /// A one-line description of frame `i` (the SVG's title).
    pub fn title(&self, i: usize) -> String {
        let f = &self.frames[i];
        format!(
            "{} (seed {}) at t = {:.1} s: {}/{} delivered",
            self.header.scenario,
            self.header.seed,
            self.time(i),
            f.delivered(),
            f.pucks.len()
        )
    }

    /// `n` scenes evenly spaced from the first frame to frame `last`.
    pub fn animation(&self, last: usize, n: usize) -> Vec<Scene> {
        let n = n.clamp(1, last + 1);
        (0..n)
            .map(|k| self.scene(if n == 1 { last } else { k * last / (n - 1) }))
            .collect()
    }
}
