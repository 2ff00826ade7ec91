//! Plane geometry in metres: a small `Vec2` and the shapes of the world.

use serde::Serialize;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A point or a vector in the arena plane (metres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }
    pub fn from_angle(theta: f64) -> Self {
        Vec2::new(theta.cos(), theta.sin())
    }
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    pub fn norm_sq(self) -> f64 {
        self.dot(self)
    }
    pub fn norm(self) -> f64 {
        self.norm_sq().sqrt()
    }
    pub fn dist(self, o: Vec2) -> f64 {
        (self - o).norm()
    }
    pub fn dist_sq(self, o: Vec2) -> f64 {
        (self - o).norm_sq()
    }
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }
    /// The unit vector in this direction, or zero for a (near) zero vector.
    pub fn normalized(self) -> Vec2 {
        let n = self.norm();
        if n > 1e-12 {
            self * (1.0 / n)
        } else {
            Vec2::ZERO
        }
    }
    /// This vector shortened to at most `max` long.
    pub fn clamp_len(self, max: f64) -> Vec2 {
        let n = self.norm();
        if n > max && n > 0.0 {
            self * (max / n)
        } else {
            self
        }
    }
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl SubAssign for Vec2 {
    fn sub_assign(&mut self, o: Vec2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}
impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}
impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// An axis-aligned rectangle `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rect {
    pub min: Vec2,
    pub max: Vec2,
}

impl Rect {
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
    /// The point of the rectangle nearest to `p` (p itself when inside).
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        Vec2::new(
            p.x.clamp(self.min.x, self.max.x),
            p.y.clamp(self.min.y, self.max.y),
        )
    }
    /// This rectangle shrunk by `d` on every side.
    pub fn shrink(&self, d: f64) -> Rect {
        Rect {
            min: self.min + Vec2::new(d, d),
            max: self.max - Vec2::new(d, d),
        }
    }
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }
}

/// A solid obstacle: robots neither enter it nor see pucks through it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum Obstacle {
    Circle { centre: Vec2, radius: f64 },
    Rect { rect: Rect },
}

impl Obstacle {
    /// Signed distance from `p` to the obstacle's surface (negative inside),
    /// and the outward unit normal at the nearest surface point.
    pub fn surface(&self, p: Vec2) -> (f64, Vec2) {
        match *self {
            Obstacle::Circle { centre, radius } => {
                let d = p - centre;
                let n = d.norm();
                let normal = if n > 1e-12 {
                    d * (1.0 / n)
                } else {
                    Vec2::new(1.0, 0.0)
                };
                (n - radius, normal)
            }
            Obstacle::Rect { rect } => {
                if rect.contains(p) {
                    // Inside: distance to the nearest side, pushing out through it.
                    let candidates = [
                        (p.x - rect.min.x, Vec2::new(-1.0, 0.0)),
                        (rect.max.x - p.x, Vec2::new(1.0, 0.0)),
                        (p.y - rect.min.y, Vec2::new(0.0, -1.0)),
                        (rect.max.y - p.y, Vec2::new(0.0, 1.0)),
                    ];
                    let mut best = candidates[0];
                    for c in &candidates[1..] {
                        if c.0 < best.0 {
                            best = *c;
                        }
                    }
                    (-best.0, best.1)
                } else {
                    let q = rect.closest_point(p);
                    let d = p - q;
                    (d.norm(), d.normalized())
                }
            }
        }
    }

    /// Whether the segment `a`-`b` passes through the obstacle.
    pub fn blocks_segment(&self, a: Vec2, b: Vec2) -> bool {
        match *self {
            Obstacle::Circle { centre, radius } => segment_point_dist(a, b, centre) < radius,
            Obstacle::Rect { rect } => segment_hits_rect(a, b, &rect),
        }
    }

    /// The same obstacle moved by `by`.
    pub fn translated(&self, by: Vec2) -> Obstacle {
        match *self {
            Obstacle::Circle { centre, radius } => Obstacle::Circle {
                centre: centre + by,
                radius,
            },
            Obstacle::Rect { rect } => Obstacle::Rect {
                rect: Rect {
                    min: rect.min + by,
                    max: rect.max + by,
                },
            },
        }
    }

