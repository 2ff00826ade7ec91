//! Every default of the scenario format in one place, in the order of
//! docs/scenario-format.md's sections. A field left out of a scenario file
//! takes its value from here (forage-scenario's validator reads nothing
//! else), and tests and tools that build a [`Scenario`] by hand start from
//! the same values. `forage-scenario/tests/docs.rs` checks that the
//! document's stated defaults behave as these do.
//!
//! Values that stand in for a field already reported as an error are not
//! defaults and are not listed here.

use super::*;
use crate::robot::fsa::StopRule;

// --- top level ----------------------------------------------------------

/// `seed`.
pub const SEED: u64 = 1;
/// `dt`, simulated seconds per step.
pub const DT: f64 = 0.1;
/// `max_time`, s: MissionLab's "mission expiration time".
pub const MAX_TIME: f64 = 3600.0;
/// `mission`: the dissertation's missions, every puck foraged once.
pub const MISSION: MissionMode = MissionMode::Complete;

/// `pickup`: grasped pucks are carried home.
pub const PICKUP: Pickup = Pickup::Carry;
/// `profile`: `"forage"` (not `"missionlab"`).
pub const MISSIONLAB_PROFILE: bool = false;
/// `name` when the scenario has no name and no file name to take it from.
pub const NAME: &str = "scenario";

// --- [arena] --------------------------------------------------------------

/// `arena.width`, `arena.height`: Table 4.1's 31 x 30 m.
pub const ARENA: (f64, f64) = (31.0, 30.0);
/// `arena.start` (Table 4.1).
pub const START: Vec2 = Vec2::new(2.5, 3.0);

// --- [physics] ------------------------------------------------------------

/// forage's own physics (`profile = "forage"`).
pub fn physics() -> Physics {
    Physics {
        contacts: Contacts::Solid,
        near_test: NearTest::Gripper,
        reach: 0.1,
        wall_clearance: 0.0,
        occlusion: true,
        base_radius: 3.0,
    }
}

/// MissionLab 7.0's choices (`profile = "missionlab"`).
pub fn physics_missionlab() -> Physics {
    Physics {
        contacts: Contacts::None,
        near_test: NearTest::Edge,
        reach: 0.1,
        wall_clearance: 0.5,
        occlusion: true,
        base_radius: 3.0,
    }
}

// --- [motion] -------------------------------------------------------------

/// Wander persistence is 100 steps = 10 s: MissionLab's NOISE persistence
/// of 10 counts cycles, and one MissionLab cycle moves velocity x 1.0 s.
/// At 10 steps (1 s) a wandering robot diffuses so slowly that the last
/// pucks of E1 are often not found within an hour.
pub fn motion() -> MotionParams {
    MotionParams {
        kinematics: Kinematics::Holonomic,
        goal_gain: 1.0,
        avoid_gain: 1.0,
        sphere_of_influence: 2.0,
        safety_margin: 0.3,
        wander_gain: 0.8,
        wander_persistence: 100,
        avoid_robots: true,
    }
}

/// MissionLab 7.0's `[motion]` (`profile = "missionlab"`): MoveTo's
/// avoidance reads walls and static obstacles, not other robots.
pub fn motion_missionlab() -> MotionParams {
    MotionParams {
        avoid_robots: false,
        ..motion()
    }
}

// --- [[kinds]] ------------------------------------------------------------

/// Built-in palette: a kind named after one of these colours gets it; other
/// kinds take the palette entries in order of their index.
pub const PALETTE: [(&str, &str); 10] = [
    ("red", "#d62728"),
    ("green", "#2ca02c"),
    ("blue", "#1f77b4"),
    ("orange", "#ff7f0e"),
    ("purple", "#9467bd"),
    ("brown", "#8c564b"),
    ("pink", "#e377c2"),
    ("grey", "#7f7f7f"),
    ("olive", "#bcbd22"),
    ("cyan", "#17becf"),
];

/// `kinds[index].colour` of a kind called `name`.
pub fn kind_colour(name: &str, index: usize) -> &'static str {
    PALETTE
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, col)| *col)
        .unwrap_or(PALETTE[index % PALETTE.len()].1)
}

// --- [[homes]] ------------------------------------------------------------

/// `homes[index].name`.
pub fn home_name(index: usize) -> String {
    format!("home-{index}")
}
/// `homes[i].radius` of a disc home (Table 4.1).
pub const HOME_RADIUS: f64 = 1.5;

// --- [[pucks]] ------------------------------------------------------------

/// `pucks[i].shape`.
pub const PUCK_SHAPE: Shape = Shape::Circle;
/// `pucks[i].size`: what the default gripper lifts.
pub const PUCK_SIZE: f64 = 1.0;
/// `pucks[i].radius` (Table 4.1).
pub const PUCK_RADIUS: f64 = 0.3;
/// `pucks[i].edge_margin` (Table 4.1, "distance to the area edge").
pub const EDGE_MARGIN: f64 = 5.0;

