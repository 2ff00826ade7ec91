//! The replay format (documented in `docs/replay-format.md`): a header with
//! the static world, then one record per recorded frame, then an end record.
//!
//! Frames are keyframes (every robot, puck and obstacle in full) or deltas
//! against the previous frame. Positions are integers in units of
//! [`QUANTUM`] metres; a delta frame stores, per robot, the residual against
//! a constant-velocity prediction, so a robot driving straight (or parked)
//! costs one bit. Everything is little-endian; integers are LEB128 varints,
//! signed ones zig-zag encoded.
//!
//! The [`Recorder`] observes a [`Simulation`] from outside (step, then read
//! the world from `sim.world()` and what happened from the event log,
//! `sim.log()`); the [`Replay`] reader checks the magic, the version and
//! every record's length and checksum, that frames come in order (each
//! numbered, keyframes where the header says, steps never going back), and
//! decodes frames back into [`FrameState`]s.

use forage_core::geom::{Obstacle, Rect, Region, Vec2};
use forage_core::id::{HomeId, RobotId};
use forage_core::log;
use forage_core::scenario::Shape;
use forage_core::world::PuckState;
use forage_core::Simulation;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The first bytes of every replay file.
pub const MAGIC: &[u8; 8] = b"FORAGERP";
/// The format version this crate writes. Version 2 added a CRC-32 after
/// every record and the frame's index at the start of every frame.
pub const VERSION: u32 = 2;
/// The oldest version this crate still reads (version 1: no checksums, no
/// frame indices, so fewer kinds of damage are caught).
pub const OLDEST_VERSION: u32 = 1;
/// Metres per position unit.
pub const QUANTUM: f64 = 0.01;
/// Heading units per full turn.
pub const HEADING_STEPS: f64 = 256.0;
/// A keyframe every this many frames (the first frame is always one).
pub const KEYFRAME_EVERY: u32 = 100;

const TAG_KEY: u8 = b'K';
const TAG_DELTA: u8 = b'D';
const TAG_END: u8 = b'E';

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

fn state_of(w: &forage_core::world::World) -> FrameState {
    FrameState {
        step: 0,
        robots: w
            .robots
            .iter()
            .map(|r| RobotRec {
                x: quantise(r.pos.x),
                y: quantise(r.pos.y),
                heading: quantise_heading(r.heading()),
                state: r.state as u32,
                alive: r.alive,
                target: r.target.map(|t| t.0),
                carrying: r.carrying.map(|t| t.0),
                speciality: r.speciality.map(|t| t.0),
            })
            .collect(),
        pucks: w
            .pucks
            .iter()
            .map(|p| {
                let pos = w.puck_position(p.id);
                PuckRec {
                    kind: p.kind.0,
                    shape: p.shape,
                    size: p.size as f32,
                    radius: p.radius as f32,
                    x: quantise(pos.x),
                    y: quantise(pos.y),
                    state: p.state,
                }
            })
            .collect(),
        obstacles: w.obstacles.to_vec(),
        events: Vec::new(),
    }
}

// ---------------------------------------------------------------- encoding

