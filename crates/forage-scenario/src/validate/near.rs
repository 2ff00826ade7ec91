//! Which boxes may meet a given box, through a uniform grid: the pairwise
//! checks of validation (home against home, home against obstacle, puck
//! against obstacle) compare only the things that share a cell, so a file
//! of a million homes is checked in about linear time, not in 10^12 pairs.

use forage_core::geom::Rect;

/// Boxes by the cells they cover. Every box is entered in each cell it
/// covers; the cell is sized to the boxes (at least their median side) and
/// grown until the entries number at most a few per box, so memory stays
/// linear in the boxes whatever their sizes.
pub(super) struct BoxGrid {
    min_x: f64,
    min_y: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell `i`'s boxes are `entries[starts[i]..starts[i + 1]]`, ascending.
    starts: Vec<usize>,
    entries: Vec<u32>,
    boxes: Vec<Rect>,
}

/// Entries per box the grid may hold before its cells are made larger.
const ENTRIES_PER_BOX: usize = 8;
/// No more cells than this (nor many more than boxes).
const MAX_CELLS: usize = 1 << 22;

impl BoxGrid {
    /// The grid of `boxes`, indexed by their position in the slice. Boxes
    /// with a side that is not finite are never found.
    pub(super) fn new(boxes: Vec<Rect>) -> BoxGrid {
        let finite = |r: &Rect| {
            r.min.x.is_finite() && r.min.y.is_finite() && r.max.x.is_finite() && r.max.y.is_finite()
        };
        let (mut min_x, mut min_y, mut max_x, mut max_y) =
            (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut sides = Vec::with_capacity(boxes.len());
        for r in boxes.iter().filter(|r| finite(r)) {
            min_x = min_x.min(r.min.x);
            min_y = min_y.min(r.min.y);
            max_x = max_x.max(r.max.x);
            max_y = max_y.max(r.max.y);
            sides.push((r.max.x - r.min.x).max(r.max.y - r.min.y).max(0.0));
        }
        let mut grid = BoxGrid {
            min_x,
            min_y,
            cell: 1.0,
            nx: 1,
            ny: 1,
            starts: vec![0, 0],
            entries: Vec::new(),
            boxes,
        };
        if sides.is_empty() {
            return grid;
        }
        let (w, h) = ((max_x - min_x).max(0.0), (max_y - min_y).max(0.0));
        let n = sides.len();
        let mid = n / 2;
        let median = *sides.select_nth_unstable_by(mid, f64::total_cmp).1;
        let spread = (w * h / n as f64).sqrt();
        // A cell never smaller than 1/MAX_CELLS of the extent's longer side
        // squared, nor than anything that would overflow the cell counts.
        let floor = (w.max(h) / (MAX_CELLS as f64).sqrt()).max(f64::MIN_POSITIVE);
        let mut cell = median.max(spread).max(floor);
        if !(cell.is_finite() && cell > 0.0) {
            cell = w.max(h).max(1.0);
        }
        loop {
            let nx = ((w / cell).floor() as usize).saturating_add(1).min(MAX_CELLS);
            let ny = ((h / cell).floor() as usize).saturating_add(1).min(MAX_CELLS);
            let cells = nx.saturating_mul(ny);
            let spans: usize = grid
                .boxes
                .iter()
                .filter(|r| finite(r))
                .map(|r| {
                    let (x0, x1, y0, y1) = grid.range_with(r, cell, nx, ny);
                    (x1 - x0 + 1).saturating_mul(y1 - y0 + 1)
                })
                .fold(0usize, usize::saturating_add);
            if (cells <= MAX_CELLS && spans <= ENTRIES_PER_BOX * n + cells) || (nx == 1 && ny == 1) {
                grid.cell = cell;
                grid.nx = nx;
                grid.ny = ny;
                break;
            }
            cell *= 2.0;
        }
        // Counting sort of (cell, box) by cell, boxes ascending in each.
        let mut counts = vec![0usize; grid.nx * grid.ny + 1];
        for r in grid.boxes.iter().filter(|r| finite(r)) {
            grid.for_cells(r, |i| counts[i + 1] += 1);
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut next = counts.clone();
        let mut entries = vec![0u32; counts[grid.nx * grid.ny]];
        for (b, r) in grid.boxes.iter().enumerate() {
            if finite(r) {
                grid.for_cells(r, |i| {
                    entries[next[i]] = b as u32;
                    next[i] += 1;
                });
            }
        }
        grid.starts = counts;
        grid.entries = entries;
        grid
    }

    fn range_with(&self, r: &Rect, cell: f64, nx: usize, ny: usize) -> (usize, usize, usize, usize) {
        // Saturating float-to-int casts: a box beyond the extent lands on
        // the border cells.
        let ix = |v: f64, n: usize| (((v - self.min_x) / cell).floor().max(0.0) as usize).min(n - 1);
        let iy = |v: f64, n: usize| (((v - self.min_y) / cell).floor().max(0.0) as usize).min(n - 1);
        (ix(r.min.x, nx), ix(r.max.x, nx), iy(r.min.y, ny), iy(r.max.y, ny))
    }

    fn for_cells(&self, r: &Rect, mut f: impl FnMut(usize)) {
        let (x0, x1, y0, y1) = self.range_with(r, self.cell, self.nx, self.ny);
        for y in y0..=y1 {
            for x in x0..=x1 {
                f(y * self.nx + x);
            }
        }
    }

    /// The boxes that meet `r` (closed boxes: touching counts), ascending,
    /// each once, into `out` (cleared first).
    pub(super) fn meeting(&self, r: &Rect, out: &mut Vec<usize>) {
        out.clear();
        if self.entries.is_empty() || !(r.min.x <= r.max.x && r.min.y <= r.max.y) {
            return;
        }
        self.for_cells(r, |i| {
            for &b in &self.entries[self.starts[i]..self.starts[i + 1]] {
                let o = &self.boxes[b as usize];
                if o.min.x <= r.max.x && r.min.x <= o.max.x && o.min.y <= r.max.y && r.min.y <= o.max.y {
                    out.push(b as usize);
                }
            }
        });
        out.sort_unstable();
        out.dedup();
    }
}

#[cfg(test)]
mod tests {
    use super::BoxGrid;
    use forage_core::geom::{Rect, Vec2};
    use proptest::prelude::*;

    fn boxes() -> impl Strategy<Value = Vec<Rect>> {
        // Points on a coarse lattice so that touching boxes are common.
        let coord = (0i32..40).prop_map(|v| v as f64 * 0.5);
        let side = prop_oneof![Just(0.0), (1i32..12).prop_map(|v| v as f64 * 0.5), Just(30.0)];
        proptest::collection::vec((coord.clone(), coord, side.clone(), side), 0..60).prop_map(|v| {
            v.into_iter()
                .map(|(x, y, w, h)| Rect {
                    min: Vec2::new(x, y),
                    max: Vec2::new(x + w, y + h),
                })
                .collect()
        })
    }

    proptest! {
        /// The grid finds exactly the boxes a comparison of every pair finds.
        #[test]
        fn the_grid_finds_what_every_pair_finds(bs in boxes(), q in boxes()) {
            let grid = BoxGrid::new(bs.clone());
            let mut got = Vec::new();
            for r in bs.iter().chain(&q) {
                grid.meeting(r, &mut got);
                let want: Vec<usize> = bs
                    .iter()
                    .enumerate()
                    .filter(|(_, o)| o.min.x <= r.max.x && r.min.x <= o.max.x && o.min.y <= r.max.y && r.min.y <= o.max.y)
                    .map(|(i, _)| i)
                    .collect();
                prop_assert_eq!(&got, &want);
            }
        }
    }

    #[test]
    fn one_box_or_none() {
        let mut out = vec![7];
        BoxGrid::new(Vec::new()).meeting(
            &Rect {
                min: Vec2::ZERO,
                max: Vec2::new(1.0, 1.0),
            },
            &mut out,
        );
        assert!(out.is_empty());
        let r = Rect {
            min: Vec2::ZERO,
            max: Vec2::ZERO,
        };
        BoxGrid::new(vec![r]).meeting(&r, &mut out);
        assert_eq!(out, vec![0]);
    }
}
