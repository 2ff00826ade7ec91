//! The server: HTTP routes behind the access check, the run loop that
//! steps the mission in real time, and one task per viewer.

use super::access::{new_token, Access};
use super::commands::command;
use super::shared::{lock, Control, Cursor, Recording, Shared};
use super::{MAX_COMMAND_BYTES, MAX_VIEWERS, PIECE_BYTES, VIEWER_TIMEOUT};
use crate::session::Session;
use axum::body::Bytes;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::future::Future;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::watch;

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
