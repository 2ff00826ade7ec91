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

use crate::session::{check_seed, rect_obstacle, Edit, Session};
use axum::body::Bytes;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::middleware::Next;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use forage_core::geom::{Obstacle, Vec2};
use serde_json::{json, Value};
use std::future::Future;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// The most viewers connected at once; one more is refused with a close
/// frame saying why (code 1013, "try again later").
pub const MAX_VIEWERS: usize = 16;
/// The largest binary message: the recording is sent in pieces of at most
/// this size, so a viewer never holds a copy of the whole recording.
pub const PIECE_BYTES: usize = 256 * 1024;
/// The largest command a page may send.
pub const MAX_COMMAND_BYTES: usize = 64 * 1024;
/// A viewer that has not taken a message, or answered a ping, within this
/// time is dropped: its place in the recording is all it holds, but it
/// occupies one of the [`MAX_VIEWERS`] slots.
pub const VIEWER_TIMEOUT: Duration = Duration::from_secs(30);

struct Control {
    paused: bool,
    /// Simulated seconds per wall-clock second.
    speed: f64,
}

/// The recording as every viewer reads it: pieces shared by reference.
/// A restart begins a new generation (viewers are told to `reset`).
struct Recording {
    generation: u64,
    pieces: Vec<Bytes>,
}

