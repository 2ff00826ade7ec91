//! A running simulation into a replay: the [`Recorder`] observes it from
//! outside (step, then read the world from `sim.world()` and what
//! happened from the event log, `sim.log()`).

use super::encode::{encode_frame, end_record, push_record, put_u};
use super::format::{
    quantise, quantise_heading, EndInfo, Event, FrameState, Header, HomeInfo, KindInfo, PuckRec, RobotRec,
    HEADING_STEPS, KEYFRAME_EVERY, MAGIC, QUANTUM, TAG_DELTA, TAG_KEY, VERSION,
};
use forage_core::geom::Region;
use forage_core::log;
use forage_core::world::PuckState;
use forage_core::Simulation;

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
/// [`Recorder::observe`] after every step and [`Recorder::finish`] at the end
/// (a clone finished mid-run gives the replay so far, ended "interrupted").
#[derive(Clone)]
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
            header_crc: Some(crc32fast::hash(&self.bytes[..self.header_len])),
        };
        self.bytes.extend_from_slice(&end_record(&end));
        self.bytes
    }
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