    /// The bounding box, for placing the obstacle in a grid or checking the arena.
    pub fn bounds(&self) -> Rect {
        match *self {
            Obstacle::Circle { centre, radius } => Rect {
                min: centre - Vec2::new(radius, radius),
                max: centre + Vec2::new(radius, radius),
            },
            Obstacle::Rect { rect } => rect,
        }
    }
}

/// A part of the arena: a disc or an axis-aligned rectangle. Homes are
/// regions (a disc, or a strip like ARGoS's nest), and so are the areas
/// random pucks are drawn from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum Region {
    Disc { centre: Vec2, radius: f64 },
    Rect { rect: Rect },
}

impl Region {
    /// The disc's centre or the rectangle's middle.
    pub fn centre(&self) -> Vec2 {
        match *self {
            Region::Disc { centre, .. } => centre,
            Region::Rect { rect } => (rect.min + rect.max) * 0.5,
        }
    }

    /// The largest distance from the centre to a point of the region.
    pub fn extent(&self) -> f64 {
        match *self {
            Region::Disc { radius, .. } => radius,
            Region::Rect { rect } => 0.5 * Vec2::new(rect.width(), rect.height()).norm(),
        }
    }

    pub fn contains(&self, p: Vec2) -> bool {
        match *self {
            Region::Disc { centre, radius } => p.dist(centre) <= radius,
            Region::Rect { rect } => rect.contains(p),
        }
    }

    /// Distance from `p` to the nearest point of the region (0 inside).
    pub fn distance(&self, p: Vec2) -> f64 {
        match *self {
            Region::Disc { centre, radius } => (p.dist(centre) - radius).max(0.0),
            Region::Rect { rect } => p.dist(rect.closest_point(p)),
        }
    }

    pub fn area(&self) -> f64 {
        match *self {
            Region::Disc { radius, .. } => std::f64::consts::PI * radius * radius,
            Region::Rect { rect } => rect.width() * rect.height(),
        }
    }

    /// The bounding box.
    pub fn bounds(&self) -> Rect {
        match *self {
            Region::Disc { centre, radius } => Rect {
                min: centre - Vec2::new(radius, radius),
                max: centre + Vec2::new(radius, radius),
            },
            Region::Rect { rect } => rect,
        }
    }

    /// The same region moved by `by`.
    pub fn translated(&self, by: Vec2) -> Region {
        match *self {
            Region::Disc { centre, radius } => Region::Disc {
                centre: centre + by,
                radius,
            },
            Region::Rect { rect } => Region::Rect {
                rect: Rect {
                    min: rect.min + by,
                    max: rect.max + by,
                },
            },
        }
    }

    /// The region grown by `d` on every side (a rectangle stays a
    /// rectangle: its corners are not rounded).
    pub fn grown(&self, d: f64) -> Region {
        match *self {
            Region::Disc { centre, radius } => Region::Disc {
                centre,
                radius: radius + d,
            },
            Region::Rect { rect } => Region::Rect {
                rect: rect.shrink(-d),
            },
        }
    }