// --- [robots] -------------------------------------------------------------

/// `robots.team`.
pub const TEAM: TeamKind = TeamKind::Homogeneous;
/// `robots.switch`.
pub const SWITCH: Switch = Switch::WhenExhausted;
/// `robots.stop_rule`.
pub const STOP_RULE: StopRule = StopRule::Global;

/// `robots.radius`, `max_speed`, `sensor_range`, `field_of_view_deg`,
/// `home_detection_range`, `capacity` (`profile = "forage"`).
pub fn body() -> RobotBody {
    RobotBody {
        radius: 0.7,
        max_speed: 1.0,
        sensor_range: 8.0,
        field_of_view: std::f64::consts::TAU,
        home_detection_range: f64::INFINITY,
        capacity: 1.0,
        target_range: None,
        pickup_range: None,
    }
}

/// `robots.sensor_range` with `profile = "missionlab"`: MissionLab's AuRA
/// library sees 15 m.
pub const MISSIONLAB_SENSOR_RANGE: f64 = 15.0;
/// MissionLab 7.0's MoveTo (`max_sensor_range = 1000` in its AuRA agents):
/// `robots.target_range` with `profile = "missionlab"` (or the sensor
/// range, if that is longer).
pub const MISSIONLAB_TARGET_RANGE: f64 = 1000.0;
/// MissionLab 7.0's PickUp (the closest object within
/// `max_sensor_range = 1.0`): `robots.pickup_range` with
/// `profile = "missionlab"`.
pub const MISSIONLAB_PICKUP_RANGE: f64 = 1.0;

/// `robots.fsa`: the built-in machine for a mission with `homes` homes
/// (Table 4.4 has one home for every kind, Table 4.5 one home per kind).
pub fn fsa_name(homes: usize) -> &'static str {
    if homes == 1 {
        "table-4.4"
    } else {
        "table-4.5"
    }
}
/// `robots.fsa.name` of an inline machine.
pub const INLINE_FSA_NAME: &str = "custom";

// --- [allocation] ---------------------------------------------------------

/// `allocation.strategy`: the dissertation's Algorithms 3.1 / 3.2.
pub const STRATEGY: Strategy = Strategy::MaxPriority;

/// `allocation.claims` under `strategy`: Lerman et al.'s robots claim
/// nothing (that is the strategy's model); every other strategy uses a
/// global task board.
pub fn claims(strategy: Strategy) -> Claims {
    match strategy {
        Strategy::Lerman => Claims::None,
        _ => Claims::Global,
    }
}

/// `allocation.observe`: the fair observation model (docs/allocation.md).
pub const OBSERVE: Observe = Observe::Fair;

/// `allocation.forget_s`: a counted puck or teammate counts again after
/// this long. Long against the seconds a robot passing by keeps a puck in
/// view (16 m of sensing at 1 m/s), so one pass is one sighting.
pub const FORGET_S: f64 = 30.0;

/// `allocation.expiry`: memories of random length past `forget_s`, so
/// robots re-count on their own clocks, not in lock-step.
pub const EXPIRY: Expiry = Expiry::Staggered;

/// `[allocation.threshold]`.
pub fn threshold() -> ThresholdParams {
    ThresholdParams {
        theta: 2.0,
        spread: 0.5,
        adaptive: false,
        learning: 0.1,
        forgetting: 0.01,
        min: 0.1,
        max: 10.0,
    }
}

/// `[allocation.lerman]`: a switch probability equal to the deficit.
pub fn lerman() -> LermanParams {
    LermanParams {
        history: 10,
        observe_s: 1.0,
        decide: LermanDecide::Sighting,
        rule: LermanRule::Linear,
        epsilon: 0.0,
        alpha: 1.0,
    }
}

/// `[allocation.alliance]`.
pub fn alliance() -> AllianceParams {
    AllianceParams {
        fast_rate: 1.0,
        slow_rate: 0.1,
        threshold: 1.0,
        acquiescence_s: 120.0,
        broadcast_s: 1.0,
    }
}

/// `[allocation.auction]`.
pub fn auction() -> AuctionParams {
    AuctionParams {
        kind: AuctionKind::Greedy,
        value: 100.0,
        distance_cost: 1.0,
        epsilon: 0.01,
    }
}

// --- [[events]] -----------------------------------------------------------

/// `events[i].redraw_free` with `kind_fractions`.
pub const REDRAW_FREE: bool = true;

// --- [scale] and [output] ----------------------------------------------

/// `scale.tiles`: one copy of the world.
pub const TILES: Tiles = Tiles::ONE;

/// `[output]`: no time series.
pub fn output() -> Output {
    Output::default()
}
