//! What a replay holds: the file's constants, the header and end record
//! (JSON), and a frame's robots, pucks, obstacles and events in file units.

use forage_core::geom::Obstacle;
use forage_core::scenario::Shape;
use forage_core::world::PuckState;
use serde::{Deserialize, Serialize};

/// The first bytes of every replay file.
pub const MAGIC: &[u8; 8] = b"FORAGERP";
/// The format version this crate writes. Version 2 added a CRC-32 after
/// every record and the frame's index at the start of every frame; version
/// 3 the header's CRC-32 in the end record, so no byte goes unchecked.
pub const VERSION: u32 = 3;
/// The oldest version this crate still reads (version 1: no checksums, no
/// frame indices, so fewer kinds of damage are caught).
pub const OLDEST_VERSION: u32 = 1;
/// Metres per position unit.
pub const QUANTUM: f64 = 0.01;
/// Heading units per full turn.
pub const HEADING_STEPS: f64 = 256.0;
/// A keyframe every this many frames (the first frame is always one).
pub const KEYFRAME_EVERY: u32 = 100;

pub(super) const TAG_KEY: u8 = b'K';
pub(super) const TAG_DELTA: u8 = b'D';
pub(super) const TAG_END: u8 = b'E';

/// Event codes in a frame's event list.
pub mod event {
    /// `puck, robot + 1, home` (0 = unknown: files written before the
    /// recorder read the event log may have it)
    pub const DELIVERED: u8 = 1;
    /// `robot`
    pub const FAILED: u8 = 2;
    /// `first puck, count`
    pub const PUCKS_ADDED: u8 = 3;
    /// `obstacle index`
    pub const OBSTACLE_ADDED: u8 = 4;
    /// `first robot, count`
    pub const ROBOTS_ADDED: u8 = 5;
}

/// The static part of a recording, stored as JSON after the magic and version.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub version: u32,
    pub scenario: String,
    pub description: String,
    pub seed: u64,
    pub dt: f64,
    /// A frame was recorded every this many steps (plus the last one).
    pub record_every: u32,
    pub keyframe_every: u32,
    /// Metres per position unit.
    pub quantum: f64,
    pub heading_steps: u32,
    pub arena: [f64; 4],
    pub start: [f64; 2],
    pub kinds: Vec<KindInfo>,
    pub homes: Vec<HomeInfo>,
    /// FSA state names, by state index.
    pub states: Vec<String>,
    /// The behaviour of each state (`Start`, `WanderForObject`, ...).
    pub behaviours: Vec<String>,
    pub fsa: String,
    pub robot_radius: f64,
    pub sensor_range: f64,
    pub max_time: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KindInfo {
    pub name: String,
    pub colour: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HomeInfo {
    pub name: String,
    /// The centre (of the disc, or of the rectangle).
    pub pos: [f64; 2],
    /// A disc home's radius; 0 for a rectangular home.
    pub radius: f64,
    /// A rectangular home's `[x0, y0, x1, y1]`; absent for a disc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[f64; 4]>,
    /// Kind indices it accepts; `None` accepts all.
    pub accepts: Option<Vec<usize>>,
}

/// How the recording ended, stored in the end record as JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndInfo {
    pub steps: u64,
    pub time: f64,
    /// `all_delivered`, `max_time`, ... or `interrupted` (a live session, a cut-off run).
    pub end_reason: String,
    pub delivered: usize,
    pub pucks: usize,
    pub robots: usize,
    /// Frames written before the end record (version 2; absent in 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<u32>,
    /// The CRC-32 of the preamble and the header, bytes 0 to 16 + H
    /// (version 3; absent before). See [`header_crc`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header_crc: Option<u32>,
}

/// The end reasons a recording may end with: the report's, or
/// `interrupted` (a recording stopped before the mission ended).
pub const END_REASONS: &[&str] = &[
    "all_delivered",
    "max_time",
    "no_robot_left",
    "stalled",
    "interrupted",
];

/// The CRC-32 (IEEE) of a replay's preamble and header, what a version 3
/// end record stores as `header_crc`; `None` when `bytes` is shorter.
pub fn header_crc(bytes: &[u8]) -> Option<u32> {
    let hlen = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
    Some(crc32fast::hash(bytes.get(..16usize.checked_add(hlen)?)?))
}

/// One robot in a frame, in file units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RobotRec {
    pub x: i64,
    pub y: i64,
    /// 0..256 for 0..2pi.
    pub heading: u8,
    pub state: u32,
    pub alive: bool,
    pub target: Option<u32>,
    pub carrying: Option<u32>,
    pub speciality: Option<u32>,
}

/// One puck in a frame, in file units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PuckRec {
    pub kind: u32,
    pub shape: Shape,
    pub size: f32,
    pub radius: f32,
    pub x: i64,
    pub y: i64,
    pub state: PuckState,
}

/// One event in a frame (see [`event`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Delivered {
        puck: u32,
        robot: Option<u32>,
        home: u32,
    },
    Failed {
        robot: u32,
    },
    PucksAdded {
        first: u32,
        count: u32,
    },
    ObstacleAdded {
        index: u32,
    },
    RobotsAdded {
        first: u32,
        count: u32,
    },
}

/// Everything a frame shows.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FrameState {
    pub step: u64,
    pub robots: Vec<RobotRec>,
    pub pucks: Vec<PuckRec>,
    pub obstacles: Vec<Obstacle>,
    /// Events since the previous frame.
    pub events: Vec<Event>,
}

impl FrameState {
    /// Delivered pucks.
    pub fn delivered(&self) -> usize {
        self.pucks
            .iter()
            .filter(|p| matches!(p.state, PuckState::Delivered(_)))
            .count()
    }
}

/// Converts metres to file units.
pub fn quantise(v: f64) -> i64 {
    (v / QUANTUM).round() as i64
}

/// Converts a heading in radians to file units.
pub fn quantise_heading(h: f64) -> u8 {
    let t = h.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * HEADING_STEPS;
    (t.round() as i64).rem_euclid(256) as u8
}