fn put_u(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

fn put_i(out: &mut Vec<u8>, v: i64) {
    put_u(out, ((v << 1) ^ (v >> 63)) as u64);
}

fn put_opt(out: &mut Vec<u8>, v: Option<u32>) {
    put_u(out, v.map_or(0, |v| v as u64 + 1));
}

fn shape_code(s: Shape) -> u8 {
    match s {
        Shape::Circle => 0,
        Shape::Square => 1,
        Shape::Triangle => 2,
    }
}

fn put_puck_state(out: &mut Vec<u8>, s: PuckState) {
    match s {
        PuckState::Free => out.push(0),
        PuckState::Claimed(r) => {
            out.push(1);
            put_u(out, r.0 as u64)
        }
        PuckState::Carried(r) => {
            out.push(2);
            put_u(out, r.0 as u64)
        }
        PuckState::Delivered(h) => {
            out.push(3);
            put_u(out, h.0 as u64)
        }
    }
}

fn put_obstacle(out: &mut Vec<u8>, o: &Obstacle) {
    match *o {
        Obstacle::Circle { centre, radius } => {
            out.push(0);
            put_i(out, quantise(centre.x));
            put_i(out, quantise(centre.y));
            put_i(out, quantise(radius));
        }
        Obstacle::Rect { rect } => {
            out.push(1);
            put_i(out, quantise(rect.min.x));
            put_i(out, quantise(rect.min.y));
            put_i(out, quantise(rect.max.x));
            put_i(out, quantise(rect.max.y));
        }
    }
}

fn put_robot_full(out: &mut Vec<u8>, r: &RobotRec) {
    put_i(out, r.x);
    put_i(out, r.y);
    out.push(r.heading);
    put_u(out, r.state as u64);
    out.push(r.alive as u8);
    put_opt(out, r.target);
    put_opt(out, r.carrying);
    put_opt(out, r.speciality);
}

fn put_puck_statics(out: &mut Vec<u8>, p: &PuckRec) {
    put_u(out, p.kind as u64);
    out.push(shape_code(p.shape));
    out.extend_from_slice(&p.size.to_le_bytes());
    out.extend_from_slice(&p.radius.to_le_bytes());
}

fn put_event(out: &mut Vec<u8>, e: &Event) {
    match *e {
        Event::Delivered { puck, robot, home } => {
            out.push(event::DELIVERED);
            put_u(out, puck as u64);
            put_opt(out, robot);
            put_u(out, home as u64);
        }
        Event::Failed { robot } => {
            out.push(event::FAILED);
            put_u(out, robot as u64);
        }
        Event::PucksAdded { first, count } => {
            out.push(event::PUCKS_ADDED);
            put_u(out, first as u64);
            put_u(out, count as u64);
        }
        Event::ObstacleAdded { index } => {
            out.push(event::OBSTACLE_ADDED);
            put_u(out, index as u64);
        }
        Event::RobotsAdded { first, count } => {
            out.push(event::ROBOTS_ADDED);
            put_u(out, first as u64);
            put_u(out, count as u64);
        }
    }
}

fn wrap_heading(d: i32) -> i64 {
    (((d % 256) + 384) % 256 - 128) as i64
}

/// Encodes `cur` as a frame body against `prev` (delta) or alone (keyframe).
/// `vel` holds each robot's last per-frame motion, for the prediction; it
/// is updated.
fn encode_frame(out: &mut Vec<u8>, cur: &FrameState, prev: Option<&FrameState>, vel: &mut Vec<(i64, i64)>) {
    put_u(out, cur.step);
    put_u(out, cur.events.len() as u64);
    for e in &cur.events {
        put_event(out, e);
    }
    // Robots.
    put_u(out, cur.robots.len() as u64);
    match prev {
        None => {
            vel.clear();
            for r in &cur.robots {
                put_robot_full(out, r);
                vel.push((0, 0));
            }
        }
        Some(p) => {
            let old = p.robots.len().min(cur.robots.len());
            let mut bitmap = vec![0u8; old.div_ceil(8)];
            let mut moves = Vec::new();
            let mut changes = Vec::new();
            for i in 0..old {
                let (a, b) = (&p.robots[i], &cur.robots[i]);
                let (vx, vy) = vel[i];
                let (rx, ry) = (b.x - (a.x + vx), b.y - (a.y + vy));
                let rh = wrap_heading(b.heading as i32 - a.heading as i32);
                if rx != 0 || ry != 0 || rh != 0 {
                    bitmap[i / 8] |= 1 << (i % 8);
                    put_i(&mut moves, rx);
                    put_i(&mut moves, ry);
                    put_i(&mut moves, rh);
                }
                vel[i] = (b.x - a.x, b.y - a.y);
                if a.state != b.state {
                    changes.push((i, 0u8, b.state as u64));
                }
                if a.alive != b.alive {
                    changes.push((i, 1, b.alive as u64));
                }
                if a.target != b.target {
                    changes.push((i, 2, b.target.map_or(0, |v| v as u64 + 1)));
                }
                if a.carrying != b.carrying {
                    changes.push((i, 3, b.carrying.map_or(0, |v| v as u64 + 1)));
                }
            }
            vel.truncate(old);
            out.extend_from_slice(&bitmap);
            out.extend_from_slice(&moves);
            for r in &cur.robots[old..] {
                put_robot_full(out, r);
                vel.push((0, 0));
            }
            put_u(out, changes.len() as u64);
            for (i, f, v) in changes {
                put_u(out, i as u64);
                out.push(f);
                put_u(out, v);
            }
        }
    }
    // Pucks.
    put_u(out, cur.pucks.len() as u64);
    let old = prev.map_or(0, |p| p.pucks.len().min(cur.pucks.len()));
    for p in &cur.pucks[old..] {
        put_puck_statics(out, p);
    }
    match prev {
        None => {
            for p in &cur.pucks {
                put_puck_state(out, p.state);
                put_i(out, p.x);
                put_i(out, p.y);
            }
        }
        Some(pf) => {
            let mut body = Vec::new();
            let mut n = 0u64;
            for (i, p) in cur.pucks.iter().enumerate() {
                let changed = match pf.pucks.get(i) {
                    None => true,
                    Some(q) => {
                        q.state != p.state
                            || (!matches!(p.state, PuckState::Carried(_)) && (q.x != p.x || q.y != p.y))
                    }
                };
                if changed {
                    n += 1;
                    put_u(&mut body, i as u64);
                    put_puck_state(&mut body, p.state);
                    put_i(&mut body, p.x);
                    put_i(&mut body, p.y);
                }
            }
            put_u(out, n);
            out.extend_from_slice(&body);
        }
    }
    // Obstacles.
    put_u(out, cur.obstacles.len() as u64);
    let old = prev.map_or(0, |p| p.obstacles.len().min(cur.obstacles.len()));
    for o in &cur.obstacles[old..] {
        put_obstacle(out, o);
    }
}

/// A record: tag, body length, body, and the CRC-32 (IEEE) of all three.
fn push_record(out: &mut Vec<u8>, tag: u8, body: &[u8]) {
    let start = out.len();
    out.push(tag);
    put_u(out, body.len() as u64);
    out.extend_from_slice(body);
    let crc = crc32fast::hash(&out[start..]);
    out.extend_from_slice(&crc.to_le_bytes());
}

/// Options of a recording.
#[derive(Clone, Copy, Debug)]
pub struct RecordOptions {
    /// Record a frame every this many steps (>= 1).
    pub every: u32,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions { every: 1 }
    }
}

