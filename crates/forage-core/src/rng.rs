//! Seeded, portable random streams: one per robot and one per purpose, all
//! derived from the scenario seed, so adding a robot never shifts another's
//! draws. World-building and events use ChaCha8 streams; each robot carries
//! a small PCG64 (32 bytes instead of ChaCha's 304, which matters at 10^5
//! robots) seeded from its own ChaCha stream.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_pcg::Pcg64;

/// The RNG of world-level purposes (placement, events).
pub type SimRng = ChaCha8Rng;
/// A robot's own RNG (wander noise).
pub type RobotRng = Pcg64;

/// Stream numbers below this are reserved for world-level purposes.
const ROBOT_STREAM_BASE: u64 = 1 << 32;

pub const STREAM_PUCKS: u64 = 1;
pub const STREAM_ROBOTS: u64 = 2;
pub const STREAM_EVENTS: u64 = 3;
/// Where delivered pucks respawn (continuous missions).
pub const STREAM_RESPAWN: u64 = 4;

/// The stream `stream` of the generator seeded with `seed`.
pub fn stream(seed: u64, stream: u64) -> SimRng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Robot `id`'s own stream: a PCG64 whose state comes from the ChaCha
/// stream (seed, id) and whose increment is the id, so no two robots share
/// a sequence.
pub fn robot_stream(seed: u64, id: usize) -> RobotRng {
    let s = ROBOT_STREAM_BASE + id as u64;
    let mut c = stream(seed, s);
    let state = ((c.next_u64() as u128) << 64) | c.next_u64() as u128;
    Pcg64::new(state, s as u128)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn robot_streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4).map(|_| robot_stream(7, 3).random()).collect();
        let b: Vec<u64> = (0..4).map(|_| robot_stream(7, 3).random()).collect();
        assert_eq!(a, b);
        let mut r3 = robot_stream(7, 3);
        let mut r4 = robot_stream(7, 4);
        let x: Vec<u64> = (0..8).map(|_| r3.random()).collect();
        let y: Vec<u64> = (0..8).map(|_| r4.random()).collect();
        assert_ne!(x, y);
        assert_eq!(std::mem::size_of::<RobotRng>(), 32);
    }
}
