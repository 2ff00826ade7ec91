//! A robot as the world holds it: body, controller state, allocation
//! state, its random stream and its running counters.

use crate::geom::{Region, Vec2};
use crate::id::{HomeId, KindId, PuckId, RobotId};
use crate::rng::{self};

#[derive(Clone, Debug)]
pub struct Robot {
    pub id: RobotId,
    pub pos: Vec2,
    /// The home base it parks at when done (its tile's start point).
    pub base: Vec2,
    /// The unit vector it faces (see [`Robot::heading`]). Kept as a vector:
    /// a holonomic robot faces where it drives, and normalising is far
    /// cheaper than the atan2 an angle would cost every step.
    pub facing: Vec2,
    pub radius: f64,
    /// The kind it specialises in; `None` = homogeneous (any kind).
    pub speciality: Option<KindId>,
    pub alive: bool,
    /// Current FSA state index and the time it was entered.
    pub state: usize,
    pub state_since: f64,
    pub target: Option<PuckId>,
    /// Where its target lies and the target's radius (meaningful while
    /// `target` is set): copied when the target is chosen, and after events
    /// that move pucks, so chasing it never reads the puck array.
    pub target_disc: (Vec2, f64),
    pub carrying: Option<PuckId>,
    /// The home it takes the carried puck to, once found.
    pub home_goal: Option<HomeId>,
    /// That home's region (homes never move), so heading there never
    /// reads the home array.
    pub home_area: Region,
    pub wander: Vec2,
    pub wander_left: u32,
    /// Whether its goal-seeking is getting anywhere.
    pub progress: crate::robot::motion::Progress,
    /// A puck it gave up on as unreachable, and until when it ignores it.
    pub ignoring: Option<(PuckId, f64)>,
    pub rng: rng::RobotRng,
    pub metrics: RobotMetrics,
    /// The velocity it would have driven this step with no other robot
    /// about (its behaviour plus wall and obstacle avoidance; zero when it
    /// does not move on purpose): interference is the shortfall of the
    /// step actually made against this one.
    pub free_velocity: Vec2,
}

impl Robot {
    /// The direction it faces, in radians from +x.
    pub fn heading(&self) -> f64 {
        self.facing.angle()
    }

    /// Credits the time since it entered its current state to that state;
    /// called when it leaves the state or fails.
    pub fn close_state(&mut self, now: f64) {
        self.metrics.time_in_state[self.state] += now - self.state_since;
        self.state_since = now;
    }

    /// Seconds spent in each FSA state up to `now`, the current state's
    /// open stretch included (a failed robot's stopped at its failure).
    pub fn time_in_state(&self, now: f64) -> Vec<f64> {
        let mut t = self.metrics.time_in_state.clone();
        if self.alive {
            t[self.state] += now - self.state_since;
        }
        t
    }

    /// Where a puck of `puck_radius` held in its gripper is: just in front of it.
    pub fn gripper_point(&self, puck_radius: f64) -> Vec2 {
        self.pos + self.facing * (self.radius + puck_radius)
    }
}

/// Running figures for one robot, updated by the step loop.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotMetrics {
    pub joined_at: f64,
    /// Time the robot last entered a Stop state; `None` while it works.
    pub stopped_at: Option<f64>,
    pub failed_at: Option<f64>,
    pub delivered: usize,
    pub distance: f64,
    /// Seconds spent in each FSA state, by state index, over the states it
    /// has left: the current one's time is added when it leaves it (or
    /// fails), so the step loop never touches this (see
    /// `Robot::time_in_state`).
    pub time_in_state: Vec<f64>,
    /// Robot-seconds lost to other robots: over the steps where another
    /// robot deflected or blocked it, the shortfall of the step's progress
    /// along the direction it would have driven alone, at full speed.
    pub interference: f64,
    /// Seconds spent with another robot within avoidance range or blocking
    /// it (Balch's proximity measure; forage's `interference` before 0.2).
    pub proximity: f64,
    /// Times the target puck was grasped by another robot first.
    pub conflicts: usize,
    pub claims: usize,
    /// Targets given up as unreachable.
    pub abandoned: usize,
    /// Messages its allocation strategy sent (bids, broadcasts).
    pub messages: u64,
}

impl RobotMetrics {
    pub fn new(states: usize, now: f64) -> Self {
        RobotMetrics {
            joined_at: now,
            stopped_at: None,
            failed_at: None,
            delivered: 0,
            distance: 0.0,
            time_in_state: vec![0.0; states],
            interference: 0.0,
            proximity: 0.0,
            conflicts: 0,
            claims: 0,
            abandoned: 0,
            messages: 0,
        }
    }
}