/// Writes a replay into memory while a simulation runs: call
/// [`Recorder::observe`] after every step and [`Recorder::finish`] at the end.
pub struct Recorder {
    bytes: Vec<u8>,
    every: u32,
    frames: u32,
    last: Option<FrameState>,
    last_step: Option<u64>,
    vel: Vec<(i64, i64)>,
    /// The event log's cursor as of the last observation: what follows it
    /// is new.
    cursor: u64,
    /// The events since the last frame, for the next one.
    pending: Vec<Event>,
    /// Where the header ends (a restarted live session starts again here).
    header_len: usize,
}

impl Recorder {
    /// Starts a recording of `sim` as it is now and records its first frame.
    pub fn new(sim: &Simulation, opts: RecordOptions) -> Recorder {
        let sc = sim.scenario();
        let w = sim.world();
        let header = Header {
            format: "forage-replay".into(),
            version: VERSION,
            scenario: sc.name.clone(),
            description: sc.description.clone(),
            seed: sc.seed,
            dt: sc.dt,
            record_every: opts.every.max(1),
            keyframe_every: KEYFRAME_EVERY,
            quantum: QUANTUM,
            heading_steps: HEADING_STEPS as u32,
            arena: [w.arena.min.x, w.arena.min.y, w.arena.max.x, w.arena.max.y],
            start: [w.start.x, w.start.y],
            kinds: sc
                .kinds
                .iter()
                .map(|k| KindInfo {
                    name: k.name.clone(),
                    colour: k.colour.clone(),
                })
                .collect(),
            homes: w
                .homes
                .iter()
                .map(|h| HomeInfo {
                    name: h.name.clone(),
                    pos: [h.pos.x, h.pos.y],
                    radius: match h.region {
                        Region::Disc { radius, .. } => radius,
                        Region::Rect { .. } => 0.0,
                    },
                    rect: match h.region {
                        Region::Disc { .. } => None,
                        Region::Rect { rect } => Some([rect.min.x, rect.min.y, rect.max.x, rect.max.y]),
                    },
                    accepts: h.accepts.as_ref().map(|a| a.iter().map(|k| k.index()).collect()),
                })
                .collect(),
            states: w.fsa.state_names.clone(),
            behaviours: w.fsa.behaviours.iter().map(|b| format!("{b:?}")).collect(),
            fsa: w.fsa.name.clone(),
            robot_radius: sc.robots.body.radius,
            sensor_range: sc.robots.body.sensor_range,
            max_time: sc.max_time,
        };
        let json = serde_json::to_vec(&header).expect("a header always encodes");
        let mut bytes = Vec::with_capacity(1 << 16);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&(json.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&json);
        let header_len = bytes.len();
        let mut rec = Recorder {
            bytes,
            every: opts.every.max(1),
            frames: 0,
            last: None,
            last_step: None,
            vel: Vec::new(),
            cursor: sim.log().cursor(),
            pending: Vec::new(),
            header_len,
        };
        rec.write_frame(sim);
        rec
    }

    /// The bytes of the header (magic, version, header JSON).
    pub fn header_bytes(&self) -> &[u8] {
        &self.bytes[..self.header_len]
    }

