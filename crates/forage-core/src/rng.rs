//! Seeded, portable random streams: one per robot and one per purpose, all
//! derived from the scenario seed, so adding a robot never shifts another's draws.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The RNG type used everywhere in the simulation.
pub type SimRng = ChaCha8Rng;

/// Stream numbers below this are reserved for world-level purposes.
const ROBOT_STREAM_BASE: u64 = 1 << 32;

pub const STREAM_PUCKS: u64 = 1;
pub const STREAM_ROBOTS: u64 = 2;
pub const STREAM_EVENTS: u64 = 3;

/// The stream `stream` of the generator seeded with `seed`.
pub fn stream(seed: u64, stream: u64) -> SimRng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Robot `id`'s own stream.
pub fn robot_stream(seed: u64, id: usize) -> SimRng {
    stream(seed, ROBOT_STREAM_BASE + id as u64)
}
