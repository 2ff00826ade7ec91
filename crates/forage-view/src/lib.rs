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

use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename, so a failed or interrupted write never leaves half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot write: {e}", path.display())
    })
}