    /// Everything written so far (without the end record until `finish`).
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Frames written so far.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Call after every step (the event log holds only the last step's
    /// events): collects events, and writes a frame every
    /// `every` steps. Returns the range of bytes written, if any.
    pub fn observe(&mut self, sim: &Simulation) -> Option<std::ops::Range<usize>> {
        self.collect_events(sim);
        if sim.steps().is_multiple_of(self.every as u64) || sim.ended().is_some() {
            if self.last_step == Some(sim.steps()) {
                return None;
            }
            return Some(self.write_frame(sim));
        }
        None
    }

    /// Records the current state now, whatever the decimation (e.g. after a
    /// live change while paused). Returns the bytes written.
    pub fn force_frame(&mut self, sim: &Simulation) -> std::ops::Range<usize> {
        self.collect_events(sim);
        self.write_frame(sim)
    }

    /// Takes the events published since the last observation from the
    /// simulation's log, in the order a frame lists them: robots added,
    /// pucks added (placed or respawned; one range each), obstacles added,
    /// robots failed by robot id, deliveries by puck id.
    fn collect_events(&mut self, sim: &Simulation) {
        let (events, missed) = sim.log().since(self.cursor);
        debug_assert_eq!(
            missed, 0,
            "the recorder must observe the simulation after every step"
        );
        self.cursor = sim.log().cursor();
        // [first, end) of the robots and of the pucks added.
        let widen = |range: &mut Option<(u32, u32)>, first: u32, count: u32| {
            let (a, b) = range.get_or_insert((first, first + count));
            *a = (*a).min(first);
            *b = (*b).max(first + count);
        };
        let (mut robots, mut pucks) = (None, None);
        let (mut obstacles, mut failed, mut delivered) = (Vec::new(), Vec::new(), Vec::new());
        for e in events {
            match e.event {
                log::Event::RobotsAdded { first, count } => widen(&mut robots, first.0, count),
                log::Event::PucksAdded { first, count } => widen(&mut pucks, first.0, count),
                log::Event::Respawned { new, .. } => widen(&mut pucks, new.0, 1),
                log::Event::ObstacleAdded { obstacle } => {
                    obstacles.push(Event::ObstacleAdded { index: obstacle.0 })
                }
                log::Event::RobotFailed { robot } => failed.push(robot.0),
                log::Event::Delivered {
                    robot, puck, home, ..
                } => delivered.push((puck.0, robot.0, home.0)),
                _ => {}
            }
        }
        if let Some((first, end)) = robots {
            self.pending.push(Event::RobotsAdded {
                first,
                count: end - first,
            });
        }
        if let Some((first, end)) = pucks {
            self.pending.push(Event::PucksAdded {
                first,
                count: end - first,
            });
        }
        self.pending.extend(obstacles);
        failed.sort_unstable();
        self.pending
            .extend(failed.into_iter().map(|robot| Event::Failed { robot }));
        delivered.sort_unstable();
        self.pending
            .extend(delivered.into_iter().map(|(puck, robot, home)| Event::Delivered {
                puck,
                robot: Some(robot),
                home,
            }));
    }

    fn write_frame(&mut self, sim: &Simulation) -> std::ops::Range<usize> {
        let mut cur = state_of(sim.world());
        cur.step = sim.steps();
        cur.events = std::mem::take(&mut self.pending);
        // A puck's kind is written with it only once (a delta carries
        // state and position), so a step change in the kinds (which
        // re-draws pucks) is written as a keyframe.
        let rekinded = self
            .last
            .as_ref()
            .is_some_and(|l| l.pucks.iter().zip(&cur.pucks).any(|(a, b)| a.kind != b.kind));
        let key = self.frames.is_multiple_of(KEYFRAME_EVERY) || rekinded;
        let mut body = Vec::new();
        put_u(&mut body, self.frames as u64);
        encode_frame(
            &mut body,
            &cur,
            if key { None } else { self.last.as_ref() },
            &mut self.vel,
        );
        let start = self.bytes.len();
        push_record(&mut self.bytes, if key { TAG_KEY } else { TAG_DELTA }, &body);
        self.frames += 1;
        self.last_step = Some(cur.step);
        self.last = Some(cur);
        start..self.bytes.len()
    }

    /// Writes the last frame (if not yet written) and the end record, and
    /// returns the whole file. `interrupted` marks a recording stopped
    /// before the mission ended.
    pub fn finish(mut self, sim: &Simulation) -> Vec<u8> {
        self.collect_events(sim);
        if self.last_step != Some(sim.steps()) || !self.pending.is_empty() {
            self.write_frame(sim);
        }
        let w = sim.world();
        let end = EndInfo {
            steps: sim.steps(),
            time: sim.time(),
            end_reason: sim
                .ended()
                .map_or("interrupted".to_string(), |e| e.name().to_string()),
            delivered: w
                .pucks
                .iter()
                .filter(|p| matches!(p.state, PuckState::Delivered(_)))
                .count(),
            pucks: w.pucks.len(),
            robots: w.robots.len(),
            frames: Some(self.frames),
        };
        self.bytes.extend_from_slice(&end_record(&end));
        self.bytes
    }
}

/// An end record (tag, length, JSON, checksum), e.g. to close a copy of a
/// live recording taken before the mission ended.
pub fn end_record(end: &EndInfo) -> Vec<u8> {
    let json = serde_json::to_vec(end).expect("an end record always encodes");
    let mut out = Vec::new();
    push_record(&mut out, TAG_END, &json);
    out
}

/// Records a whole mission: runs `sim` to its end.
pub fn record_run(sim: &mut Simulation, opts: RecordOptions) -> Vec<u8> {
    let mut rec = Recorder::new(sim, opts);
    while sim.ended().is_none() {
        sim.step();
        rec.observe(sim);
    }
    rec.finish(sim)
}

// ---------------------------------------------------------------- decoding

/// A replay that could not be read: the file and what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayError {
    pub file: String,
    pub message: String,
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use forage_core::text::escape;
        write!(f, "{}: {}", escape(&self.file), escape(&self.message))
    }
}

impl std::error::Error for ReplayError {}

struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

/// A decoding failure inside a record, turned into a message with context.
struct Bad(String);

