//! `forage serve`: the viewer page on 127.0.0.1, with the mission running
//! live and streamed over a WebSocket as replay records.
//!
//! Protocol (see docs/viewer.md): the server sends binary messages that are
//! consecutive pieces of a replay file (the first one holds the header and
//! every frame so far), and JSON text messages `{"type": "status" | "reset"
//! | "ok" | "error", ...}`. The page sends JSON commands: `pause`, `resume`,
//! `step`, `speed` (`value`), `restart` (`seed`), `add_puck` (`kind`, `x`,
//! `y`), `add_obstacle` (`min` + `max`, or `centre` + `radius`),
//! `fail_robot` (`robot`).

use crate::session::{rect_obstacle, Edit, Session};
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use forage_core::geom::{Obstacle, Vec2};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use tokio::sync::broadcast;

#[derive(Clone, Debug)]
enum Out {
    Bytes(Arc<Vec<u8>>),
    Text(Arc<String>),
}

struct Control {
    paused: bool,
    /// Simulated seconds per wall-clock second.
    speed: f64,
}

struct Shared {
    session: Mutex<Session>,
    control: Mutex<Control>,
    tx: broadcast::Sender<Out>,
    title: String,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    fn status(&self, s: &Session) -> String {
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
    fn send_text(&self, t: String) {
        let _ = self.tx.send(Out::Text(Arc::new(t)));
    }
    fn send_bytes(&self, b: Vec<u8>) {
        if !b.is_empty() {
            let _ = self.tx.send(Out::Bytes(Arc::new(b)));
        }
    }
}

/// Options of the live server.
pub struct ServeOptions {
    pub port: u16,
    /// Simulated seconds per wall-clock second at the start.
    pub speed: f64,
    pub paused: bool,
}

/// Serves `session` until the process is stopped. `ready` is called with
/// the bound address once the server listens.
pub fn serve(session: Session, opts: ServeOptions, ready: impl FnOnce(SocketAddr)) -> Result<(), String> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the server: {e}"))?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(("127.0.0.1", opts.port))
            .await
            .map_err(|e| format!("cannot listen on 127.0.0.1:{}: {e}", opts.port))?;
        let addr = listener
            .local_addr()
            .map_err(|e| format!("cannot read the server address: {e}"))?;
        let (tx, _) = broadcast::channel(4096);
        let title = format!("{} (live)", session.sim().scenario().name);
        let shared = Arc::new(Shared {
            session: Mutex::new(session),
            control: Mutex::new(Control {
                paused: opts.paused,
                speed: opts.speed,
            }),
            tx,
            title,
        });
        tokio::spawn(run_loop(shared.clone()));
        let app = Router::new()
            .route("/", get(index))
            .route("/scenario.toml", get(scenario_file))
            .route("/ws", get(ws_upgrade))
            .with_state(shared);
        ready(addr);
        axum::serve(listener, app)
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
        Err(e) => (axum::http::StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

async fn ws_upgrade(ws: WebSocketUpgrade, State(s): State<Arc<Shared>>) -> Response {
    ws.on_upgrade(move |socket| client(socket, s))
}

/// Steps the mission in real time at the chosen speed and broadcasts the frames.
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
        // The changes made since the last tick, in one frame.
        if let Some(b) = s.flush() {
            shared.send_bytes(b);
        }
        if paused || s.sim().ended().is_some() {
            debt = 0.0;
        } else {
            debt += elapsed * speed / dt;
            let n = debt.floor().min(20_000.0);
            debt -= n;
            let mut out = Vec::new();
            for _ in 0..n as u64 {
                if let Some(b) = s.step() {
                    out.extend_from_slice(&b);
                }
                if s.sim().ended().is_some() {
                    break;
                }
            }
            shared.send_bytes(out);
        }
        let ended = s.sim().ended();
        if ended != was_ended || now - last_status > Duration::from_millis(500) {
            was_ended = ended;
            last_status = now;
            let st = shared.status(&s);
            shared.send_text(st);
        }
    }
}

async fn client(mut socket: WebSocket, shared: Arc<Shared>) {
    let (init, status, mut rx) = {
        let s = lock(&shared.session);
        (s.bytes().to_vec(), shared.status(&s), shared.tx.subscribe())
    };
    if socket.send(Message::Binary(init.into())).await.is_err() {
        return;
    }
    if socket.send(Message::Text(status.into())).await.is_err() {
        return;
    }
    loop {
        tokio::select! {
            m = rx.recv() => {
                let msg = match m {
                    Ok(Out::Bytes(b)) => Message::Binary(b.as_ref().clone().into()),
                    Ok(Out::Text(t)) => Message::Text(t.as_str().into()),
                    Err(broadcast::error::RecvError::Lagged(_)) => {
                        // Fell behind: start this client again from the whole recording.
                        let (bytes, fresh) = {
                            let s = lock(&shared.session);
                            (s.bytes().to_vec(), shared.tx.subscribe())
                        };
                        rx = fresh;
                        if socket.send(Message::Text(json!({"type": "reset"}).to_string().into())).await.is_err() {
                            return;
                        }
                        Message::Binary(bytes.into())
                    }
                    Err(broadcast::error::RecvError::Closed) => return,
                };
                if socket.send(msg).await.is_err() {
                    return;
                }
            }
            m = socket.recv() => {
                let text = match m {
                    Some(Ok(Message::Text(t))) => t.to_string(),
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                    Some(Ok(_)) => continue,
                };
                let reply = command(&shared, &text);
                if let Some(r) = reply {
                    if socket.send(Message::Text(r.into())).await.is_err() {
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
            shared.send_text(shared.status(&s));
            return None;
        }
        "speed" => {
            let Some(x) = num(&v, "value").filter(|x| *x > 0.0 && *x <= 10_000.0) else {
                return error("speed needs a value in (0, 10000]");
            };
            lock(&shared.control).speed = x;
            let s = lock(&shared.session);
            shared.send_text(shared.status(&s));
            return None;
        }
        "step" => {
            lock(&shared.control).paused = true;
            let mut s = lock(&shared.session);
            if s.sim().ended().is_some() {
                return error("the mission has ended; add a puck or restart");
            }
            // Steps until the next recorded frame.
            let mut out = Vec::new();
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
            shared.send_text(shared.status(&s));
            return None;
        }
        "restart" => {
            let seed = v.get("seed").and_then(Value::as_u64);
            let mut s = lock(&shared.session);
            let seed = seed.unwrap_or(s.sim().scenario().seed);
            if let Err(e) = s.restart(seed) {
                return error(e);
            }
            shared.send_text(json!({"type": "reset"}).to_string());
            shared.send_bytes(s.bytes().to_vec());
            shared.send_text(shared.status(&s));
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
        other => return error(format!("unknown command `{other}`")),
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
        Ok(()) => {
            // The run loop shows the change at its next tick (within 25 ms).
            shared.send_text(shared.status(&s));
            ok(format!("t = {:.1} s: {what}", s.sim().time()))
        }
        Err(e) => error(e),
    }
}
