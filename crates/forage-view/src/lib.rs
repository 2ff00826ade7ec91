//! forage-view: watch and replay forage missions.
//!
//! - [`replay`]: the compact replay format (`docs/replay-format.md`), a
//!   [`replay::Recorder`] that observes a running simulation from outside
//!   and a [`replay::Replay`] reader that rejects damaged files clearly;
//! - [`html`]: one self-contained HTML page (the viewer's JS and CSS from
//!   `assets/`, embedded in the binary) with a replay inside;
//! - [`live`]: `forage serve`, the same page on 127.0.0.1 with the mission
//!   running live over a WebSocket, changeable while it runs;
//! - [`draw`]: SVG, PNG and GIF snapshots with the page's drawing rules;
//! - [`trajectory`]: a replay's robots as points (t, x, y, heading, state).

pub mod draw;
pub mod html;
pub mod live;
pub mod replay;
pub mod session;
pub mod snapshot;
pub mod trajectory;