impl<'a> Cursor<'a> {
    fn byte(&mut self) -> Result<u8, Bad> {
        let v = *self
            .b
            .get(self.at)
            .ok_or_else(|| Bad("ends in the middle of a value".into()))?;
        self.at += 1;
        Ok(v)
    }
    fn u(&mut self) -> Result<u64, Bad> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            v |= ((b & 0x7f) as u64) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(Bad("an integer longer than 64 bits".into()))
    }
    fn u32(&mut self) -> Result<u32, Bad> {
        let v = self.u()?;
        u32::try_from(v).map_err(|_| Bad(format!("a count or index {v} out of range")))
    }
    fn count(&mut self, what: &str) -> Result<usize, Bad> {
        let v = self.u()?;
        // No count can exceed the bytes left (every item takes at least one).
        if v as usize > self.b.len().saturating_sub(self.at) * 8 + 8 {
            return Err(Bad(format!("{what} count {v} is larger than the record")));
        }
        Ok(v as usize)
    }
    /// A total (robots, pucks, obstacles): bounded by what a scenario may hold.
    fn total(&mut self, what: &str) -> Result<usize, Bad> {
        let v = self.u()?;
        if v > 100_000_000 {
            return Err(Bad(format!("{what} count {v} is beyond any scenario")));
        }
        Ok(v as usize)
    }
    fn i(&mut self) -> Result<i64, Bad> {
        let v = self.u()?;
        Ok(((v >> 1) as i64) ^ -((v & 1) as i64))
    }
    fn opt(&mut self) -> Result<Option<u32>, Bad> {
        let v = self.u32()?;
        Ok(v.checked_sub(1))
    }
    fn f32(&mut self) -> Result<f32, Bad> {
        let mut a = [0u8; 4];
        for x in &mut a {
            *x = self.byte()?;
        }
        Ok(f32::from_le_bytes(a))
    }
    fn bytes(&mut self, n: usize) -> Result<&'a [u8], Bad> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| Bad("ends in the middle of a value".into()))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
}

fn get_puck_state(c: &mut Cursor) -> Result<PuckState, Bad> {
    Ok(match c.byte()? {
        0 => PuckState::Free,
        1 => PuckState::Claimed(RobotId(c.u32()?)),
        2 => PuckState::Carried(RobotId(c.u32()?)),
        3 => PuckState::Delivered(HomeId(c.u32()?)),
        x => return Err(Bad(format!("unknown puck state code {x}"))),
    })
}

fn get_obstacle(c: &mut Cursor) -> Result<Obstacle, Bad> {
    let m = |v: i64| v as f64 * QUANTUM;
    Ok(match c.byte()? {
        0 => Obstacle::Circle {
            centre: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
            radius: m(c.pos(0)?),
        },
        1 => Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
                max: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
            },
        },
        x => return Err(Bad(format!("unknown obstacle shape code {x}"))),
    })
}

/// The largest position (in quantum units, either sign) a frame may hold:
/// 2.8 * 10^12 m, far beyond any world, small enough that adding a motion
/// and a residual can never overflow.
pub const MAX_POS: i64 = 1 << 48;

impl Cursor<'_> {
    /// A position, or a residual added to `base` (0 for a full position).
    fn pos(&mut self, base: i64) -> Result<i64, Bad> {
        let v = self.i()?;
        base.checked_add(v)
            .filter(|p| p.abs() <= MAX_POS)
            .ok_or_else(|| Bad(format!("a position of {base} + {v} units, beyond any arena")))
    }
    /// A puck's size or radius: a finite number, not negative.
    fn size(&mut self, what: &str) -> Result<f32, Bad> {
        let v = self.f32()?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(Bad(format!("a puck {what} of {v}")))
        }
    }
}

fn get_robot_full(c: &mut Cursor) -> Result<RobotRec, Bad> {
    Ok(RobotRec {
        x: c.pos(0)?,
        y: c.pos(0)?,
        heading: c.byte()?,
        state: c.u32()?,
        alive: c.byte()? != 0,
        target: c.opt()?,
        carrying: c.opt()?,
        speciality: c.opt()?,
    })
}

fn get_event(c: &mut Cursor) -> Result<Event, Bad> {
    Ok(match c.byte()? {
        event::DELIVERED => Event::Delivered {
            puck: c.u32()?,
            robot: c.opt()?,
            home: c.u32()?,
        },
        event::FAILED => Event::Failed { robot: c.u32()? },
        event::PUCKS_ADDED => Event::PucksAdded {
            first: c.u32()?,
            count: c.u32()?,
        },
        event::OBSTACLE_ADDED => Event::ObstacleAdded { index: c.u32()? },
        event::ROBOTS_ADDED => Event::RobotsAdded {
            first: c.u32()?,
            count: c.u32()?,
        },
        x => return Err(Bad(format!("unknown event code {x}"))),
    })
}

