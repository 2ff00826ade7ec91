//! `[scale]`: the world copied side by side (`tiles` or `factor`) and the
//! whole team's size (`robots`).

use super::checker::{Checker, MAX_COUNT};
use crate::file::ScaleFile;
use forage_core::scenario::{defaults, Tiles};

/// The tiling and the number of robots, from `robots.count` per tile
/// unless `scale.robots` sets the whole team.
pub(super) fn check(c: &mut Checker, s: Option<&ScaleFile>, per_tile: usize) -> (Tiles, usize) {
    let tiles = scale_tiles(c, s);
    let robot_count = match s.and_then(|s| s.robots) {
        Some(n) => c.count("scale.robots", Some(n), per_tile * tiles.count(), 1),
        None => match per_tile.checked_mul(tiles.count()) {
            Some(n) if n as i64 <= MAX_COUNT => n,
            _ => {
                c.err(
                    "robots.count",
                    format!(
                        "{per_tile} robots per tile x {} tiles is above the most robots forage can run ({MAX_COUNT}); use fewer tiles or set scale.robots",
                        tiles.count()
                    ),
                );
                1
            }
        },
    };
    (tiles, robot_count)
}

/// `tiles = [x, y]` or `factor = k` (at most one), each at least 1.
fn scale_tiles(c: &mut Checker, s: Option<&ScaleFile>) -> Tiles {
    let Some(s) = s else { return defaults::TILES };
    match (&s.tiles, s.factor) {
        (Some(_), Some(_)) => {
            c.err(
                "scale.factor",
                "give either scale.tiles or scale.factor, not both",
            );
            Tiles::ONE
        }
        (Some(t), None) => match t[..] {
            [x, y] if (1..=100_000).contains(&x) && (1..=100_000).contains(&y) && x * y <= 1_000_000 => {
                Tiles {
                    x: x as usize,
                    y: y as usize,
                }
            }
            _ => {
                c.err(
                    "scale.tiles",
                    format!("must be [x, y] with 1 <= x, y and x * y <= 1000000, got {t:?}"),
                );
                Tiles::ONE
            }
        },
        (None, Some(k)) if (1..=1_000_000).contains(&k) => Tiles::at_least(k as usize),
        (None, Some(k)) => {
            c.err("scale.factor", format!("must be between 1 and 1000000, got {k}"));
            Tiles::ONE
        }
        (None, None) => defaults::TILES,
    }
}
