//! WALL and BOUNDARY lines as forage obstacles. MissionLab's walls are
//! lines of no thickness at any angle; forage's obstacles are circles and
//! axis-aligned rectangles. A line becomes rectangles [`THICKNESS`] thick:
//! one along a horizontal or vertical line, a staircase of them along a
//! slanted one (each step's corner within [`FINE_STEP`] of the line, so the
//! staircase stays within [`bound`] of it, and consecutive steps overlap so
//! that no robot slips between them; coarser steps if that many rectangles
//! would pass forage's obstacle limit). DOOR and GAP openings are cut out
//! of the boundaries they lie on before that, and so are the places where
//! an object or the start lies on a boundary (MissionLab's robots do not
//! sense boundaries, so nothing stopped them there).

use super::lex::Pos;
use super::parse::Pt;
use super::world::{Obstacle, Shape, Warning, World};
use super::{Boundaries, ImportOptions};
use forage_core::geom::{clip_segment, Rect, Vec2};
use std::collections::HashSet;

/// How thick an imported wall is, metres.
pub const THICKNESS: f64 = 0.2;
/// How far a staircase step's corner may be from its line, metres, unless
/// the obstacle limit asks for coarser steps.
pub const FINE_STEP: f64 = THICKNESS / 2.0;

/// How far from its line any point of a wall's rectangles may be, with
/// steps whose corners are within `step` of it: the corner, plus the
/// padding (half the thickness, at most sqrt 2 times that at a corner);
/// rounded up to the centimetre.
pub fn bound(step: f64) -> f64 {
    ((step + THICKNESS / 2.0 * std::f64::consts::SQRT_2) * 100.0).ceil() / 100.0
}
/// How near a line a DOOR or GAP must lie to open it, metres.
pub const OPENING_REACH: f64 = THICKNESS;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Wall,
    Boundary,
}

impl Source {
    fn keyword(self) -> &'static str {
        match self {
            Source::Wall => "WALL",
            Source::Boundary => "BOUNDARY",
        }
    }
}

/// One straight piece of a WALL or BOUNDARY polyline.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub a: (f64, f64),
    pub b: (f64, f64),
    /// Where its first point is written.
    pub at: Pos,
    /// The statement's line.
    pub line: usize,
    pub source: Source,
}