/// Decodes one frame body into `st` (which holds the previous frame for a delta).
fn decode_frame(
    body: &[u8],
    key: bool,
    st: &mut FrameState,
    vel: &mut Vec<(i64, i64)>,
    header: &Header,
) -> Result<(), Bad> {
    let mut c = Cursor { b: body, at: 0 };
    st.step = c.u()?;
    let ne = c.count("event")?;
    st.events.clear();
    for _ in 0..ne {
        st.events.push(get_event(&mut c)?);
    }
    let nr = c.total("robot")?;
    if key {
        st.robots.clear();
        vel.clear();
        for _ in 0..nr {
            st.robots.push(get_robot_full(&mut c)?);
            vel.push((0, 0));
        }
    } else {
        let old = st.robots.len();
        if nr < old {
            return Err(Bad(format!("{nr} robots after {old}: robots are never removed")));
        }
        let bitmap = c.bytes(old.div_ceil(8))?.to_vec();
        for (i, r) in st.robots.iter_mut().enumerate() {
            let (vx, vy) = vel[i];
            let (px, py) = (r.x, r.y);
            // Both within MAX_POS of zero, so no sum here can overflow.
            r.x += vx;
            r.y += vy;
            if bitmap[i / 8] & (1 << (i % 8)) != 0 {
                r.x = c.pos(r.x)?;
                r.y = c.pos(r.y)?;
                // Modulo 256: wrapping leaves the remainder as it is.
                r.heading = (r.heading as i64).wrapping_add(c.i()?).rem_euclid(256) as u8;
            } else if r.x.abs() > MAX_POS || r.y.abs() > MAX_POS {
                return Err(Bad(format!("robot {i} predicted beyond any arena")));
            }
            vel[i] = (r.x - px, r.y - py);
        }
        for _ in old..nr {
            st.robots.push(get_robot_full(&mut c)?);
            vel.push((0, 0));
        }
        let nc = c.count("robot change")?;
        for _ in 0..nc {
            let i = c.u()? as usize;
            let f = c.byte()?;
            let v = c.u()?;
            let r = st
                .robots
                .get_mut(i)
                .ok_or_else(|| Bad(format!("a change to robot {i}, which does not exist")))?;
            let opt = |v: u64| (v as u32).checked_sub(1);
            match f {
                0 => r.state = v as u32,
                1 => r.alive = v != 0,
                2 => r.target = opt(v),
                3 => r.carrying = opt(v),
                x => return Err(Bad(format!("unknown robot field code {x}"))),
            }
        }
    }
    let np = c.total("puck")?;
    let old = if key { 0 } else { st.pucks.len() };
    if np < old {
        return Err(Bad(format!("{np} pucks after {old}: pucks are never removed")));
    }
    st.pucks.truncate(old);
    for _ in old..np {
        let kind = c.u32()?;
        let shape = match c.byte()? {
            0 => Shape::Circle,
            1 => Shape::Square,
            2 => Shape::Triangle,
            x => return Err(Bad(format!("unknown puck shape code {x}"))),
        };
        st.pucks.push(PuckRec {
            kind,
            shape,
            size: c.size("size")?,
            radius: c.size("radius")?,
            x: 0,
            y: 0,
            state: PuckState::Free,
        });
    }
    if key {
        for p in st.pucks.iter_mut() {
            p.state = get_puck_state(&mut c)?;
            p.x = c.pos(0)?;
            p.y = c.pos(0)?;
        }
    } else {
        let n = c.count("puck change")?;
        for _ in 0..n {
            let i = c.u()? as usize;
            let s = get_puck_state(&mut c)?;
            let (x, y) = (c.pos(0)?, c.pos(0)?);
            let p = st
                .pucks
                .get_mut(i)
                .ok_or_else(|| Bad(format!("a change to puck {i}, which does not exist")))?;
            p.state = s;
            p.x = x;
            p.y = y;
        }
    }
    let no = c.total("obstacle")?;
    let old = if key { 0 } else { st.obstacles.len() };
    if no < old {
        return Err(Bad(format!(
            "{no} obstacles after {old}: obstacles are never removed"
        )));
    }
    st.obstacles.truncate(old);
    for _ in old..no {
        st.obstacles.push(get_obstacle(&mut c)?);
    }
    if c.at != body.len() {
        return Err(Bad(format!(
            "{} bytes left over at the end of the frame",
            body.len() - c.at
        )));
    }
    // Carried pucks ride in front of their robot.
    for p in st.pucks.iter_mut() {
        if let PuckState::Carried(r) = p.state {
            if let Some(rb) = st.robots.get(r.index()) {
                let a = rb.heading as f64 / HEADING_STEPS * std::f64::consts::TAU;
                let d = (header.robot_radius + p.radius as f64) / QUANTUM;
                p.x = rb.x.saturating_add((a.cos() * d).round() as i64);
                p.y = rb.y.saturating_add((a.sin() * d).round() as i64);
            }
        }
    }
    Ok(())
}

/// Where one frame's record lies in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameIndex {
    /// The record (tag, length, body, checksum).
    pub offset: usize,
    pub len: usize,
    pub key: bool,
    /// The frame's state within it (after the frame index).
    pub state_at: usize,
    pub state_len: usize,
}

