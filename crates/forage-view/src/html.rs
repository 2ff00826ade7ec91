//! The viewer page: `assets/viewer.html` with its CSS and JS inlined, and
//! (for a replay file) the recording inside as base64, so the one file opens
//! from disk in any browser, with no server and no network.

/// The page template.
pub const PAGE: &str = include_str!("../assets/viewer.html");
/// The page's style sheet.
pub const CSS: &str = include_str!("../assets/viewer.css");
/// The page's script: the replay decoder, the renderer, the controls.
pub const JS: &str = include_str!("../assets/viewer.js");

fn page(mode: &str, data: &str, title: &str) -> String {
    // Data and code go in last, so nothing in them is taken as a placeholder.
    PAGE.replace("{{TITLE}}", &escape(title))
        .replace("{{MODE}}", mode)
        .replace("/*{{CSS}}*/", CSS)
        .replace("{{DATA}}", data)
        .replace("/*{{JS}}*/", &JS.replace("</script", "<\\/script"))
}

/// A self-contained page that plays `replay` (the bytes of a replay file).
pub fn replay_page(replay: &[u8], title: &str) -> String {
    page("replay", &base64(replay), title)
}

/// The live page: it connects back to the server's WebSocket.
pub fn live_page(title: &str) -> String {
    page("live", "", title)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 with padding.
pub fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(b.len().div_ceil(3) * 4 + b.len() / 57 + 1);
    for (i, c) in b.chunks(3).enumerate() {
        if i > 0 && i % 19 == 0 {
            o.push('\n');
        }
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        o.push(A[(n >> 18) as usize & 63] as char);
        o.push(A[(n >> 12) as usize & 63] as char);
        o.push(if c.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        o.push(if c.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    o
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_known_values() {
        assert_eq!(super::base64(b""), "");
        assert_eq!(super::base64(b"f"), "Zg==");
        assert_eq!(super::base64(b"fo"), "Zm8=");
        assert_eq!(super::base64(b"foobar"), "Zm9vYmFy");
    }
}