/// Adds the walls to `w`'s obstacles, openings cut out of the boundaries,
/// and the boundaries cut where a disc of `clear` (x, y, radius) lies on
/// them; staircase steps as fine as keeps the obstacles within
/// `max_obstacles` (down to [`FINE_STEP`]).
pub fn add(
    w: &mut World,
    segments: &[Segment],
    openings: &[(Pt, Pt, Pos, &'static str)],
    clear: &[(f64, f64, f64)],
    opts: &ImportOptions,
    max_obstacles: f64,
) {
    // The parts of each segment left, as intervals of its length.
    let mut left: Vec<Vec<(f64, f64)>> = segments.iter().map(|s| vec![(0.0, dist(s.a, s.b))]).collect();
    for (s, parts) in segments.iter().zip(left.iter_mut()) {
        if s.source != Source::Boundary {
            continue;
        }
        let before = parts.clone();
        for &(x, y, r) in clear {
            if let Some((t0, t1)) = near(s, (x, y), r + THICKNESS / 2.0 + 0.05) {
                *parts = subtract(parts, t0, t1);
            }
        }
        if *parts != before {
            w.warnings.push(Warning {
                at: s.at,
                text: "`BOUNDARY` cut where an object or the start lies on it: MissionLab's robots do not sense boundaries, so nothing stopped them there".into(),
            });
        }
    }
    for (a, b, at, kw) in openings {
        let mut opened = false;
        for (s, parts) in segments.iter().zip(left.iter_mut()) {
            if s.source != Source::Boundary {
                continue;
            }
            if let Some((t0, t1)) = overlap(s, (a.x, a.y), (b.x, b.y)) {
                // Widened by the padding the cut ends get, so that the way
                // through is as wide as the opening.
                *parts = subtract(parts, t0 - THICKNESS / 2.0, t1 + THICKNESS / 2.0);
                opened = true;
            }
        }
        if !opened {
            let why = if opts.boundaries == Boundaries::Drawn {
                "boundaries are not imported (--boundaries drawn)"
            } else {
                "it lies on no BOUNDARY"
            };
            w.warnings.push(Warning {
                at: *at,
                text: format!("`{kw}` opens nothing: {why}, and WALLs stay whole, as MissionLab's robots sense them whatever doors are marked on them; MissionLab uses it for doorway perception, which forage does not model"),
            });
        }
    }
    // The parts inside the mission area (widened by the padding; the
    // rectangles are cut to the area itself below).
    let h = THICKNESS / 2.0;
    let mut pieces: Vec<Piece> = Vec::new();
    for (i, (s, parts)) in segments.iter().zip(&left).enumerate() {
        let kw = s.source.keyword();
        let len = dist(s.a, s.b);
        if len == 0.0 {
            w.warnings.push(Warning {
                at: s.at,
                text: format!("`{kw}` segment of zero length: nothing to import"),
            });
            continue;
        }
        let (ux, uy) = ((s.b.0 - s.a.0) / len, (s.b.1 - s.a.1) / len);
        let before = pieces.len();
        for &(t0, t1) in parts {
            let p = (s.a.0 + ux * t0, s.a.1 + uy * t0);
            let q = (s.a.0 + ux * t1, s.a.1 + uy * t1);
            if let Some((p, q)) = clip_line(p, q, [-h, -h, w.width + h, w.height + h]) {
                pieces.push((i, p, q));
            }
        }
        let outside = [s.a, s.b]
            .iter()
            .any(|&(x, y)| x < 0.0 || y < 0.0 || x > w.width || y > w.height);
        if outside {
            let text = if pieces.len() == before && !parts.is_empty() {
                format!("`{kw}` outside the mission area: not imported")
            } else {
                format!("`{kw}` partly outside the mission area: the part outside is not imported")
            };
            w.warnings.push(Warning { at: s.at, text });
        }
    }
    // The finest steps whose rectangles fit the limit.
    let budget = max_obstacles - w.obstacles.len() as f64;
    let total = |step: f64| {
        pieces
            .iter()
            .map(|(_, p, q)| steps(*p, *q, step) as f64)
            .sum::<f64>()
    };
    let mut step = FINE_STEP;
    // (A step as long as the arena makes one rectangle a piece.)
    while total(step) > budget && step < w.width.max(w.height) {
        step *= 2.0;
    }
    let mut slanted = vec![false; segments.len()];
    let mut seen: HashSet<[u64; 4]> = w
        .obstacles
        .iter()
        .filter_map(|o| match o.shape {
            Shape::Rect { x0, y0, x1, y1 } => Some([x0, y0, x1, y1].map(f64::to_bits)),
            Shape::Circle { .. } => None,
        })
        .collect();
    for (i, p, q) in pieces {
        let s = &segments[i];
        for (k, r) in staircase(p, q, step) {
            slanted[i] |= k > 1;
            if let Some(c) = clip(r, w.width, w.height) {
                if seen.insert(c.map(f64::to_bits)) {
                    w.obstacles.push(Obstacle {
                        shape: Shape::Rect {
                            x0: c[0],
                            y0: c[1],
                            x1: c[2],
                            y1: c[3],
                        },
                        line: s.line,
                        from: s.source.keyword(),
                    });
                }
            }
        }
    }
    for (s, _) in segments.iter().zip(&slanted).filter(|(_, sl)| **sl) {
        w.warnings.push(Warning {
            at: s.at,
            text: format!(
                "slanted `{}`: imported as a staircase of axis-aligned rectangles (forage's obstacles are circles and axis-aligned rectangles) within {} m of the line{}",
                s.source.keyword(),
                bound(step),
                if step > FINE_STEP {
                    " (steps coarser than the usual so that the walls stay within forage's obstacle limit)"
                } else {
                    ""
                }
            ),
        });
    }
}

/// A stretch of a segment (its index) to be made rectangles: from, to.
type Piece = (usize, (f64, f64), (f64, f64));

/// The part of the line `p`-`q` inside `r` = [x0, y0, x1, y1], if any.
fn clip_line(p: (f64, f64), q: (f64, f64), r: [f64; 4]) -> Option<((f64, f64), (f64, f64))> {
    let rect = Rect {
        min: Vec2::new(r[0], r[1]),
        max: Vec2::new(r[2], r[3]),
    };
    let (t0, t1) = clip_segment(Vec2::new(p.0, p.1), Vec2::new(q.0, q.1), &rect)?;
    let at = |t: f64| (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
    (t0 < t1).then_some((at(t0), at(t1)))
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// The stretch of `s` (as distances from its first point) that the opening
/// `a`-`b` covers, if the opening lies along it.
fn overlap(s: &Segment, a: (f64, f64), b: (f64, f64)) -> Option<(f64, f64)> {
    let len = dist(s.a, s.b);
    if len == 0.0 {
        return None;
    }
    let (ux, uy) = ((s.b.0 - s.a.0) / len, (s.b.1 - s.a.1) / len);
    let along = |p: (f64, f64)| (p.0 - s.a.0) * ux + (p.1 - s.a.1) * uy;
    let across = |p: (f64, f64)| ((p.0 - s.a.0) * uy - (p.1 - s.a.1) * ux).abs();
    if across(a) > OPENING_REACH || across(b) > OPENING_REACH {
        return None;
    }
    let (t0, t1) = (along(a).min(along(b)).max(0.0), along(a).max(along(b)).min(len));
    (t1 > t0).then_some((t0, t1))
}

/// The stretch of `s` within `reach` of the point `c`, if any.
fn near(s: &Segment, c: (f64, f64), reach: f64) -> Option<(f64, f64)> {
    let len = dist(s.a, s.b);
    if len == 0.0 {
        return None;
    }
    let (ux, uy) = ((s.b.0 - s.a.0) / len, (s.b.1 - s.a.1) / len);
    let along = (c.0 - s.a.0) * ux + (c.1 - s.a.1) * uy;
    let across = ((c.0 - s.a.0) * uy - (c.1 - s.a.1) * ux).abs();
    if across >= reach {
        return None;
    }
    let half = (reach * reach - across * across).sqrt();
    let (t0, t1) = ((along - half).max(0.0), (along + half).min(len));
    (t1 > t0).then_some((t0, t1))
}

/// `parts` without the interval `t0..t1`.
fn subtract(parts: &[(f64, f64)], t0: f64, t1: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(a, b) in parts {
        if t1 <= a || t0 >= b {
            out.push((a, b));
            continue;
        }
        if t0 > a {
            out.push((a, t0));
        }
        if t1 < b {
            out.push((t1, b));
        }
    }
    out
}

/// The rectangles of a wall along `p`-`q`: `(steps, [x0, y0, x1, y1])` for
/// each. A line of slope dy/dx cut into k pieces has pieces of a x b =
/// |dx|/k x |dy|/k, whose bounding box reaches ab/sqrt(a^2 + b^2) =
/// |dx||dy| / (k L) from the line; k is the least that keeps this within
/// `step`. Each box is padded by half the thickness.
pub fn staircase(p: (f64, f64), q: (f64, f64), step: f64) -> Vec<(usize, [f64; 4])> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let h = THICKNESS / 2.0;
    let k = steps(p, q, step);
    (0..k)
        .map(|i| {
            let (f0, f1) = (i as f64 / k as f64, (i + 1) as f64 / k as f64);
            let (ax, ay) = (p.0 + dx * f0, p.1 + dy * f0);
            let (bx, by) = (p.0 + dx * f1, p.1 + dy * f1);
            (
                k,
                [ax.min(bx) - h, ay.min(by) - h, ax.max(bx) + h, ay.max(by) + h],
            )
        })
        .collect()
}

/// How many steps [`staircase`] makes of `p`-`q`: at most 2^20, far past
/// what the obstacle limit lets through (the caller coarsens the steps
/// until it does).
fn steps(p: (f64, f64), q: (f64, f64), step: f64) -> usize {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return 1;
    }
    ((dx.abs() * dy.abs() / (len * step))
        .ceil()
        .min((1u32 << 20) as f64) as usize)
        .max(1)
}

/// `r` cut to the arena, if anything of it is left.
fn clip(r: [f64; 4], width: f64, height: f64) -> Option<[f64; 4]> {
    let c = [r[0].max(0.0), r[1].max(0.0), r[2].min(width), r[3].min(height)];
    (c[2] - c[0] > 1e-9 && c[3] - c[1] > 1e-9).then_some(c)
}

/// How far `(x, y)` is from the nearest obstacle and the arena's edge.
pub fn clearance(w: &World, x: f64, y: f64) -> f64 {
    let d = x.min(y).min(w.width - x).min(w.height - y);
    w.obstacles.iter().fold(d, |d, o| d.min(surface(o, x, y)))
}

/// How far `(x, y)` is from an obstacle's surface (0 inside a rectangle,
/// negative inside a circle).
pub fn surface(o: &Obstacle, x: f64, y: f64) -> f64 {
    match o.shape {
        Shape::Circle { x: cx, y: cy, r } => (x - cx).hypot(y - cy) - r,
        Shape::Rect { x0, y0, x1, y1 } => {
            let dx = (x0 - x).max(x - x1).max(0.0);
            let dy = (y0 - y).max(y - y1).max(0.0);
            dx.hypot(dy)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance from a point to the infinite line through p and q.
    fn off_line(p: (f64, f64), q: (f64, f64), x: f64, y: f64) -> f64 {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        ((x - p.0) * dy - (y - p.1) * dx).abs() / dx.hypot(dy)
    }

    #[test]
    fn a_staircase_stays_near_its_line_and_has_no_gaps() {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            let p = (next() * 50.0, next() * 50.0);
            let q = (next() * 50.0, next() * 50.0);
            let step = [FINE_STEP, 0.4, 3.0][(next() * 3.0) as usize % 3];
            let steps = staircase(p, q, step);
            for (_, r) in &steps {
                for (x, y) in [(r[0], r[1]), (r[0], r[3]), (r[2], r[1]), (r[2], r[3])] {
                    assert!(off_line(p, q, x, y) <= bound(step) + 1e-9);
                }
            }
            // Consecutive steps overlap by at least the thickness in x or y
            // where they meet, so the wall has no crack.
            for pair in steps.windows(2) {
                let (a, b) = (pair[0].1, pair[1].1);
                let ox = a[2].min(b[2]) - a[0].max(b[0]);
                let oy = a[3].min(b[3]) - a[1].max(b[1]);
                assert!(ox >= THICKNESS - 1e-9 && oy >= THICKNESS - 1e-9, "{a:?} {b:?}");
            }
            // The line's every point is inside some step.
            for i in 0..=20 {
                let f = i as f64 / 20.0;
                let (x, y) = (p.0 + (q.0 - p.0) * f, p.1 + (q.1 - p.1) * f);
                assert!(steps
                    .iter()
                    .any(|(_, r)| r[0] <= x && x <= r[2] && r[1] <= y && y <= r[3]));
            }
        }
        assert_eq!(
            staircase((1.0, 1.0), (5.0, 1.0), FINE_STEP),
            [(1, [0.9, 0.9, 5.1, 1.1])]
        );
        assert_eq!(bound(FINE_STEP), 0.25);
    }

    #[test]
    fn openings_cut_intervals() {
        assert_eq!(subtract(&[(0.0, 10.0)], 2.0, 3.0), [(0.0, 2.0), (3.0, 10.0)]);
        assert_eq!(
            subtract(&[(0.0, 2.0), (3.0, 10.0)], 1.0, 4.0),
            [(0.0, 1.0), (4.0, 10.0)]
        );
        assert_eq!(subtract(&[(0.0, 10.0)], -1.0, 11.0), []);
        let s = Segment {
            a: (0.0, 5.0),
            b: (10.0, 5.0),
            at: Pos { line: 1, column: 1 },
            line: 1,
            source: Source::Boundary,
        };
        assert_eq!(overlap(&s, (4.0, 5.1), (6.0, 4.9)), Some((4.0, 6.0)));
        assert_eq!(overlap(&s, (4.0, 5.5), (6.0, 5.5)), None);
        assert_eq!(overlap(&s, (12.0, 5.0), (14.0, 5.0)), None);
        // A disc of reach 1 centred 0.6 m off the line covers 0.8 m each way.
        let (t0, t1) = near(&s, (3.0, 5.6), 1.0).unwrap();
        assert!((t0 - 2.2).abs() < 1e-12 && (t1 - 3.8).abs() < 1e-12);
        assert_eq!(near(&s, (3.0, 6.0), 1.0), None);
        let r = [0.0, 0.0, 10.0, 10.0];
        assert_eq!(
            clip_line((-5.0, 5.0), (15.0, 5.0), r),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(
            clip_line((-5.0, -5.0), (5.0, 5.0), r),
            Some(((0.0, 0.0), (5.0, 5.0)))
        );
        assert_eq!(
            clip_line((2.0, 2.0), (3.0, 3.0), r),
            Some(((2.0, 2.0), (3.0, 3.0)))
        );
        assert_eq!(clip_line((-5.0, 11.0), (15.0, 11.0), r), None);
        assert_eq!(clip_line((12.0, 0.0), (20.0, 8.0), r), None);
    }
}
