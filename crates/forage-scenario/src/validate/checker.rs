//! The tools every section's validator uses: [`Checker`] collects each
//! problem with the dotted path of its field and hands back the default in
//! its place, so one run reports every problem in the file; [`Ctx`] is what
//! later sections need to know about the world checked so far.

use crate::file::{Point, RectFile};
use forage_core::geom::{Rect, Vec2};
use forage_core::id::KindId;
use forage_core::mission::change::rules;
use forage_core::scenario::Arena;

/// Upper bound on every count (robots, pucks): far beyond any mission
/// forage can run, low enough that nothing downstream overflows.
pub const MAX_COUNT: i64 = 10_000_000;

/// Collected problems: (dotted field path, message).
#[derive(Default)]
pub struct Checker {
    pub errs: Vec<(String, String)>,
}

pub(super) fn pt(p: Vec2) -> String {
    format!("({:?}, {:?})", p.x, p.y)
}

pub(super) fn list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Checker {
    pub(super) fn err(&mut self, path: impl Into<String>, msg: impl Into<String>) {
        self.errs.push((path.into(), msg.into()));
    }

    pub(super) fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.err(path, format!("must be a finite number, got {v:?}"));
            false
        }
    }

    /// A number > 0 (or the default when absent; the default on error too).
    pub(super) fn positive(&mut self, path: &str, v: Option<f64>, default: f64) -> f64 {
        match v {
            None => default,
            Some(v) if !self.finite(path, v) => default,
            Some(v) if v <= 0.0 => {
                self.err(path, format!("must be greater than 0, got {v:?}"));
                default
            }
            Some(v) => v,
        }
    }

    /// A number >= 0.
    pub(super) fn non_negative(&mut self, path: &str, v: Option<f64>, default: f64) -> f64 {
        match v {
            None => default,
            Some(v) if !self.finite(path, v) => default,
            Some(v) if v < 0.0 => {
                self.err(path, format!("must be 0 or more, got {v:?}"));
                default
            }
            Some(v) => v,
        }
    }

    /// An integer >= `min`.
    pub(super) fn count(&mut self, path: &str, v: Option<i64>, default: usize, min: i64) -> usize {
        match v {
            None => default,
            Some(v) if v < min => {
                self.err(path, format!("must be at least {min}, got {v:?}"));
                default
            }
            Some(v) if v > MAX_COUNT => {
                self.err(path, format!("must be at most {MAX_COUNT}, got {v}"));
                default
            }
            Some(v) => usize::try_from(v).unwrap_or(default),
        }
    }

    pub(super) fn point(&mut self, path: &str, Point(p): Point) -> Option<Vec2> {
        if p.iter().all(|c| c.is_finite()) {
            Some(Vec2::new(p[0], p[1]))
        } else {
            self.err(
                path,
                format!("coordinates must be finite numbers, got [{:?}, {:?}]", p[0], p[1]),
            );
            None
        }
    }

    /// One of a fixed set of keywords.
    pub(super) fn choice<T: Copy>(
        &mut self,
        path: &str,
        v: Option<&str>,
        default: T,
        options: &[(&str, T)],
    ) -> T {
        let Some(v) = v else { return default };
        match options.iter().find(|(n, _)| *n == v) {
            Some((_, t)) => *t,
            None => {
                let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
                self.err(
                    path,
                    format!("unknown value `{v}`; expected one of {}", list(&names)),
                );
                default
            }
        }
    }
}

/// What later checks need to know about the world built so far.
pub(super) struct Ctx {
    pub(super) arena: Arena,
    pub(super) kind_names: Vec<String>,
    pub(super) capacity: f64,
    pub(super) robot_radius: f64,
    /// How near a wall a robot's centre gets: its radius plus the avoid
    /// schema's safety margin, where the wall's push is at its maximum.
    pub(super) wall_keep: f64,
}

impl Ctx {
    pub(super) fn kind(&self, name: &str) -> Option<KindId> {
        self.kind_names.iter().position(|k| k == name).map(KindId::new)
    }
    pub(super) fn kinds_list(&self) -> String {
        let names: Vec<&str> = self.kind_names.iter().map(String::as_str).collect();
        if names.is_empty() {
            "none are defined; add a [[kinds]] table".to_string()
        } else {
            list(&names)
        }
    }
    /// Whether the circle lies wholly inside the arena (the rule a live
    /// change is held to as well).
    pub(super) fn circle_inside(&self, c: Vec2, r: f64) -> bool {
        rules::disc_inside(&self.arena.rect(), c, r)
    }
    pub(super) fn rect_inside(&self, r: &Rect) -> bool {
        rules::rect_inside(&self.arena.rect(), r)
    }
    pub(super) fn size(&self) -> String {
        format!("{} x {} m arena", self.arena.width, self.arena.height)
    }
}

pub(super) fn rect(c: &mut Checker, p: &str, r: &RectFile) -> Option<Rect> {
    let min = c.point(&format!("{p}.min"), r.min);
    let max = c.point(&format!("{p}.max"), r.max);
    let (min, max) = (min?, max?);
    if min.x >= max.x || min.y >= max.y {
        c.err(
            format!("{p}.max"),
            format!(
                "must be greater than min in both x and y, got min {} max {}",
                pt(min),
                pt(max)
            ),
        );
        return None;
    }
    Some(Rect { min, max })
}