/// The header's numbers the reader relies on, checked before any frame is:
/// a zero dt, record or keyframe interval would make times and seeking
/// meaningless.
fn check_header(h: &Header) -> Result<(), String> {
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!(
                "the header's {name} is {v:?}, not a positive number; the file is damaged"
            ))
        }
    };
    positive("dt", h.dt)?;
    positive("quantum", h.quantum)?;
    positive("robot_radius", h.robot_radius)?;
    if h.record_every == 0 {
        return Err("the header's record_every is 0 (a frame every 0 steps); the file is damaged".into());
    }
    if h.keyframe_every == 0 {
        return Err("the header's keyframe_every is 0; the file is damaged".into());
    }
    if h.heading_steps != HEADING_STEPS as u32 {
        return Err(format!(
            "the header's heading_steps is {}, this forage reads {}; the file is damaged",
            h.heading_steps, HEADING_STEPS
        ));
    }
    if !h.arena.iter().chain(h.start.iter()).all(|v| v.is_finite())
        || h.arena[0] >= h.arena[2]
        || h.arena[1] >= h.arena[3]
    {
        return Err(format!(
            "the header's arena {:?} is not a finite rectangle; the file is damaged",
            h.arena
        ));
    }
    Ok(())
}

/// A replay read from bytes: the header, where every frame is, and the end.
pub struct Replay {
    pub file: String,
    pub header: Header,
    pub end: EndInfo,
    pub frames: Vec<FrameIndex>,
    bytes: Vec<u8>,
}

