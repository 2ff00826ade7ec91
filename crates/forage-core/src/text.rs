//! Text from files shown in messages.
//!
//! A name, a value or a path read from a file can hold any character. Printed
//! raw, a newline in it starts what looks like a line of forage's own (a file
//! could forge `error: other.toml:1:1: ...`), and an ANSI escape rewrites the
//! terminal. Every message that quotes a file escapes it with [`escape`].

use std::borrow::Cow;

/// Whether `c` must not reach a terminal raw: control characters (newline,
/// carriage return, ESC, ...) and the Unicode bidirectional overrides that
/// reorder how a line reads.
pub fn is_unsafe(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `s` with every unsafe character written as a Rust-style escape (`\n`,
/// `\u{1b}`); unchanged (and not copied) when there is none.
pub fn escape(s: &str) -> Cow<'_, str> {
    escape_but(s, None)
}

/// [`escape`], except that `keep` passes through (e.g. `'\n'` in a message
/// whose lines were each escaped already).
pub fn escape_but(s: &str, keep: Option<char>) -> Cow<'_, str> {
    if !s.chars().any(|c| is_unsafe(c) && Some(c) != keep) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if is_unsafe(c) && Some(c) != keep {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(escape("plain `name` é"), "plain `name` é");
        assert!(matches!(escape("plain"), Cow::Borrowed(_)));
        assert_eq!(escape("a\nerror: x.toml:1:1: y"), "a\\nerror: x.toml:1:1: y");
        assert_eq!(escape("\u{1b}[31mred"), "\\u{1b}[31mred");
        assert_eq!(escape("r\rt\t\u{202e}"), "r\\rt\\t\\u{202e}");
        assert_eq!(escape_but("one\ntwo\u{7}", Some('\n')), "one\ntwo\\u{7}");
    }
}
