//! Rate-limited warnings: a flood of bad messages from one robot must not
//! flood the terminal. Each (robot, kind) speaks at most once per period;
//! the next line it speaks says how many were held back.

use std::collections::BTreeMap;

/// Seconds between two warnings of one kind about one robot.
pub const WARN_EVERY_S: f64 = 5.0;

#[derive(Clone, Debug, Default)]
pub struct Throttle {
    /// (robot, kind) -> (when it last spoke, how many it held back since).
    last: BTreeMap<(u32, &'static str), (f64, u64)>,
}

impl Throttle {
    /// The line to print for this warning at `now_s`, or `None` if it is
    /// held back.
    pub fn warn(
        &mut self,
        now_s: f64,
        robot: u32,
        kind: &'static str,
        message: impl FnOnce() -> String,
    ) -> Option<String> {
        let e = self.last.entry((robot, kind)).or_insert((f64::NEG_INFINITY, 0));
        if now_s - e.0 < WARN_EVERY_S {
            e.1 += 1;
            return None;
        }
        let held = std::mem::take(&mut e.1);
        let since = now_s - std::mem::replace(&mut e.0, now_s);
        Some(if held > 0 {
            format!("{} ({held} more like it in the last {since:.0} s)", message())
        } else {
            message()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_robot_and_kind_per_period() {
        let mut t = Throttle::default();
        assert_eq!(t.warn(0.0, 1, "stale", || "a".into()).as_deref(), Some("a"));
        assert_eq!(t.warn(1.0, 1, "stale", || "b".into()), None);
        assert_eq!(t.warn(2.0, 1, "stale", || "c".into()), None);
        // Another robot, another kind: not held back.
        assert!(t.warn(2.0, 2, "stale", || "d".into()).is_some());
        assert!(t.warn(2.0, 1, "malformed", || "e".into()).is_some());
        let line = t.warn(5.5, 1, "stale", || "f".into()).unwrap();
        assert_eq!(line, "f (2 more like it in the last 6 s)");
        assert_eq!(t.warn(6.0, 1, "stale", || "g".into()), None);
    }
}
