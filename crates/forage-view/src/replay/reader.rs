//! A whole replay file, checked: the magic, the version, every record's
//! length and checksum, that frames come in order (each numbered,
//! keyframes where the header says, steps never going back); then its
//! frames decoded one after another.

use super::decode::{decode_frame, Bad, Cursor};
use super::format::{
    header_crc, EndInfo, FrameState, Header, END_REASONS, HEADING_STEPS, MAGIC, OLDEST_VERSION, TAG_DELTA,
    TAG_END, TAG_KEY, VERSION,
};
use forage_scenario::limits::{num, Limits};
use forage_scenario::validate::{Short, MAX_KINDS};
use std::fmt;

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

/// The header's values, checked before any frame is and held to the rules
/// a scenario's are (a zero dt, record or keyframe interval would make
/// times and seeking meaningless; a dt of 1e308 would make them infinite).
fn check_header(h: &Header) -> Result<(), String> {
    if h.format != "forage-replay" {
        return Err(format!(
            "the header's format is `{}`, not `forage-replay`; the file is damaged",
            forage_scenario::clip(&h.format)
        ));
    }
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
    positive("max_time", h.max_time)?;
    positive("sensor_range", h.sensor_range)?;
    positive("quantum", h.quantum)?;
    positive("robot_radius", h.robot_radius)?;
    if h.dt > h.max_time {
        return Err(format!(
            "the header's dt ({}) exceeds its max_time ({}); the file is damaged",
            Short(h.dt),
            Short(h.max_time)
        ));
    }
    let steps = (h.max_time / h.dt).ceil();
    if steps > Limits::HARD.steps {
        return Err(format!(
            "the header's max_time / dt is {} steps, above the most any scenario may run ({}); the file is damaged",
            num(steps),
            num(Limits::HARD.steps)
        ));
    }
    if h.kinds.len() > MAX_KINDS {
        return Err(format!(
            "the header names {} kinds, above the limit of {MAX_KINDS}; the file is damaged",
            num(h.kinds.len() as f64)
        ));
    }
    if h.states.is_empty() || h.states.len() != h.behaviours.len() {
        return Err(format!(
            "the header names {} FSA states and {} behaviours; a recording has at least one state and a behaviour for each; the file is damaged",
            h.states.len(),
            h.behaviours.len()
        ));
    }
    for (i, home) in h.homes.iter().enumerate() {
        let sound = home.pos.iter().all(|v| v.is_finite())
            && home.radius.is_finite()
            && home.radius >= 0.0
            && home
                .rect
                .is_none_or(|r| r.iter().all(|v| v.is_finite()) && r[0] <= r[2] && r[1] <= r[3])
            && home
                .accepts
                .as_ref()
                .is_none_or(|a| a.iter().all(|&k| k < h.kinds.len()));
        if !sound {
            return Err(format!(
                "the header's home {i} has a position, size or kinds no scenario could give it; the file is damaged"
            ));
        }
    }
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
    if h.arena[2] - h.arena[0] > Limits::HARD.side || h.arena[3] - h.arena[1] > Limits::HARD.side {
        return Err(format!(
            "the header's arena {:?} is larger than any scenario's ({} m a side); the file is damaged",
            h.arena,
            num(Limits::HARD.side)
        ));
    }
    Ok(())
}

/// The end record against the header and the frames read: a known reason,
/// a time that is its steps' time, and, when it closes the last frame's
/// step, the last frame's counts.
fn check_end(e: &EndInfo, h: &Header, last: &FrameState, frames: usize) -> Result<(), String> {
    if !END_REASONS.contains(&e.end_reason.as_str()) {
        return Err(format!(
            "the end record's end_reason is `{}`, not one of {}; the file is damaged",
            forage_scenario::clip(&e.end_reason),
            END_REASONS.join(", ")
        ));
    }
    let time = e.steps as f64 * h.dt;
    if !(e.time.is_finite() && (e.time - time).abs() <= h.dt / 2.0 + 1e-9 * time.abs()) {
        return Err(format!(
            "the end record's time {} s is not its {} steps of {} s; the file is damaged",
            Short(e.time),
            e.steps,
            Short(h.dt)
        ));
    }
    if frames > 0 && e.steps < last.step {
        return Err(format!(
            "the end record is at step {}, before the last frame's step {}; the file is damaged",
            e.steps, last.step
        ));
    }
    if e.delivered > e.pucks {
        return Err(format!(
            "the end record counts {} delivered of {} pucks; the file is damaged",
            e.delivered, e.pucks
        ));
    }
    if frames > 0 && e.steps == last.step {
        let counts = [
            ("pucks", e.pucks, last.pucks.len()),
            ("robots", e.robots, last.robots.len()),
            ("delivered", e.delivered, last.delivered()),
        ];
        for (what, end, frame) in counts {
            if end != frame {
                return Err(format!(
                    "the end record counts {end} {what}, its last frame (the same step, {}) {frame}; the file is damaged",
                    e.steps
                ));
            }
        }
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
                    if st.step as f64 > (header.max_time / header.dt).ceil() + 1.0 {
                        return Err(err(format!(
                            "frame {n} (byte {at}) is at step {}, past max_time ({} s at {} s a step); the file is damaged",
                            st.step,
                            Short(header.max_time),
                            Short(header.dt)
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
                    if version >= 3 {
                        let want = header_crc(&bytes);
                        if e.header_crc.is_none() || e.header_crc != want {
                            return Err(err(
                                "the header fails its checksum (the end record's header_crc); the file is damaged".into(),
                            ));
                        }
                    }
                    check_end(&e, &header, &st, frames.len()).map_err(err)?;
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
