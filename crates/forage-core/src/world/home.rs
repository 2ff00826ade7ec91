//! A home, the homes by position, and a region as messages name it.

use super::World;
use crate::geom::{Region, Vec2};
use crate::grid::Grid;
use crate::id::{HomeId, KindId};

#[derive(Clone, Debug, PartialEq)]
pub struct Home {
    pub id: HomeId,
    pub name: String,
    /// The centre of its region.
    pub pos: Vec2,
    /// A disc or a rectangle.
    pub region: Region,
    pub accepts: Option<Vec<KindId>>,
}

impl Home {
    pub fn accepts(&self, kind: KindId) -> bool {
        self.accepts.as_ref().is_none_or(|k| k.contains(&kind))
    }
}

/// The homes by position, for asking whether a disc would lie on one.
pub struct HomeIndex {
    grid: Grid<HomeId>,
    /// The largest distance from a home's centre to its edge.
    max_extent: f64,
}

impl HomeIndex {
    pub fn new(w: &World) -> HomeIndex {
        let mut grid = Grid::new(w.arena.width(), w.arena.height(), 8.0);
        grid.rebuild(w.homes.iter().map(|h| (h.id, h.pos)));
        HomeIndex {
            grid,
            max_extent: w.homes.iter().map(|h| h.region.extent()).fold(0.0, f64::max),
        }
    }

    /// Whether a disc of `radius` at `p` overlaps a home of `w`.
    pub fn covers(&self, w: &World, p: Vec2, radius: f64) -> bool {
        let mut on = false;
        self.grid.for_each_within(p, self.max_extent + radius, |h, _| {
            on |= w.homes[h].region.overlaps_disc(p, radius);
        });
        on
    }
}

/// A region as an error message names it.
pub fn describe(r: &Region) -> String {
    match r {
        Region::Rect { rect } => format!(
            "region [{:.2}, {:.2}]-[{:.2}, {:.2}]",
            rect.min.x, rect.min.y, rect.max.x, rect.max.y
        ),
        Region::Disc { centre, radius } => format!(
            "the disc of radius {radius:.2} around ({:.2}, {:.2})",
            centre.x, centre.y
        ),
    }
}
