//! A live server for tests: started on a free loopback port, stopped when
//! the handle is dropped; plain HTTP requests and WebSocket clients for it.
#![allow(dead_code)]

use forage_view::live::{Endpoint, ServeOptions};
use forage_view::replay::RecordOptions;
use forage_view::session::Session;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

pub struct Server {
    pub end: Endpoint,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

pub fn session(name: &str) -> Session {
    let (sc, text) = forage_scenario::load(name).unwrap();
    Session::new(sc, text, name, RecordOptions { every: 1 }).unwrap()
}

/// Serves `session` paused (nothing changes unless a test asks).
pub fn start(session: Session, viewer_timeout: Duration) -> Server {
    let (tx, rx) = std::sync::mpsc::channel();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let thread = std::thread::spawn(move || {
        let opts = ServeOptions {
            port: 0,
            paused: true,
            viewer_timeout,
            ..Default::default()
        };
        let r =
            forage_view::live::serve_until(session, opts, |end| tx.send(end.clone()).unwrap(), async move {
                let _ = stopped.await;
            });
        if let Err(e) = r {
            eprintln!("server: {e}");
        }
    });
    let end = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("the server starts");
    assert!(end.addr.ip().is_loopback());
    Server {
        end,
        stop: Some(stop),
        thread: Some(thread),
    }
}

/// Sends a raw HTTP/1.1 request (`head` holds the request line's path and
/// any extra header lines) and returns the status code and body.
pub fn http(s: &Server, path: &str, headers: &[(&str, &str)]) -> (u16, String) {
    let mut c = TcpStream::connect(s.end.addr).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let mut req = format!("GET {path} HTTP/1.1\r\nConnection: close\r\n");
    if !headers.iter().any(|(k, _)| k.eq_ignore_ascii_case("host")) {
        req += &format!("Host: {}\r\n", s.end.addr);
    }
    for (k, v) in headers {
        req += &format!("{k}: {v}\r\n");
    }
    req += "\r\n";
    c.write_all(req.as_bytes()).unwrap();
    let mut out = Vec::new();
    let _ = c.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).to_string();
    let code = text
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status in {text:?}"));
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_string();
    (code, body)
}

/// The headers of a WebSocket upgrade (the key is RFC 6455's example).
pub fn upgrade_headers(origin: &str) -> Vec<(&'static str, String)> {
    vec![
        ("Upgrade", "websocket".into()),
        ("Connection", "Upgrade".into()),
        ("Sec-WebSocket-Version", "13".into()),
        ("Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ==".into()),
        ("Origin", origin.into()),
    ]
}

/// A WebSocket client that completes the handshake and then never reads.
pub fn idle_viewer(s: &Server) -> TcpStream {
    let mut c = TcpStream::connect(s.end.addr).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let mut req = format!(
        "GET /ws?token={} HTTP/1.1\r\nHost: {}\r\n",
        s.end.token, s.end.addr
    );
    for (k, v) in upgrade_headers(&format!("http://{}", s.end.addr)) {
        req += &format!("{k}: {v}\r\n");
    }
    req += "\r\n";
    c.write_all(req.as_bytes()).unwrap();
    // Only the response's head: read byte by byte up to the blank line.
    let mut head = Vec::new();
    let mut b = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        c.read_exact(&mut b).expect("the upgrade response");
        head.push(b[0]);
    }
    let head = String::from_utf8_lossy(&head);
    assert!(head.starts_with("HTTP/1.1 101"), "{head}");
    c
}

pub type Ws = tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>>;

/// A WebSocket client with the page's origin and the token.
pub fn viewer(s: &Server) -> Ws {
    use tungstenite::client::IntoClientRequest;
    let mut req = format!("ws://{}/ws?token={}", s.end.addr, s.end.token)
        .into_client_request()
        .unwrap();
    req.headers_mut()
        .insert("Origin", format!("http://{}", s.end.addr).parse().unwrap());
    let (mut ws, _) = tungstenite::connect(req).expect("the page's own WebSocket is accepted");
    if let tungstenite::stream::MaybeTlsStream::Plain(t) = ws.get_mut() {
        t.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    }
    ws
}

/// Reads until a JSON text message satisfies `want`; returns it.
pub fn until_text(ws: &mut Ws, want: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
    let start = std::time::Instant::now();
    loop {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no such message in 30 s"
        );
        match ws.read().expect("a message") {
            tungstenite::Message::Text(t) => {
                let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap();
                if want(&v) {
                    return v;
                }
            }
            _ => continue,
        }
    }
}

pub fn send(ws: &mut Ws, text: &str) {
    ws.send(tungstenite::Message::Text(text.into())).unwrap();
}
