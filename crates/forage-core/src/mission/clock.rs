//! The mission's clock: the steps run, the simulated time, and why the
//! mission ended, if it has.

use serde::Serialize;

// Why a mission ended (a doc comment would change the report's schema).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every puck delivered and every working robot stopped.
    AllDelivered,
    MaxTime,
    /// Every robot failed with pucks left.
    NoRobotLeft,
    /// Every working robot stopped, pucks are left that none of them may
    /// take, and no event is pending (e.g. `switch = "never"` after a
    /// specialist failed).
    Stalled,
}

impl EndReason {
    pub fn name(self) -> &'static str {
        match self {
            EndReason::AllDelivered => "all_delivered",
            EndReason::MaxTime => "max_time",
            EndReason::NoRobotLeft => "no_robot_left",
            EndReason::Stalled => "stalled",
        }
    }

    /// Whether the mission has ended for good: it ran out of time or of
    /// robots. One that delivered everything, or stalled, resumes when a
    /// live change gives it something to do.
    pub fn is_final(self) -> bool {
        matches!(self, EndReason::MaxTime | EndReason::NoRobotLeft)
    }
}

/// Where the mission is in time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clock {
    /// Steps run.
    pub step: u64,
    /// Simulated seconds elapsed: `step * dt`.
    pub time: f64,
    pub ended: Option<EndReason>,
}

impl Clock {
    /// Counts a step of `dt` seconds. The time is a product, never a
    /// running sum, so it does not drift with rounding.
    pub fn tick(&mut self, dt: f64) {
        self.step += 1;
        self.time = self.step as f64 * dt;
    }
}
