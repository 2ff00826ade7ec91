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

/// At most this many problems are reported for one field (its path with
/// the indices left out: `homes[].position`), and at most this many in all;
/// the rest are counted and summed up as "and N more like this", so a file
/// of a million mistakes costs a screenful, not a million lines.
pub const MAX_PER_FIELD: usize = 100;
pub const MAX_SHOWN: usize = 100;

/// Collected problems: (dotted field path, message), at most
/// [`MAX_PER_FIELD`] per field and [`MAX_SHOWN`] in all; [`Checker::finish`]
/// adds one line per field for the problems left out.
#[derive(Default)]
pub struct Checker {
    errs: Vec<(String, String)>,
    /// Per field pattern: problems found, and the path of the first one
    /// left out (where its "and N more" line is placed), with how many.
    fields: std::collections::BTreeMap<String, (usize, Option<String>, usize)>,
    left_out: usize,
    /// The last path counted and its pattern.
    last: (String, String),
}

/// A number as a message shows it: short, whatever its size (`1e308`, not
/// 309 digits; `0.1`, not `0.1000000000000000055511151231257827`).
#[derive(Clone, Copy)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Display is the shortest text that reads back as the number, but
        // never uses an exponent; past 16 characters Debug's exponent form
        // is shorter.
        let plain = format!("{}", self.0);
        if plain.len() <= 16 {
            f.write_str(&plain)
        } else {
            write!(f, "{:?}", self.0)
        }
    }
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

/// A field's path with its indices left out: `homes[12].position` ->
/// `homes[].position`, so the problems of every home count as one field.
pub fn pattern(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for ch in path.chars() {
        match ch {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(ch),
        }
    }
    out
}

impl Checker {
    pub(super) fn err(&mut self, path: impl Into<String>, msg: impl Into<String>) {
        let path = path.into();
        if self.keep(&path) {
            self.errs.push((path, msg.into()));
        }
    }

    /// [`Checker::err`] whose message is only built when it will be shown:
    /// for checks that may fail millions of times (pairs of homes).
    pub(super) fn err_with(&mut self, path: &str, msg: impl FnOnce() -> String) {
        if self.keep(path) {
            self.errs.push((path.to_string(), msg()));
        }
    }

    /// Counts a problem at `path`; whether it is one to show.
    fn keep(&mut self, path: &str) -> bool {
        // The same path again (one home overlapping many): no new pattern.
        if self.last.0 != path {
            self.last = (path.to_string(), pattern(path));
        }
        if !self.fields.contains_key(&self.last.1) {
            self.fields.insert(self.last.1.clone(), (0, None, 0));
        }
        let Some(field) = self.fields.get_mut(&self.last.1) else {
            return false;
        };
        field.0 += 1;
        if field.0 <= MAX_PER_FIELD && self.errs.len() < MAX_SHOWN {
            return true;
        }
        if field.1.is_none() {
            field.1 = Some(path.to_string());
        }
        field.2 += 1;
        self.left_out += 1;
        false
    }

    /// Whether no problem was found (shown or left out).
    pub(super) fn is_clean(&self) -> bool {
        self.errs.is_empty() && self.left_out == 0
    }

    /// The problems to report: those kept, then for each field with some
    /// left out, one line at the first of them saying how many.
    pub fn finish(self) -> Vec<(String, String)> {
        let mut out = self.errs;
        for (field, (_, first, n)) in self.fields {
            if let Some(first) = first {
                out.push((
                    first,
                    format!(
                        "and {} more like this ({field}); only the first {MAX_PER_FIELD} of a field and {MAX_SHOWN} in all are listed",
                        crate::limits::num(n as f64)
                    ),
                ));
            }
        }
        out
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
    /// Each kind's index by name (the first of a name defined twice).
    pub(super) kind_index: std::collections::HashMap<String, usize>,
    pub(super) capacity: f64,
    pub(super) robot_radius: f64,
    /// How near a wall a robot's centre gets: its radius plus the avoid
    /// schema's safety margin, where the wall's push is at its maximum.
    pub(super) wall_keep: f64,
}

impl Ctx {
    pub(super) fn kind(&self, name: &str) -> Option<KindId> {
        self.kind_index.get(name).copied().map(KindId::new)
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
        format!(
            "{} x {} m arena",
            Short(self.arena.width),
            Short(self.arena.height)
        )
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
