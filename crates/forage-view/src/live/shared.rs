//! What the server's tasks share: the session, the play controls, the
//! recording as pieces every viewer reads by reference, and the status.

use super::access::Access;
use super::PIECE_BYTES;
use crate::session::Session;
use axum::body::Bytes;
use axum::extract::ws::Message;
use serde_json::json;
use std::sync::atomic::AtomicUsize;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;
use tokio::sync::watch;

/// Play controls: paused or not, and how fast.
pub(super) struct Control {
    pub(super) paused: bool,
    /// Simulated seconds per wall-clock second.
    pub(super) speed: f64,
}

/// The recording as every viewer reads it: pieces shared by reference.
/// A restart begins a new generation (viewers are told to `reset`).
pub(super) struct Recording {
    pub(super) generation: u64,
    pub(super) pieces: Vec<Bytes>,
}

impl Recording {
    pub(super) fn push(&mut self, bytes: Vec<u8>) {
        let b = Bytes::from(bytes);
        let mut at = 0;
        while at < b.len() {
            let end = (at + PIECE_BYTES).min(b.len());
            self.pieces.push(b.slice(at..end));
            at = end;
        }
    }
}

/// A viewer's place in the recording and what it was last sent.
#[derive(Default)]
pub(super) struct Cursor {
    pub(super) generation: Option<u64>,
    pub(super) next: usize,
    pub(super) status: Option<Arc<String>>,
}

pub(super) struct Shared {
    pub(super) session: Mutex<Session>,
    pub(super) control: Mutex<Control>,
    pub(super) recording: Mutex<Recording>,
    pub(super) status: Mutex<Arc<String>>,
    /// Bumped whenever the recording or the status changes.
    pub(super) changed: watch::Sender<u64>,
    pub(super) viewers: AtomicUsize,
    pub(super) viewer_timeout: Duration,
    pub(super) title: String,
    pub(super) access: Access,
}

pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    pub(super) fn status_of(&self, s: &Session) -> String {
        let c = lock(&self.control);
        json!({
            "type": "status",
            "paused": c.paused,
            "speed": c.speed,
            "seed": s.sim().scenario().seed,
            "time": s.sim().time(),
            "ended": s.sim().ended().map(|e| e.name()),
            "edits": s.edits().len(),
        })
        .to_string()
    }
    pub(super) fn bump(&self) {
        self.changed.send_modify(|v| *v = v.wrapping_add(1));
    }
    /// Publishes the session's status to every viewer.
    pub(super) fn send_status(&self, s: &Session) {
        *lock(&self.status) = Arc::new(self.status_of(s));
        self.bump();
    }
    /// Appends recorded bytes for every viewer.
    pub(super) fn send_bytes(&self, b: Vec<u8>) {
        if !b.is_empty() {
            lock(&self.recording).push(b);
            self.bump();
        }
    }
    /// Starts a new recording (after a restart) from the session's bytes.
    pub(super) fn send_new_recording(&self, s: &Session) {
        {
            let mut r = lock(&self.recording);
            r.generation += 1;
            r.pieces.clear();
            r.push(s.bytes().to_vec());
        }
        self.send_status(s);
    }
    /// The next message for the viewer at `cur`, if it has not seen
    /// everything: a `reset` after a restart, then the recording's next
    /// pieces (joined up to [`PIECE_BYTES`]), then the latest status.
    pub(super) fn next_message(&self, cur: &mut Cursor) -> Option<Message> {
        {
            let r = lock(&self.recording);
            if cur.generation != Some(r.generation) {
                let was = cur.generation.replace(r.generation);
                cur.next = 0;
                if was.is_some() {
                    return Some(Message::Text(json!({"type": "reset"}).to_string().into()));
                }
            }
            if let Some(first) = r.pieces.get(cur.next) {
                cur.next += 1;
                if first.len() >= PIECE_BYTES || cur.next == r.pieces.len() {
                    return Some(Message::Binary(first.clone()));
                }
                let mut joined = first.to_vec();
                while let Some(p) = r.pieces.get(cur.next) {
                    if joined.len() + p.len() > PIECE_BYTES {
                        break;
                    }
                    joined.extend_from_slice(p);
                    cur.next += 1;
                }
                return Some(Message::Binary(joined.into()));
            }
        }
        let st = lock(&self.status).clone();
        if cur.status.as_ref().is_some_and(|s| Arc::ptr_eq(s, &st)) {
            return None;
        }
        cur.status = Some(st.clone());
        Some(Message::Text(st.as_str().into()))
    }
}
