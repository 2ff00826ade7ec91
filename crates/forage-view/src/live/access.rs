//! Who may make requests: the per-run token, a `Host` naming this server
//! and, for a browser's WebSocket, the page's own origin.

use axum::extract::Request;
use axum::http::{header, HeaderMap};
use std::net::{IpAddr, SocketAddr};

/// Who may make requests: the token, and the `Host` values that name
/// this server (any, when it listens beyond loopback: the token guards it).
pub(super) struct Access {
    token: String,
    hosts: Option<Vec<String>>,
}

impl Access {
    pub(super) fn new(addr: SocketAddr, token: String) -> Access {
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
    pub(super) fn refusal(&self, req: &Request) -> Option<String> {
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
pub(super) fn escape(s: &str) -> String {
    s.chars().flat_map(char::escape_debug).take(200).collect()
}

/// 128 bits from the operating system's random source, as hex. (Not
/// simulation state: it only guards the server.)
pub(super) fn new_token() -> Result<String, String> {
    let mut b = [0u8; 16];
    getrandom::fill(&mut b).map_err(|e| format!("cannot make a token: {e}"))?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_compare_whole() {
        assert!(same(b"abc", b"abc"));
        assert!(!same(b"abc", b"abd"));
        assert!(!same(b"abc", b"ab"));
        assert!(!same(b"", b"a"));
    }
}