impl Replay {
    /// Reads and checks a replay file.
    pub fn read(path: &std::path::Path) -> Result<Replay, ReplayError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| ReplayError {
            file: file.clone(),
            message: format!("cannot read the replay: {e}"),
        })?;
        Replay::from_bytes(bytes, &file)
    }

    /// Parses a replay; `file` names it in errors. Every frame is decoded
    /// once, so a damaged file fails here and not half-way through a view.
    pub fn from_bytes(bytes: Vec<u8>, file: &str) -> Result<Replay, ReplayError> {
        let err = |message: String| ReplayError {
            file: file.to_string(),
            message,
        };
        if bytes.len() < 16 || &bytes[..8] != MAGIC {
            if bytes.len() < 8 && MAGIC.starts_with(&bytes) {
                return Err(err(format!(
                    "truncated: {} bytes, shorter than the 16-byte preamble of a forage replay",
                    bytes.len()
                )));
            }
            if bytes.len() >= 8 && &bytes[..8] == MAGIC {
                return Err(err(format!(
                    "truncated: {} bytes, shorter than the 16-byte preamble of a forage replay",
                    bytes.len()
                )));
            }
            return Err(err(
                "not a forage replay (it does not start with FORAGERP); write one with `forage run SCENARIO --record FILE`"
                    .into(),
            ));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if !(OLDEST_VERSION..=VERSION).contains(&version) {
            return Err(err(format!(
                "replay format version {version}, but this forage reads versions {OLDEST_VERSION} to {VERSION}; record it again with this forage (`forage run SCENARIO --record FILE`) or use the forage that wrote it"
            )));
        }
        // Version 2 frames carry a checksum and their index.
        let checked = version >= 2;
        let hlen = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
        if bytes.len() < 16 + hlen {
            return Err(err(format!(
                "truncated: the header needs {hlen} bytes but the file has only {} after the preamble",
                bytes.len() - 16
            )));
        }
        let header: Header = serde_json::from_slice(&bytes[16..16 + hlen])
            .map_err(|e| err(format!("the header is damaged: {e}")))?;
        if header.version != version {
            return Err(err(format!(
                "the header says version {}, the preamble {version}; the file is damaged",
                header.version
            )));
        }
        check_header(&header).map_err(err)?;
        let mut frames = Vec::new();
        let mut at = 16 + hlen;
        let mut end = None;
        let mut st = FrameState::default();
        let mut vel = Vec::new();
        let mut last_time = 0.0;
        while at < bytes.len() {
            let tag = bytes[at];
            let mut c = Cursor {
                b: &bytes,
                at: at + 1,
            };
            let len = c.u().map_err(|_| {
                err(format!(
                    "truncated: the file ends inside the record after frame {} (t = {last_time:.1} s)",
                    frames.len()
                ))
            })? as usize;
            let body_start = c.at;
            if body_start.checked_add(len).is_none_or(|e| e > bytes.len()) {
                return Err(err(format!(
                    "truncated: frame {} (after t = {last_time:.1} s) needs {len} bytes, only {} are left; the recording was cut short",
                    frames.len(),
                    bytes.len() - body_start
                )));
            }
            let body = &bytes[body_start..body_start + len];
            let what = if tag == TAG_END {
                "the end record".to_string()
            } else {
                format!("frame {} (byte {at})", frames.len())
            };
            let record_end = if checked {
                let crc_at = body_start + len;
                let Some(crc) = bytes.get(crc_at..crc_at + 4) else {
                    return Err(err(format!(
                        "truncated: {what} lacks its checksum; the recording was cut short"
                    )));
                };
                let crc = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
                if crc != crc32fast::hash(&bytes[at..crc_at]) {
                    return Err(err(format!("{what} fails its checksum; the file is damaged")));
                }
                crc_at + 4
            } else {
                body_start + len
            };
            match tag {
                TAG_KEY | TAG_DELTA => {
                    let n = frames.len();
                    let key = tag == TAG_KEY;
                    let mut bc = Cursor { b: body, at: 0 };
                    if checked {
                        let index = bc.u().map_err(|Bad(m)| err(format!("{what} is damaged: {m}")))?;
                        if index != n as u64 {
                            return Err(err(format!(
                                "frame {n} (byte {at}) is numbered {index}: frames were deleted, duplicated or reordered; the file is damaged"
                            )));
                        }
                        if key != n.is_multiple_of(header.keyframe_every as usize) {
                            return Err(err(format!(
                                "frame {n} (byte {at}) is {} keyframe, but keyframe_every = {} says it {}; the file is damaged",
                                if key { "a" } else { "not a" },
                                header.keyframe_every,
                                if key { "is not" } else { "is" }
                            )));
                        }
                    }
                    if n == 0 && !key {
                        return Err(err(
                            "the first frame is not a keyframe; the file is damaged".into()
                        ));
                    }
                    let prev_step = st.step;
                    decode_frame(&body[bc.at..], key, &mut st, &mut vel, &header)
                        .map_err(|Bad(m)| err(format!("{what} is damaged: {m}")))?;
                    if n > 0 && st.step < prev_step {
                        return Err(err(format!(
                            "frame {n} (byte {at}) is at step {}, before frame {}'s step {prev_step}: frames are out of order; the file is damaged",
                            st.step,
                            n - 1
                        )));
                    }
                    last_time = st.step as f64 * header.dt;
                    frames.push(FrameIndex {
                        offset: at,
                        len: record_end - at,
                        key,
                        state_at: body_start + bc.at,
                        state_len: len - bc.at,
                    });
                }
                TAG_END => {
                    let e: EndInfo = serde_json::from_slice(body)
                        .map_err(|e| err(format!("the end record is damaged: {e}")))?;
                    if checked && e.frames != Some(frames.len() as u32) {
                        return Err(err(format!(
                            "the end record counts {} frames, the file holds {}: frames were deleted or duplicated; the file is damaged",
                            e.frames.map_or("no".to_string(), |f| f.to_string()),
                            frames.len()
                        )));
                    }
                    end = Some(e);
                    if record_end != bytes.len() {
                        return Err(err(format!(
                            "{} bytes after the end record; the file is damaged",
                            bytes.len() - record_end
                        )));
                    }
                }
                x => {
                    return Err(err(format!(
                        "unknown record tag 0x{x:02x} at byte {at}; the file is damaged"
                    )))
                }
            }
            at = record_end;
        }
        let Some(end) = end else {
            return Err(err(format!(
                "truncated: {} frames (to t = {last_time:.1} s) and no end record; the recording was cut short",
                frames.len()
            )));
        };
        if frames.is_empty() {
            return Err(err("no frames".into()));
        }
        Ok(Replay {
            file: file.to_string(),
            header,
            end,
            frames,
            bytes,
        })
    }

    /// The raw file.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Every frame in order, decoded.
    pub fn states(&self) -> States<'_> {
        States {
            replay: self,
            next: 0,
            st: FrameState::default(),
            vel: Vec::new(),
        }
    }

    /// The last frame at or before time `t` (the first frame if `t` is earlier).
    pub fn state_at(&self, t: f64) -> FrameState {
        let mut it = self.states();
        let mut best = it.next_state().expect("a replay has frames").clone();
        while let Some(s) = it.next_state() {
            if s.step as f64 * self.header.dt > t + 1e-9 {
                break;
            }
            best = s.clone();
        }
        best
    }
}

/// Decodes the frames of a [`Replay`] one after another.
pub struct States<'a> {
    replay: &'a Replay,
    next: usize,
    st: FrameState,
    vel: Vec<(i64, i64)>,
}

impl States<'_> {
    /// The next frame, or `None` after the last.
    pub fn next_state(&mut self) -> Option<&FrameState> {
        let f = *self.replay.frames.get(self.next)?;
        let body = &self.replay.bytes[f.state_at..f.state_at + f.state_len];
        // Checked when the replay was read.
        decode_frame(body, f.key, &mut self.st, &mut self.vel, &self.replay.header).ok()?;
        self.next += 1;
        Some(&self.st)
    }
}

/// The current world as a frame (for snapshots of a running simulation).
pub fn frame_of(sim: &Simulation) -> FrameState {
    let mut f = state_of(sim.world());
    f.step = sim.steps();
    f
}

/// The header a recording of `sim` would have.
pub fn header_of(sim: &Simulation) -> Header {
    let rec = Recorder::new(sim, RecordOptions::default());
    let b = rec.header_bytes();
    serde_json::from_slice(&b[16..]).expect("just written")
}
