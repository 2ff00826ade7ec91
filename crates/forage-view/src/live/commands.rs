//! The commands a page sends (JSON) and the replies: play controls,
//! restarts and live changes to the session.

use super::shared::{lock, Shared};
use crate::session::{check_seed, rect_obstacle};
use forage_core::geom::{Obstacle, Vec2};
use forage_core::id::{KindId, RobotId};
use forage_core::scenario::Change;
use serde_json::{json, Value};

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
pub(super) fn command(shared: &Shared, text: &str) -> Option<String> {
    let Ok(v) = serde_json::from_str::<Value>(text) else {
        return error("a command must be JSON");
    };
    let cmd = v.get("cmd").and_then(Value::as_str).unwrap_or("");
    let (change, what) = match cmd {
        "pause" | "resume" => {
            lock(&shared.control).paused = cmd == "pause";
            let s = lock(&shared.session);
            shared.send_status(&s);
            return None;
        }
        "speed" => {
            let Some(x) = num(&v, "value").filter(|x| super::speed_allowed(*x)) else {
                return error(format!("speed needs a value in (0, {}]", super::MAX_SPEED));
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
            let (Some(kind), Some(x), Some(y)) = (v.get("kind"), num(&v, "x"), num(&v, "y")) else {
                return error("add_puck needs kind, x and y");
            };
            let s = lock(&shared.session);
            // A kind index, or a kind's name (as Python's `inject` takes).
            let kind = match (kind.as_u64(), kind.as_str()) {
                (Some(k), _) => KindId::saturating(k),
                (None, Some(name)) => match forage_core::mission::change::kind_named(s.sim(), name) {
                    Ok(k) => k,
                    Err(e) => return error(e.to_string()),
                },
                (None, None) => return error("add_puck: kind is a kind index (0, 1, ...) or a kind's name"),
            };
            let sc = s.sim().scenario();
            let name = sc.kinds.get(kind.index()).map_or("?", |k| k.name.as_str());
            (
                Change::add_puck(sc, kind, Vec2::new(x, y)),
                format!("added a {name} puck at ({x:.1}, {y:.1})"),
            )
        }
        "add_obstacle" => {
            let o = if let (Some(a), Some(b)) = (point(&v, "min"), point(&v, "max")) {
                rect_obstacle(a, b)
            } else if let (Some(c), Some(r)) = (point(&v, "centre"), num(&v, "radius")) {
                Obstacle::Circle { centre: c, radius: r }
            } else {
                return error("add_obstacle needs min and max, or centre and radius");
            };
            (Change::AddObstacle(o), "added an obstacle".to_string())
        }
        "fail_robot" => {
            let Some(r) = v.get("robot").and_then(Value::as_u64) else {
                return error("fail_robot needs robot");
            };
            (
                Change::FailRobot {
                    robot: RobotId::saturating(r),
                },
                format!("robot {r} failed"),
            )
        }
        other => {
            let shown: String = other.chars().flat_map(char::escape_debug).take(60).collect();
            return error(format!("unknown command `{shown}`"));
        }
    };
    let mut s = lock(&shared.session);
    match s.apply(change) {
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
}
