//! The time series: the mission sampled every `output.every` simulated
//! seconds, for plotting the course of a run (deliveries, robots per FSA
//! state, pucks left, interference) rather than only its end.
//!
//! The recorder is cheap by construction: between samples a step costs one
//! comparison; a sample is one pass over the robots plus the deliveries
//! made since the last sample. It does no I/O: the CLI and the lab write
//! the samples out.

use super::log::Delivered;
use crate::allocation::Memory;
use crate::id::{IdVec, KindId, RobotId};
use crate::world::{PuckState, Robot, World};
use serde::Serialize;

/// The samples of one run, with the names their per-kind and per-state
/// counts are indexed by.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Series {
    /// The sampling interval in simulated seconds.
    pub every_s: f64,
    /// Puck kind names, the order of `delivered_by_kind` and `free_by_kind`.
    pub kinds: Vec<String>,
    /// FSA state names, the order of `robots_in_state`.
    pub states: Vec<String>,
    pub samples: Vec<Sample>,
}

/// The mission at one moment: the end of the step at `t_s`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Sample {
    pub t_s: f64,
    /// Deliveries so far (the delivery curve at `t_s`).
    pub delivered: usize,
    pub delivered_by_kind: Vec<usize>,
    /// Pucks lying in the arena unclaimed, by kind (the task pool).
    pub free_by_kind: Vec<usize>,
    /// Robots carrying a puck.
    pub carrying: usize,
    /// Working robots engaged in each kind ([`engaged_kind`]): n(t) of
    /// Lerman's analysis, by kind.
    pub engaged_by_kind: Vec<usize>,
    /// Working (not failed) robots in each FSA state.
    pub robots_in_state: Vec<usize>,
    pub failed_robots: usize,
    /// Interference so far: seconds spent avoiding or blocked by other
    /// robots, summed over robots (the report's `interference_s` at `t_s`).
    pub interference_s: f64,
}

/// The kind a robot is engaged in: the one its strategy holds (Lerman's
/// colour, ALLIANCE's active kind), else the kind of the puck it fetches
/// or carries; `None` for a robot with neither (searching under a strategy
/// that holds no kind).
pub fn engaged_kind(r: &Robot, memory: Option<&Memory>, world: &World) -> Option<KindId> {
    memory
        .and_then(|m| m.kind)
        .or_else(|| r.carrying.or(r.target).map(|p| world.pucks[p].kind))
}

/// Takes the samples as the step loop runs.
#[derive(Clone, Debug)]
pub struct Recorder {
    /// The next sampling time is `next * every`: a multiple, so sampling
    /// times do not drift with rounding.
    next: u64,
    /// Deliveries already counted into `delivered_by_kind`.
    seen: usize,
    delivered_by_kind: Vec<usize>,
    series: Series,
}

impl Recorder {
    /// A recorder sampling every `every` seconds (> 0), starting at t = 0.
    pub fn new(every: f64, world: &World) -> Recorder {
        Recorder {
            next: 0,
            seen: 0,
            delivered_by_kind: vec![0; world.kinds.len()],
            series: Series {
                every_s: every,
                kinds: world.kinds.to_vec(),
                states: world.fsa.state_names.clone(),
                samples: Vec::new(),
            },
        }
    }

    /// Whether the step that ended at `t` is due for a sample.
    #[inline]
    pub fn due(&self, t: f64) -> bool {
        t >= self.next as f64 * self.series.every_s - 1e-9
    }

    /// Records the mission at `t`. `free_by_kind` is the simulation's
    /// running count, or `None` when it is stale (before the first step,
    /// after an event) and the pucks must be counted. `memories` are the
    /// robots' allocation memories (empty before the first step).
    pub fn sample(
        &mut self,
        t: f64,
        world: &World,
        memories: &IdVec<RobotId, Memory>,
        deliveries: &[Delivered],
        free_by_kind: Option<&[usize]>,
    ) {
        for d in &deliveries[self.seen..] {
            self.delivered_by_kind[d.kind.index()] += 1;
        }
        self.seen = deliveries.len();
        let free = match free_by_kind {
            Some(f) => f.to_vec(),
            None => {
                let mut f = vec![0; world.kinds.len()];
                for p in world.pucks.iter().filter(|p| p.state == PuckState::Free) {
                    f[p.kind.index()] += 1;
                }
                f
            }
        };
        let mut in_state = vec![0; self.series.states.len()];
        let mut engaged = vec![0; world.kinds.len()];
        let (mut carrying, mut failed, mut interference) = (0, 0, 0.0);
        for r in &world.robots {
            if r.alive {
                in_state[r.state] += 1;
                if let Some(k) = engaged_kind(r, memories.get(r.id), world) {
                    engaged[k.index()] += 1;
                }
            } else {
                failed += 1;
            }
            carrying += r.carrying.is_some() as usize;
            interference += r.metrics.interference;
        }
        self.series.samples.push(Sample {
            t_s: t,
            delivered: deliveries.len(),
            delivered_by_kind: self.delivered_by_kind.clone(),
            free_by_kind: free,
            carrying,
            engaged_by_kind: engaged,
            robots_in_state: in_state,
            failed_robots: failed,
            interference_s: interference,
        });
        // The next multiple of `every` after `t` (an interval shorter than
        // a step gives one sample per step, never a backlog).
        while self.due(t) {
            self.next += 1;
        }
    }

    /// The time of the last sample, if any.
    pub fn last_t(&self) -> Option<f64> {
        self.series.samples.last().map(|s| s.t_s)
    }

    pub fn series(&self) -> &Series {
        &self.series
    }
}