impl Recording {
    fn push(&mut self, bytes: Vec<u8>) {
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
struct Cursor {
    generation: Option<u64>,
    next: usize,
    status: Option<Arc<String>>,
}

struct Shared {
    session: Mutex<Session>,
    control: Mutex<Control>,
    recording: Mutex<Recording>,
    status: Mutex<Arc<String>>,
    /// Bumped whenever the recording or the status changes.
    changed: watch::Sender<u64>,
    viewers: AtomicUsize,
    viewer_timeout: Duration,
    title: String,
    access: Access,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    fn status_of(&self, s: &Session) -> String {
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
    fn bump(&self) {
        self.changed.send_modify(|v| *v = v.wrapping_add(1));
    }
    /// Publishes the session's status to every viewer.
    fn send_status(&self, s: &Session) {
        *lock(&self.status) = Arc::new(self.status_of(s));
        self.bump();
    }
    /// Appends recorded bytes for every viewer.
    fn send_bytes(&self, b: Vec<u8>) {
        if !b.is_empty() {
            lock(&self.recording).push(b);
            self.bump();
        }
    }
    /// Starts a new recording (after a restart) from the session's bytes.
    fn send_new_recording(&self, s: &Session) {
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
    fn next_message(&self, cur: &mut Cursor) -> Option<Message> {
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

/// Options of the live server.
pub struct ServeOptions {
    /// The address to listen on: loopback unless the user asks otherwise.
    pub host: IpAddr,
    pub port: u16,
    /// Simulated seconds per wall-clock second at the start.
    pub speed: f64,
    pub paused: bool,
    /// See [`VIEWER_TIMEOUT`].
    pub viewer_timeout: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            host: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 8080,
            speed: 5.0,
            paused: false,
            viewer_timeout: VIEWER_TIMEOUT,
        }
    }
}

/// Where a started server listens and the token its URL carries.
#[derive(Clone, Debug)]
pub struct Endpoint {
    pub addr: SocketAddr,
    pub token: String,
}

impl Endpoint {
    /// The page's URL, token included: the one to open (and to print).
    pub fn url(&self) -> String {
        format!("http://{}/?token={}", self.addr, self.token)
    }
}

/// Who may make requests: the token, and the `Host` values that name
/// this server (any, when it listens beyond loopback: the token guards it).
struct Access {
    token: String,
    hosts: Option<Vec<String>>,
}

impl Access {
    fn new(addr: SocketAddr, token: String) -> Access {
        let ip = addr.ip();
        let hosts = ip.is_loopback().then(|| {
            let port = addr.port();
            let mut names = vec![format!("localhost:{port}"), SocketAddr::new(ip, port).to_string()];
            if port == 80 {
                names.push("localhost".into());
                names.push(match ip {
                    IpAddr::V4(v) => v.to_string(),
                    IpAddr::V6(v) => format!("[{v}]"),
                });
            }
            names
        });
        Access { token, hosts }
    }

    /// Why this request is refused, if it is.
    fn refusal(&self, req: &Request) -> Option<String> {
        let headers = req.headers();
        let host = headers
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .unwrap_or("");
        if let Some(hosts) = &self.hosts {
            if !hosts.iter().any(|h| h.eq_ignore_ascii_case(host)) {
                return Some(format!(
                    "Host `{}` does not name this server ({}); requests for other names are refused so that no other web site can reach it",
                    escape(host),
                    hosts.join(" or ")
                ));
            }
        }
        let token = req
            .uri()
            .query()
            .unwrap_or("")
            .split('&')
            .find_map(|kv| kv.strip_prefix("token="));
        if !token.is_some_and(|t| same(t.as_bytes(), self.token.as_bytes())) {
            return Some(
                "this server needs the token of the URL `forage serve` printed when it started (http://HOST:PORT/?token=...); open that URL".into(),
            );
        }
        if req.uri().path() == "/ws" {
            if let Some(origin) = origin_refusal(headers, host) {
                return Some(origin);
            }
        }
        None
    }
}

/// A WebSocket opened by a browser carries the origin of the page that
/// opened it: only the page served here may connect. (Scripts that send
/// no `Origin` need the token like everyone.)
fn origin_refusal(headers: &HeaderMap, host: &str) -> Option<String> {
    let origin = headers.get(header::ORIGIN)?;
    let own = format!("http://{host}");
    let o = origin.to_str().unwrap_or("");
    (!o.eq_ignore_ascii_case(&own)).then(|| {
        format!(
            "a WebSocket from origin `{}` is refused: only this server's own page ({own}) may connect",
            escape(o)
        )
    })
}

/// Compares in time independent of where the strings differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |d, (x, y)| d | (x ^ y)) == 0
}

/// Control characters of a header shown in a message, escaped.
fn escape(s: &str) -> String {
    s.chars().flat_map(char::escape_debug).take(200).collect()
}

/// 128 bits from the operating system's random source, as hex. (Not
/// simulation state: it only guards the server.)
fn new_token() -> Result<String, String> {
    let mut b = [0u8; 16];
    getrandom::fill(&mut b).map_err(|e| format!("cannot make a token: {e}"))?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

async fn check_access(State(s): State<Arc<Shared>>, req: Request, next: Next) -> Response {
    match s.access.refusal(&req) {
        Some(why) => (StatusCode::FORBIDDEN, format!("forage serve: {why}\n")).into_response(),
        None => next.run(req).await,
    }
}

/// Serves `session` until the process is stopped. `ready` is called with
/// the bound address and token once the server listens.
pub fn serve(session: Session, opts: ServeOptions, ready: impl FnOnce(&Endpoint)) -> Result<(), String> {
    serve_until(session, opts, ready, std::future::pending())
}

/// [`serve`], stopping when `stop` completes (tests use it).
pub fn serve_until(
    session: Session,
    opts: ServeOptions,
    ready: impl FnOnce(&Endpoint),
    stop: impl Future<Output = ()> + Send + 'static,
) -> Result<(), String> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the server: {e}"))?;
    rt.block_on(async move {
        let where_ = SocketAddr::new(opts.host, opts.port);
        let listener = tokio::net::TcpListener::bind(where_)
            .await
            .map_err(|e| format!("cannot listen on {where_}: {e}"))?;
        let addr = listener
            .local_addr()
            .map_err(|e| format!("cannot read the server address: {e}"))?;
        let endpoint = Endpoint {
            addr,
            token: new_token()?,
        };
        let title = format!("{} (live)", session.sim().scenario().name);
        let recording = Recording {
            generation: 0,
            pieces: Vec::new(),
        };
        let (changed, _) = watch::channel(0);
        let shared = Arc::new(Shared {
            control: Mutex::new(Control {
                paused: opts.paused,
                speed: opts.speed,
            }),
            recording: Mutex::new(recording),
            status: Mutex::new(Arc::new(String::new())),
            changed,
            viewers: AtomicUsize::new(0),
            viewer_timeout: opts.viewer_timeout,
            title,
            access: Access::new(addr, endpoint.token.clone()),
            session: Mutex::new(session),
        });
        {
            let s = lock(&shared.session);
            shared.send_new_recording(&s);
        }
        tokio::spawn(run_loop(shared.clone()));
        let app = Router::new()
            .route("/", get(index))
            .route("/scenario.toml", get(scenario_file))
            .route("/ws", get(ws_upgrade))
            .layer(axum::middleware::from_fn_with_state(shared.clone(), check_access))
            .with_state(shared);
        ready(&endpoint);
        // Commands and their replies are small messages: without NODELAY a
        // reply waits for the page's delayed ACK (about 40 ms each).
        let listener = axum::serve::ListenerExt::tap_io(listener, |tcp| {
            let _ = tcp.set_nodelay(true);
        });
        axum::serve(listener, app)
            .with_graceful_shutdown(stop)
            .await
            .map_err(|e| format!("the server stopped: {e}"))
    })
}

async fn index(State(s): State<Arc<Shared>>) -> Html<String> {
    Html(crate::html::live_page(&s.title))
}

async fn scenario_file(State(s): State<Arc<Shared>>) -> Response {
    let text = lock(&s.session).scenario_toml();
    match text {
        Ok(t) => (
            [
                (header::CONTENT_TYPE, "application/toml; charset=utf-8"),
                (
                    header::CONTENT_DISPOSITION,
                    "attachment; filename=\"session.toml\"",
                ),
            ],
            t,
        )
            .into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

/// A viewer's slot, given back when the connection ends.
struct Slot(Arc<Shared>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.viewers.fetch_sub(1, Ordering::SeqCst);
    }
}

async fn ws_upgrade(ws: WebSocketUpgrade, State(s): State<Arc<Shared>>) -> Response {
    let taken = s
        .viewers
        .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
            (n < MAX_VIEWERS).then_some(n + 1)
        })
        .is_ok();
    let ws = ws
        .max_message_size(MAX_COMMAND_BYTES)
        .max_frame_size(MAX_COMMAND_BYTES)
        .max_write_buffer_size(2 * PIECE_BYTES + (1 << 16));
    if !taken {
        return ws.on_upgrade(move |mut socket| async move {
            let reason = format!(
                "forage serve already has {MAX_VIEWERS} viewers, the most it serves at once; close one and reload"
            );
            let close = Message::Close(Some(CloseFrame {
                code: 1013,
                reason: reason.into(),
            }));
            let _ = tokio::time::timeout(s.viewer_timeout, socket.send(close)).await;
        });
    }
    let slot = Slot(s.clone());
    ws.on_upgrade(move |socket| viewer(socket, slot))
}

/// Steps the mission in real time at the chosen speed and publishes the frames.
async fn run_loop(shared: Arc<Shared>) {
    let mut iv = tokio::time::interval(Duration::from_millis(25));
    iv.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut last = Instant::now();
    let mut debt = 0.0f64;
    let mut last_status = Instant::now();
    let mut was_ended = None;
    loop {
        iv.tick().await;
        let now = Instant::now();
        let elapsed = (now - last).as_secs_f64().min(0.25);
        last = now;
        let (paused, speed) = {
            let c = lock(&shared.control);
            (c.paused, c.speed)
        };
        let mut s = lock(&shared.session);
        let dt = s.sim().scenario().dt;
        let mut out = Vec::new();
        // The changes made since the last tick, in one frame.
        if let Some(b) = s.flush() {
            out = b;
        }
        if paused || s.sim().ended().is_some() {
            debt = 0.0;
        } else {
            debt += elapsed * speed / dt;
            let n = debt.floor().min(20_000.0);
            debt -= n;
            for _ in 0..n as u64 {
                if let Some(b) = s.step() {
                    out.extend_from_slice(&b);
                }
                if s.sim().ended().is_some() {
                    break;
                }
            }
        }
        shared.send_bytes(out);
        let ended = s.sim().ended();
        if ended != was_ended || now - last_status > Duration::from_millis(500) {
            was_ended = ended;
            last_status = now;
            shared.send_status(&s);
        }
    }
}

/// Sends `m`, or gives up on a viewer that has not taken it in time.
async fn send(socket: &mut WebSocket, m: Message, limit: Duration) -> bool {
    matches!(tokio::time::timeout(limit, socket.send(m)).await, Ok(Ok(())))
}

async fn viewer(mut socket: WebSocket, slot: Slot) {
    let shared = slot.0.clone();
    let limit = shared.viewer_timeout;
    let mut changed = shared.changed.subscribe();
    let mut cur = Cursor::default();
    let mut ping = tokio::time::interval(limit / 3);
    let mut heard = Instant::now();
    loop {
        // Everything new, one message at a time: a viewer that reads slowly
        // falls behind in the shared recording, and costs nothing more.
        while let Some(m) = shared.next_message(&mut cur) {
            if !send(&mut socket, m, limit).await {
                return;
            }
        }
        tokio::select! {
            r = changed.changed() => {
                if r.is_err() {
                    return;
                }
            }
            _ = ping.tick() => {
                // A browser answers pings by itself; a client that never
                // reads never does, and gives its slot back.
                if heard.elapsed() > limit {
                    let reason = format!("forage serve: no answer for {} s", limit.as_secs_f64());
                    let close = Message::Close(Some(CloseFrame { code: 1008, reason: reason.into() }));
                    let _ = tokio::time::timeout(Duration::from_secs(1), socket.send(close)).await;
                    return;
                }
                if !send(&mut socket, Message::Ping(Bytes::new()), limit).await {
                    return;
                }
            }
            m = socket.recv() => {
                heard = Instant::now();
                let text = match m {
                    Some(Ok(Message::Text(t))) => t.to_string(),
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                    Some(Ok(_)) => continue,
                };
                if let Some(r) = command(&shared, &text) {
                    if !send(&mut socket, Message::Text(r.into()), limit).await {
                        return;
                    }
                }
            }
        }
    }
}

fn num(v: &Value, k: &str) -> Option<f64> {
    v.get(k).and_then(Value::as_f64).filter(|x| x.is_finite())
}

fn point(v: &Value, k: &str) -> Option<Vec2> {
    let a = v.get(k)?.as_array()?;
    match a.as_slice() {
        [x, y] => Some(Vec2::new(x.as_f64()?, y.as_f64()?)).filter(|p| p.x.is_finite() && p.y.is_finite()),
        _ => None,
    }
}

fn error(m: impl std::fmt::Display) -> Option<String> {
    Some(json!({"type": "error", "message": m.to_string()}).to_string())
}

fn ok(m: impl std::fmt::Display) -> Option<String> {
    Some(json!({"type": "ok", "message": m.to_string()}).to_string())
}

/// The seed a `restart` asks for: a whole number a scenario file can hold.
/// Anything else is refused with a reason, never replaced.
fn restart_seed(v: &Value) -> Result<u64, String> {
    let bad = |why: &str| {
        let shown: String = v.to_string().chars().take(60).collect();
        format!(
            "restart: seed {shown} {why}; give a whole number from 0 to {}",
            crate::session::MAX_SEED
        )
    };
    let seed = v.as_u64().ok_or_else(|| {
        bad(if v.is_number() {
            "is not a whole number of 0 or more"
        } else {
            "is not a number"
        })
    })?;
    check_seed(seed).map_err(|_| bad("is too large to save in a scenario file"))?;
    Ok(seed)
}

/// Carries out one command from a page; returns the reply for that page.
fn command(shared: &Shared, text: &str) -> Option<String> {
    let Ok(v) = serde_json::from_str::<Value>(text) else {
        return error("a command must be JSON");
    };
    let cmd = v.get("cmd").and_then(Value::as_str).unwrap_or("");
    let edit = match cmd {
        "pause" | "resume" => {
            lock(&shared.control).paused = cmd == "pause";
            let s = lock(&shared.session);
            shared.send_status(&s);
            return None;
        }
        "speed" => {
            let Some(x) = num(&v, "value").filter(|x| *x > 0.0 && *x <= 10_000.0) else {
                return error("speed needs a value in (0, 10000]");
            };
            lock(&shared.control).speed = x;
            let s = lock(&shared.session);
            shared.send_status(&s);
            return None;
        }
        "step" => {
            lock(&shared.control).paused = true;
            let mut s = lock(&shared.session);
            if s.sim().ended().is_some() {
                return error("the mission has ended; add a puck or restart");
            }
            // Steps until the next recorded frame.
            let mut out = s.flush().unwrap_or_default();
            loop {
                if let Some(b) = s.step() {
                    out.extend_from_slice(&b);
                    break;
                }
                if s.sim().ended().is_some() {
                    break;
                }
            }
            shared.send_bytes(out);
            shared.send_status(&s);
            return None;
        }
        "restart" => {
            let mut s = lock(&shared.session);
            let seed = match v.get("seed") {
                None => s.sim().scenario().seed,
                Some(x) => match restart_seed(x) {
                    Ok(seed) => seed,
                    Err(e) => return error(e),
                },
            };
            if let Err(e) = s.restart(seed) {
                return error(e);
            }
            shared.send_new_recording(&s);
            return ok(format!("restarted with seed {seed}"));
        }
        "add_puck" => {
            let (Some(kind), Some(x), Some(y)) =
                (v.get("kind").and_then(Value::as_u64), num(&v, "x"), num(&v, "y"))
            else {
                return error("add_puck needs kind, x and y");
            };
            Edit::AddPuck {
                kind: kind as usize,
                x,
                y,
            }
        }
        "add_obstacle" => {
            if let (Some(a), Some(b)) = (point(&v, "min"), point(&v, "max")) {
                Edit::AddObstacle(rect_obstacle(a, b))
            } else if let (Some(c), Some(r)) = (point(&v, "centre"), num(&v, "radius")) {
                Edit::AddObstacle(Obstacle::Circle { centre: c, radius: r })
            } else {
                return error("add_obstacle needs min and max, or centre and radius");
            }
        }
        "fail_robot" => {
            let Some(r) = v.get("robot").and_then(Value::as_u64) else {
                return error("fail_robot needs robot");
            };
            Edit::FailRobot(r as usize)
        }
        other => {
            let shown: String = other.chars().flat_map(char::escape_debug).take(60).collect();
            return error(format!("unknown command `{shown}`"));
        }
    };
    let mut s = lock(&shared.session);
    let what = match &edit {
        Edit::AddPuck { kind, x, y } => format!(
            "added a {} puck at ({x:.1}, {y:.1})",
            s.sim()
                .scenario()
                .kinds
                .get(*kind)
                .map_or("?", |k| k.name.as_str())
        ),
        Edit::AddObstacle(_) => "added an obstacle".to_string(),
        Edit::FailRobot(r) => format!("robot {r} failed"),
    };
    match s.apply(edit) {
        Ok(warning) => {
            // The run loop shows the change at its next tick (within 25 ms).
            shared.send_status(&s);
            let t = s.sim().time();
            match warning {
                None => ok(format!("t = {t:.1} s: {what}")),
                Some(w) => ok(format!("t = {t:.1} s: {what}; {w}")),
            }
        }
        Err(e) => error(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restart_seeds_a_scenario_file_cannot_hold_are_refused() {
        assert_eq!(restart_seed(&json!(7)), Ok(7));
        assert_eq!(restart_seed(&json!(i64::MAX)), Ok(i64::MAX as u64));
        for (bad, why) in [
            (json!(18446744073709551615u64), "too large"),
            (json!(9223372036854775808u64), "too large"),
            (json!(-1), "not a whole number"),
            (json!(1e30), "not a whole number"),
            (json!(2.5), "not a whole number"),
            (json!("x"), "not a number"),
            (json!(null), "not a number"),
        ] {
            let e = restart_seed(&bad).expect_err(&bad.to_string());
            assert!(e.contains(why) && e.contains("9223372036854775807"), "{bad}: {e}");
        }
    }

    #[test]
    fn tokens_compare_whole() {
        assert!(same(b"abc", b"abc"));
        assert!(!same(b"abc", b"abd"));
        assert!(!same(b"abc", b"ab"));
        assert!(!same(b"", b"a"));
    }
}
