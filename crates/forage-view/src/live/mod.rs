//! `forage serve`: the viewer page on 127.0.0.1, with the mission running
//! live and streamed over a WebSocket as replay records.
//!
//! Protocol (see docs/viewer.md): the server sends binary messages that are
//! consecutive pieces of a replay file (from the header on, at most
//! [`PIECE_BYTES`] each), and JSON text messages `{"type": "status" |
//! "reset" | "ok" | "error", ...}`. The page sends JSON commands: `pause`,
//! `resume`, `step`, `speed` (`value`), `restart` (`seed`), `add_puck`
//! (`kind`, `x`, `y`), `add_obstacle` (`min` + `max`, or `centre` +
//! `radius`), `fail_robot` (`robot`).
//!
//! Who may drive it: every request needs the per-run token of the printed
//! URL (`?token=...`, as Jupyter does) and a `Host` naming this server (so a
//! page elsewhere cannot reach it by DNS rebinding); a WebSocket opened by a
//! browser must come from the page's own origin.
//!
//! Memory: the recording is kept once, as shared pieces; each viewer holds
//! only its place in it and the one message being sent, so idle or slow
//! viewers cost a bounded amount each, and there are at most [`MAX_VIEWERS`].
//!
//! Rooms: [`server`] (the HTTP routes, the run loop and each viewer's
//! connection), `access` (the token, `Host` and `Origin` checks),
//! `commands` (what a page may ask for) and `shared` (the state they
//! share: the session, the recording as pieces, the status).

mod access;
mod commands;
pub mod server;
mod shared;

use std::time::Duration;

pub use server::{serve, serve_until, Endpoint, ServeOptions};

/// The most viewers connected at once; one more is refused with a close
/// frame saying why (code 1013, "try again later").
pub const MAX_VIEWERS: usize = 16;

/// The fastest simulated clock, simulated seconds per second: the page's
/// speed control and `forage serve --speed` share it.
pub const MAX_SPEED: f64 = 10_000.0;

/// Whether `x` is a speed the server runs at: in (0, [`MAX_SPEED`]].
pub fn speed_allowed(x: f64) -> bool {
    x > 0.0 && x <= MAX_SPEED
}
/// The largest binary message: the recording is sent in pieces of at most
/// this size, so a viewer never holds a copy of the whole recording.
pub const PIECE_BYTES: usize = 256 * 1024;
/// The largest command a page may send.
pub const MAX_COMMAND_BYTES: usize = 64 * 1024;
/// A viewer that has not taken a message, or answered a ping, within this
/// time is dropped: its place in the recording is all it holds, but it
/// occupies one of the [`MAX_VIEWERS`] slots.
pub const VIEWER_TIMEOUT: Duration = Duration::from_secs(30);
