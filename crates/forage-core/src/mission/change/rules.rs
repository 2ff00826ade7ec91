//! The rules a change must keep, written once: the scenario file's
//! validator (forage-scenario, for a file's `[[obstacles]]`, `[[pucks]]`
//! and `[[events]]`) and the live check of a running mission
//! ([`super::check`]) both call these and say in their own words -- with
//! the file's line, or as a refusal -- which one a change broke.

use crate::geom::{Obstacle, Rect, Region, Vec2};

/// How far kind fractions may sum from 1.
pub const FRACTIONS_TOLERANCE: f64 = 1e-6;

/// A rule a change breaks; the caller says where (a file's field and
/// line, or a live refusal) and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Broken {
    /// A coordinate that is not a finite number.
    NotFinite,
    /// A size or radius that must be greater than 0 and is not.
    NotPositive,
    /// A puck of `size` above the robots' gripper `capacity`.
    TooHeavy { size: f64, capacity: f64 },
    /// A disc or rectangle not wholly inside the arena.
    OutsideArena,
    /// A kind fraction outside [0, 1].
    FractionOutOfRange(f64),
    /// Kind fractions summing to this, not 1.
    FractionsSum(f64),
}

/// Whether a disc of `radius` at `centre` lies wholly inside `arena`
/// (touching its walls is inside).
pub fn disc_inside(arena: &Rect, centre: Vec2, radius: f64) -> bool {
    centre.x - radius >= arena.min.x
        && centre.y - radius >= arena.min.y
        && centre.x + radius <= arena.max.x
        && centre.y + radius <= arena.max.y
}

/// Whether `r` lies wholly inside `arena`.
pub fn rect_inside(arena: &Rect, r: &Rect) -> bool {
    r.min.x >= arena.min.x && r.min.y >= arena.min.y && r.max.x <= arena.max.x && r.max.y <= arena.max.y
}

/// Whether a puck of `radius` at `at` overlaps obstacle `o`.
pub fn overlaps(o: &Obstacle, at: Vec2, radius: f64) -> bool {
    o.surface(at).0 < radius
}

/// Whether obstacle `o` covers some of a home's `region`.
pub fn covers_home(o: &Obstacle, region: &Region) -> bool {
    region.overlaps_obstacle(o)
}

/// Whether a puck of `size` is light enough for a gripper of `capacity`.
pub fn liftable(size: f64, capacity: f64) -> bool {
    size <= capacity
}

/// A puck's size and radius: both greater than 0, the size within the
/// gripper's capacity.
pub fn puck(size: f64, radius: f64, capacity: f64) -> Result<(), Broken> {
    if !(radius > 0.0 && size > 0.0) {
        return Err(Broken::NotPositive);
    }
    if !liftable(size, capacity) {
        return Err(Broken::TooHeavy { size, capacity });
    }
    Ok(())
}

/// An obstacle: of positive size (a circle's radius, a rectangle's width
/// and height) and wholly inside `arena`.
pub fn obstacle(o: &Obstacle, arena: &Rect) -> Result<(), Broken> {
    match *o {
        Obstacle::Circle { centre, radius } => {
            if !(radius > 0.0 && radius.is_finite()) {
                return Err(Broken::NotPositive);
            }
            if !(centre.x.is_finite() && centre.y.is_finite()) {
                return Err(Broken::NotFinite);
            }
            if !disc_inside(arena, centre, radius) {
                return Err(Broken::OutsideArena);
            }
        }
        Obstacle::Rect { rect } => {
            if !(rect.min.x < rect.max.x && rect.min.y < rect.max.y) {
                return Err(Broken::NotPositive);
            }
            if !rect_inside(arena, &rect) {
                return Err(Broken::OutsideArena);
            }
        }
    }
    Ok(())
}

/// One kind's fraction: in [0, 1].
pub fn fraction(v: f64) -> Result<(), Broken> {
    match (0.0..=1.0).contains(&v) {
        true => Ok(()),
        false => Err(Broken::FractionOutOfRange(v)),
    }
}

/// Kind fractions summing to 1, within [`FRACTIONS_TOLERANCE`].
pub fn fractions_sum(fractions: &[f64]) -> Result<(), Broken> {
    let sum: f64 = fractions.iter().sum();
    match (sum - 1.0).abs() > FRACTIONS_TOLERANCE {
        true => Err(Broken::FractionsSum(sum)),
        false => Ok(()),
    }
}

/// Kind fractions, one per kind: each in [0, 1], summing to 1.
pub fn fractions(fractions: &[f64]) -> Result<(), Broken> {
    fractions.iter().try_for_each(|&v| fraction(v))?;
    fractions_sum(fractions)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_a_wall_is_inside_and_a_hair_beyond_is_not() {
        let arena = Rect {
            min: Vec2::ZERO,
            max: Vec2::new(31.0, 30.0),
        };
        assert!(disc_inside(&arena, Vec2::new(0.3, 0.3), 0.3));
        assert!(disc_inside(&arena, Vec2::new(30.7, 29.7), 0.3));
        assert!(!disc_inside(&arena, Vec2::new(30.7 + 1e-9, 15.0), 0.3));
        assert!(!disc_inside(&arena, Vec2::new(0.3 - 1e-9, 15.0), 0.3));
        assert!(!disc_inside(&arena, Vec2::new(f64::NAN, 15.0), 0.3));
        let r = |x0, x1| Rect {
            min: Vec2::new(x0, 1.0),
            max: Vec2::new(x1, 2.0),
        };
        assert_eq!(obstacle(&Obstacle::Rect { rect: r(0.0, 31.0) }, &arena), Ok(()));
        assert_eq!(
            obstacle(&Obstacle::Rect { rect: r(3.0, 3.0) }, &arena),
            Err(Broken::NotPositive)
        );
        assert_eq!(
            obstacle(&Obstacle::Rect { rect: r(-0.1, 3.0) }, &arena),
            Err(Broken::OutsideArena)
        );
    }

    #[test]
    fn fractions_sum_to_one_within_the_tolerance() {
        assert_eq!(fractions(&[0.5, 0.5]), Ok(()));
        assert_eq!(fractions(&[0.5, 0.5 + 0.9e-6]), Ok(()));
        assert!(matches!(
            fractions(&[0.5, 0.5 + 1.1e-6]),
            Err(Broken::FractionsSum(_))
        ));
        assert_eq!(fractions(&[1.5, -0.5]), Err(Broken::FractionOutOfRange(1.5)));
        assert_eq!(
            puck(2.0, 0.3, 1.5),
            Err(Broken::TooHeavy {
                size: 2.0,
                capacity: 1.5
            })
        );
        assert_eq!(puck(1.0, 0.0, 1.5), Err(Broken::NotPositive));
    }
}
