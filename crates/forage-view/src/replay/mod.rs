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
//! The [`Recorder`] observes a [`Simulation`](forage_core::Simulation) from outside (step, then read
//! the world from `sim.world()` and what happened from the event log,
//! `sim.log()`); the [`Replay`] reader checks the magic, the version and
//! every record's length and checksum, that frames come in order (each
//! numbered, keyframes where the header says, steps never going back), and
//! decodes frames back into [`FrameState`]s.
//!
//! Rooms: [`format`](mod@format) (the file's constants and what a frame holds),
//! `encode` (values and records into bytes), [`recorder`] (a running
//! simulation into a file), `decode` (one record's bytes back into a
//! frame) and [`reader`] (a whole file, checked).

mod decode;
mod encode;
pub mod format;
pub mod reader;
pub mod recorder;

pub use decode::MAX_POS;
pub use encode::end_record;
pub use format::{
    event, header_crc, quantise, quantise_heading, EndInfo, Event, FrameState, Header, HomeInfo, KindInfo,
    PuckRec, RobotRec, END_REASONS, HEADING_STEPS, KEYFRAME_EVERY, MAGIC, OLDEST_VERSION, QUANTUM, VERSION,
};
pub use reader::{FrameIndex, Replay, ReplayError, States};
pub use recorder::{frame_of, header_of, record_run, RecordOptions, Recorder};