    /// A point drawn uniformly from the region.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> Vec2 {
        use rand::RngExt;
        match *self {
            Region::Disc { centre, radius } => {
                // sqrt of a uniform radius fraction: uniform over the area.
                let r = radius * rng.random_range(0.0..=1.0f64).sqrt();
                centre + Vec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU)) * r
            }
            Region::Rect { rect } => Vec2::new(
                rng.random_range(rect.min.x..=rect.max.x),
                rng.random_range(rect.min.y..=rect.max.y),
            ),
        }
    }

    /// Where a robot of `radius` at `from` heads to enter the region: the
    /// centre of a disc (as the dissertation's homes), or the nearest point
    /// of a rectangle at least `radius` inside it (a strip is entered
    /// straight on, not at its middle).
    pub fn goal_from(&self, from: Vec2, radius: f64) -> Vec2 {
        match *self {
            Region::Disc { centre, .. } => centre,
            Region::Rect { rect } => {
                let m = radius.min(0.5 * rect.width()).min(0.5 * rect.height());
                rect.shrink(m).closest_point(from)
            }
        }
    }

    /// Whether the region overlaps a disc of `radius` at `p` by more than
    /// touching.
    pub fn overlaps_disc(&self, p: Vec2, radius: f64) -> bool {
        match *self {
            Region::Disc { centre, radius: r } => centre.dist(p) < r + radius,
            Region::Rect { rect } => p.dist(rect.closest_point(p)) < radius,
        }
    }

    /// Whether two regions overlap by more than touching.
    pub fn overlaps(&self, other: &Region) -> bool {
        match (*self, *other) {
            (_, Region::Disc { centre, radius }) => self.overlaps_disc(centre, radius),
            (Region::Disc { centre, radius }, _) => other.overlaps_disc(centre, radius),
            (Region::Rect { rect: a }, Region::Rect { rect: b }) => {
                a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y
            }
        }
    }

    /// Whether the region overlaps an obstacle by more than touching.
    pub fn overlaps_obstacle(&self, o: &Obstacle) -> bool {
        match *o {
            Obstacle::Circle { centre, radius } => self.overlaps_disc(centre, radius),
            Obstacle::Rect { rect } => self.overlaps(&Region::Rect { rect }),
        }
    }

    /// Whether the region lies wholly inside `outer`.
    pub fn inside(&self, outer: &Rect) -> bool {
        let b = self.bounds();
        b.min.x >= outer.min.x && b.min.y >= outer.min.y && b.max.x <= outer.max.x && b.max.y <= outer.max.y
    }
}

/// Distance from point `p` to the segment `a`-`b`.
pub fn segment_point_dist(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_sq();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).dist(p)
}

/// Liang-Barsky clipping: does the segment enter the rectangle's interior?
fn segment_hits_rect(a: Vec2, b: Vec2, r: &Rect) -> bool {
    clip_segment(a, b, r).is_some_and(|(t0, t1)| t1 - t0 > 1e-9)
}

/// Liang-Barsky clipping: the part of the segment `a`-`b` inside the
/// rectangle (edges included), as parameters `t0 <= t1` in [0, 1] along it.
pub fn clip_segment(a: Vec2, b: Vec2, r: &Rect) -> Option<(f64, f64)> {
    let d = b - a;
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-d.x, a.x - r.min.x),
        (d.x, r.max.x - a.x),
        (-d.y, a.y - r.min.y),
        (d.y, r.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((t0, t1))
}

/// Wrap an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_surface_outside_and_inside() {
        let o = Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(0.0, 0.0),
                max: Vec2::new(2.0, 1.0),
            },
        };
        let (d, n) = o.surface(Vec2::new(3.0, 0.5));
        assert!((d - 1.0).abs() < 1e-12 && n == Vec2::new(1.0, 0.0));
        let (d, n) = o.surface(Vec2::new(1.0, 0.9));
        assert!((d + 0.1).abs() < 1e-12 && n == Vec2::new(0.0, 1.0));
    }

    #[test]
    fn segments_blocked_by_obstacles() {
        let c = Obstacle::Circle {
            centre: Vec2::new(5.0, 0.0),
            radius: 1.0,
        };
        assert!(c.blocks_segment(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)));
        assert!(!c.blocks_segment(Vec2::new(0.0, 2.0), Vec2::new(10.0, 2.0)));
        let r = Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(4.0, -1.0),
                max: Vec2::new(6.0, 1.0),
            },
        };
        assert!(r.blocks_segment(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)));
        assert!(!r.blocks_segment(Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0)));
        assert!(!r.blocks_segment(Vec2::new(0.0, 2.0), Vec2::new(10.0, 2.0)));
    }

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = wrap_angle(k as f64 * 0.7);
            assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI + 1e-12);
        }
    }
}
