//! A uniform spatial grid for neighbour queries, rebuilt every step by a
//! counting sort into cells: O(n) to build, no allocation once warmed up.

use crate::geom::{Obstacle, Rect, Vec2};
use crate::id::Id;
use std::marker::PhantomData;

/// Entries are kept as two parallel arrays sorted by cell (structure of
/// arrays): a query scans the positions, 16 bytes each, and reads an
/// entry's id only when the entry is within range. `I` is the items' id
/// type ([`crate::id::RobotId`] for the robot grid, ...), stored as u32.
#[derive(Clone, Debug)]
pub struct Grid<I = usize> {
    cell: f64,
    /// 1 / `cell`: cells are found by a multiplication, not a division.
    per_cell: f64,
    cols: usize,
    rows: usize,
    /// The last column and row (whole numbers), for [`clamp_cell`].
    last_col_f: f64,
    last_row_f: f64,
    /// `start[c]..start[c + 1]` indexes `ids` and `positions` for cell `c`.
    start: Vec<u32>,
    /// Item indices, sorted by cell.
    ids: Vec<u32>,
    /// Item positions, in the same order as `ids`.
    positions: Vec<Vec2>,
    cell_of: Vec<u32>,
    /// Scratch for `rebuild`: each cell's next free slot.
    cursor: Vec<u32>,
    id: PhantomData<fn(I) -> I>,
}

impl<I: Id> Default for Grid<I> {
    fn default() -> Grid<I> {
        Grid {
            cell: 0.0,
            per_cell: 0.0,
            cols: 0,
            rows: 0,
            last_col_f: 0.0,
            last_row_f: 0.0,
            start: Vec::new(),
            ids: Vec::new(),
            positions: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
            id: PhantomData,
        }
    }
}

impl<I: Id> Grid<I> {
    /// A grid covering `width` x `height` with square cells of side `cell`,
    /// or larger ones if that would be more than [`MAX_CELLS`] cells (a huge
    /// world; queries stay exact, only slower).
    pub fn new(width: f64, height: f64, cell: f64) -> Grid<I> {
        let cell = cell.max(1e-3).max(min_cell(width, height));
        let cols = ((width / cell).ceil() as usize).clamp(1, 1 << 15);
        let rows = ((height / cell).ceil() as usize).clamp(1, 1 << 15);
        Grid {
            cell,
            per_cell: 1.0 / cell,
            cols,
            rows,
            last_col_f: (cols - 1) as f64,
            last_row_f: (rows - 1) as f64,
            start: vec![0; cols * rows + 1],
            ids: Vec::new(),
            positions: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
            id: PhantomData,
        }
    }

    // The cell a saturating conversion gives (`(v as u32).min(last)`: the
    // floor for v >= 0, negatives and NaN to 0, huge values to the last),
    // see `clamp_cell`.
    #[inline]
    fn col(&self, x: f64) -> usize {
        clamp_cell(x * self.per_cell, self.last_col_f)
    }
    #[inline]
    fn row(&self, y: f64) -> usize {
        clamp_cell(y * self.per_cell, self.last_row_f)
    }

    /// Rebuilds the grid from `(index, position)` items. Points outside the
    /// covered area go to the nearest border cell, so queries stay exact.
    pub fn rebuild(&mut self, items: impl Iterator<Item = (I, Vec2)> + Clone) {
        // Count per cell, turn the counts into cell starts (exclusive
        // prefix sum), then place each item at its cell's moving cursor.
        self.start.fill(0);
        self.cell_of.clear();
        for (_, p) in items.clone() {
            let c = self.row(p.y) * self.cols + self.col(p.x);
            self.cell_of.push(c as u32);
            self.start[c] += 1;
        }
        let mut at = 0;
        for s in self.start.iter_mut() {
            let count = *s;
            *s = at;
            at += count;
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start);
        // Every slot is written below: only a change of length needs a fill.
        let n = self.cell_of.len();
        self.ids.resize(n, 0);
        self.positions.resize(n, Vec2::ZERO);
        for ((i, p), &c) in items.zip(&self.cell_of) {
            let slot = &mut self.cursor[c as usize];
            self.ids[*slot as usize] = i.index() as u32;
            self.positions[*slot as usize] = p;
            *slot += 1;
        }
    }

    /// Calls `f(index, position)` for every item within `radius` of `centre`
    /// (positions as stored at the last rebuild), in a fixed order.
    #[inline]
    pub fn for_each_within(&self, centre: Vec2, radius: f64, mut f: impl FnMut(I, Vec2)) {
        self.for_each_within_sq(centre, radius, |i, p, _| f(i, p));
    }

    /// [`Grid::for_each_within`], also handing `f` the squared distance
    /// `p.dist_sq(centre)` it tested, so the caller need not recompute it.
    #[inline]
    pub fn for_each_within_sq(&self, centre: Vec2, radius: f64, mut f: impl FnMut(I, Vec2, f64)) {
        let r2 = radius * radius;
        self.for_each_run(centre, radius, |lo, hi| {
            for (&i, &p) in self.ids[lo..hi].iter().zip(&self.positions[lo..hi]) {
                let d2 = p.dist_sq(centre);
                if d2 <= r2 {
                    f(I::new(i as usize), p, d2)
                }
            }
        });
    }

    /// Calls `f` for every item in the cells overlapping the square of
    /// half-side `radius` around `centre` (a superset of the disc).
    pub fn for_each_near(&self, centre: Vec2, radius: f64, mut f: impl FnMut(I, Vec2)) {
        self.for_each_run(centre, radius, |lo, hi| {
            for (&i, &p) in self.ids[lo..hi].iter().zip(&self.positions[lo..hi]) {
                f(I::new(i as usize), p);
            }
        });
    }

    /// Calls `f(lo, hi)` for each row of cells overlapping the square of
    /// half-side `radius` around `centre`: entries `lo..hi` of that row's
    /// run of cells, rows in order.
    #[inline]
    fn for_each_run(&self, centre: Vec2, radius: f64, mut f: impl FnMut(usize, usize)) {
        let (c0, c1) = (self.col(centre.x - radius), self.col(centre.x + radius));
        let (r0, r1) = (self.row(centre.y - radius), self.row(centre.y + radius));
        for r in r0..=r1 {
            let base = r * self.cols;
            f(self.start[base + c0] as usize, self.start[base + c1 + 1] as usize);
        }
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
}

impl<I: Id> Grid<I> {
    /// The nearest item to `centre` accepted by `accept`, searching outwards
    /// (doubling the radius) up to `max_radius`. Ties go to the lower index.
    pub fn nearest(
        &self,
        centre: Vec2,
        max_radius: f64,
        mut accept: impl FnMut(I) -> bool,
    ) -> Option<(I, f64)> {
        let mut r = self.cell;
        // Beyond the diagonal every item has been seen.
        let span = self.cell * ((self.cols * self.cols + self.rows * self.rows) as f64).sqrt() + self.cell;
        let max_radius = max_radius.min(span);
        loop {
            let mut best: Option<(I, f64)> = None;
            self.for_each_within(centre, r.min(max_radius), |i, p| {
                if accept(i) {
                    let d = p.dist(centre);
                    if best.is_none_or(|(bi, bd)| d < bd || (d == bd && i < bi)) {
                        best = Some((i, d));
                    }
                }
            });
            if best.is_some() || r >= max_radius {
                return best;
            }
            r *= 2.0;
        }
    }
}

/// `(v as u32).min(last as u32)` for every `v` (NaN, infinities and
/// negatives included) and a whole `last` below 2^32: clamped into
/// `[0, last]` first, the value converts without the saturating
/// conversion's checks -- a max, a min and one truncating conversion on
/// x86-64 instead of eight instructions. A query takes four, a rebuild
/// two per item.
#[inline]
fn clamp_cell(v: f64, last: f64) -> usize {
    // Written as comparisons (not f64::max/min, whose NaN rules cost a
    // blend): NaN fails `v > 0.0` and becomes 0.
    let v = if v > 0.0 { v } else { 0.0 };
    let v = if v < last { v } else { last };
    // SAFETY: v is finite and in [0, last], so its truncation fits u32.
    unsafe { v.to_int_unchecked::<u32>() as usize }
}

/// The most cells a grid has, whatever the world's size: 2^24 (128 MiB of
/// cell starts), beyond any shipped scenario's grids.
pub const MAX_CELLS: usize = 1 << 24;

/// The smallest cell side that keeps a `width` x `height` world within
/// [`MAX_CELLS`] cells.
fn min_cell(width: f64, height: f64) -> f64 {
    // Slightly more than the exact side, so rounding up the columns and rows
    // cannot tip the count over.
    (width * height / MAX_CELLS as f64).sqrt() * 1.01
}

/// Up to this many obstacles, [`ObstacleGrid`]'s queries hand back the
/// whole list: as fast, and the same answers.
pub const FEW_OBSTACLES: usize = 16;

/// The obstacles by area, for the step's contact, avoidance and occlusion
/// tests: each obstacle is filed in every cell its bounding box meets, so a
/// query visits the obstacles near it instead of all of them (10,000
/// obstacles cost every robot 10,000 distance tests a step before).
/// Queries answer a superset of the obstacles that can matter, in id
/// order, so every result is the one the whole list gives.
#[derive(Clone, Debug, Default)]
pub struct ObstacleGrid {
    per_cell: f64,
    /// 0 with [`FEW_OBSTACLES`] or fewer: no cells, the list is used whole.
    cols: usize,
    last_col: u32,
    last_row: u32,
    /// `start[c]..start[c + 1]` indexes `ids` for cell `c`.
    start: Vec<u32>,
    /// Obstacle indices by cell, ascending within a cell.
    ids: Vec<u32>,
    /// How many obstacles it was built from.
    indexed: usize,
}

/// Scratch space for [`ObstacleGrid::near`] (reused between queries).
#[derive(Clone, Debug, Default)]
pub struct NearObstacles {
    ids: Vec<u32>,
    list: Vec<Obstacle>,
}

impl ObstacleGrid {
    /// The grid of `obstacles` in a `width` x `height` arena. Cells hold
    /// about one obstacle each and are no smaller than the mean obstacle's
    /// bounding box, so an obstacle is filed in few cells; a world whose
    /// obstacles would fill more than 16 cells each on average gets larger
    /// cells.
    pub fn new(width: f64, height: f64, obstacles: &[Obstacle]) -> ObstacleGrid {
        ObstacleGrid::beyond(width, height, obstacles, FEW_OBSTACLES)
    }

    /// [`ObstacleGrid::new`] with cells only when there are more than
    /// `few` obstacles (tests compare the two ways on one mission).
    pub fn beyond(width: f64, height: f64, obstacles: &[Obstacle], few: usize) -> ObstacleGrid {
        let n = obstacles.len();
        if n <= few {
            return ObstacleGrid {
                indexed: n,
                ..ObstacleGrid::default()
            };
        }
        let sides: f64 = obstacles
            .iter()
            .map(|o| {
                let b = o.bounds();
                b.width().max(b.height())
            })
            .sum();
        let mut cell = (width * height / n as f64)
            .sqrt()
            .max(sides / n as f64)
            .max(1e-3)
            .max(min_cell(width, height));
        loop {
            let cols = ((width / cell).ceil() as usize).clamp(1, 1 << 15);
            let rows = ((height / cell).ceil() as usize).clamp(1, 1 << 15);
            let mut g = ObstacleGrid {
                per_cell: 1.0 / cell,
                cols,
                last_col: cols as u32 - 1,
                last_row: rows as u32 - 1,
                start: vec![0; cols * rows + 1],
                ids: Vec::new(),
                indexed: n,
            };
            let entries: usize = obstacles
                .iter()
                .map(|o| {
                    let (c0, c1, r0, r1) = g.span(&o.bounds());
                    (c1 - c0 + 1) * (r1 - r0 + 1)
                })
                .sum();
            if entries > 16 * n + cols * rows && cols * rows > 1 {
                cell *= 2.0;
                continue;
            }
            // Count per cell, prefix sums, then file each obstacle in id
            // order (so each cell's ids ascend).
            let mut counts = vec![0u32; cols * rows];
            for o in obstacles {
                g.for_each_cell(&o.bounds(), |c| counts[c] += 1);
            }
            let mut at = 0u32;
            for (s, &k) in g.start.iter_mut().zip(&counts) {
                *s = at;
                at += k;
            }
            g.start[cols * rows] = at;
            let mut next: Vec<u32> = g.start[..cols * rows].to_vec();
            g.ids = vec![0; at as usize];
            for (i, o) in obstacles.iter().enumerate() {
                let (c0, c1, r0, r1) = g.span(&o.bounds());
                for r in r0..=r1 {
                    for c in c0..=c1 {
                        let slot = &mut next[r * cols + c];
                        g.ids[*slot as usize] = i as u32;
                        *slot += 1;
                    }
                }
            }
            return g;
        }
    }

    /// How many obstacles it was built from.
    pub fn indexed(&self) -> usize {
        self.indexed
    }

    /// The columns and rows of the cells `area` meets (clamped to the grid).
    #[inline]
    fn span(&self, area: &Rect) -> (usize, usize, usize, usize) {
        let col = |x: f64| ((x * self.per_cell) as u32).min(self.last_col) as usize;
        let row = |y: f64| ((y * self.per_cell) as u32).min(self.last_row) as usize;
        (col(area.min.x), col(area.max.x), row(area.min.y), row(area.max.y))
    }

    fn for_each_cell(&self, area: &Rect, mut f: impl FnMut(usize)) {
        let (c0, c1, r0, r1) = self.span(area);
        for r in r0..=r1 {
            for c in c0..=c1 {
                f(r * self.cols + c)
            }
        }
    }

    /// The obstacles of `all` (the list it was built from) whose bounding
    /// boxes meet the square of half-side `reach` around `centre`, grown by
    /// a hair for rounding, in id order: every obstacle whose surface is
    /// within `reach` of `centre`.
    #[inline]
    pub fn near<'a>(
        &self,
        all: &'a [Obstacle],
        centre: Vec2,
        reach: f64,
        scratch: &'a mut NearObstacles,
    ) -> &'a [Obstacle] {
        debug_assert_eq!(all.len(), self.indexed, "the obstacle grid is stale");
        if self.cols == 0 {
            return all;
        }
        self.near_in(all, centre, reach, scratch)
    }

    #[inline(never)]
    fn near_in<'a>(
        &self,
        all: &'a [Obstacle],
        centre: Vec2,
        reach: f64,
        scratch: &'a mut NearObstacles,
    ) -> &'a [Obstacle] {
        let half = reach + reach.abs() * 1e-9 + 1e-6;
        let area = Rect {
            min: centre - Vec2::new(half, half),
            max: centre + Vec2::new(half, half),
        };
        let NearObstacles { ids, list } = scratch;
        ids.clear();
        let (c0, c1, r0, r1) = self.span(&area);
        for r in r0..=r1 {
            let base = r * self.cols;
            ids.extend_from_slice(
                &self.ids[self.start[base + c0] as usize..self.start[base + c1 + 1] as usize],
            );
        }
        if c0 != c1 || r0 != r1 {
            ids.sort_unstable();
            ids.dedup();
        }
        list.clear();
        list.extend(
            ids.iter()
                .map(|&i| all[i as usize])
                .filter(|o| meets(&o.bounds(), &area)),
        );
        list
    }

    /// Whether any obstacle of `all` (the list it was built from) blocks
    /// the segment `a`-`b` ([`Obstacle::blocks_segment`]).
    #[inline]
    pub fn blocks_segment(&self, all: &[Obstacle], a: Vec2, b: Vec2) -> bool {
        debug_assert_eq!(all.len(), self.indexed, "the obstacle grid is stale");
        if self.cols == 0 {
            return all.iter().any(|o| o.blocks_segment(a, b));
        }
        let hair = 1e-6 + (a.x.abs() + a.y.abs() + b.x.abs() + b.y.abs()) * 1e-12;
        let area = Rect {
            min: Vec2::new(a.x.min(b.x) - hair, a.y.min(b.y) - hair),
            max: Vec2::new(a.x.max(b.x) + hair, a.y.max(b.y) + hair),
        };
        let (c0, c1, r0, r1) = self.span(&area);
        for r in r0..=r1 {
            let base = r * self.cols;
            let run = &self.ids[self.start[base + c0] as usize..self.start[base + c1 + 1] as usize];
            // An obstacle filed in several cells is tested more than once:
            // `any` does not care.
            if run.iter().any(|&i| all[i as usize].blocks_segment(a, b)) {
                return true;
            }
        }
        false
    }
}

/// Whether two closed rectangles share a point.
fn meets(a: &Rect, b: &Rect) -> bool {
    a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y
}

/// A grid that grows one item at a time, for building a world (placing
/// robots and pucks without overlap); the step loop uses [`Grid`].
#[derive(Clone, Debug)]
pub struct Buckets<I = usize> {
    cell: f64,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<(u32, Vec2, f64)>>,
    id: PhantomData<fn(I) -> I>,
}

impl<I: Id> Buckets<I> {
    /// Cells at least `cell` wide, and no more of them than about
    /// `expected` items (so a huge sparse world stays small).
    pub fn new(width: f64, height: f64, cell: f64, expected: usize) -> Buckets<I> {
        let cell = cell
            .max(0.1)
            .max((width * height / expected.max(1) as f64).sqrt())
            .max(min_cell(width, height));
        let cols = ((width / cell).ceil() as usize).clamp(1, 1 << 14);
        let rows = ((height / cell).ceil() as usize).clamp(1, 1 << 14);
        Buckets {
            cell,
            cols,
            rows,
            cells: vec![Vec::new(); cols * rows],
            id: PhantomData,
        }
    }
    fn index(&self, p: Vec2) -> (usize, usize) {
        let c = ((p.x / self.cell) as usize).min(self.cols - 1);
        let r = ((p.y / self.cell) as usize).min(self.rows - 1);
        (c, r)
    }
    /// Adds item `i`, a disc at `p` of `radius`.
    pub fn insert(&mut self, i: I, p: Vec2, radius: f64) {
        let (c, r) = self.index(p);
        self.cells[r * self.cols + c].push((i.index() as u32, p, radius));
    }
    /// Calls `f(position, radius)` for every item in the cells that meet
    /// the annulus of radii `ring - width` .. `ring + width` around `c`
    /// (and perhaps a few more): every item within `width` of that circle.
    /// Costs the annulus's cells, not its disc's.
    pub fn for_each_near_circle(&self, c: Vec2, ring: f64, width: f64, mut f: impl FnMut(Vec2, f64)) {
        let outer = ring + width;
        let inner = (ring - width).max(0.0);
        let (_, r0) = self.index(c - Vec2::new(outer, outer));
        let (_, r1) = self.index(c + Vec2::new(outer, outer));
        for r in r0..=r1 {
            // The row's y extent, and its nearest and farthest |y - c.y|.
            let (y0, y1) = (r as f64 * self.cell, (r + 1) as f64 * self.cell);
            let (y0, y1) = if r == 0 { (f64::MIN, y1) } else { (y0, y1) };
            let (y0, y1) = if r + 1 == self.rows {
                (y0, f64::MAX)
            } else {
                (y0, y1)
            };
            let dy_near = if c.y < y0 {
                y0 - c.y
            } else if c.y > y1 {
                c.y - y1
            } else {
                0.0
            };
            let dy_far = (c.y - y0).abs().max((y1 - c.y).abs());
            if dy_near > outer {
                continue;
            }
            let half_out = (outer * outer - dy_near * dy_near).max(0.0).sqrt();
            // Inside the inner circle for the whole row, the middle is skipped.
            let half_in = if dy_far < inner {
                (inner * inner - dy_far * dy_far).sqrt()
            } else {
                0.0
            };
            let mut visit = |x_lo: f64, x_hi: f64| {
                let (c0, _) = self.index(Vec2::new(x_lo, c.y));
                let (c1, _) = self.index(Vec2::new(x_hi, c.y));
                for col in c0..=c1 {
                    for &(_, q, rq) in &self.cells[r * self.cols + col] {
                        f(q, rq);
                    }
                }
            };
            if half_in > self.cell {
                // Two runs of cells; each stops one cell short of the hole.
                visit(c.x - half_out, c.x - half_in + self.cell);
                visit(c.x + half_in - self.cell, c.x + half_out);
            } else {
                visit(c.x - half_out, c.x + half_out);
            }
        }
    }

    /// Whether any item other than `except` overlaps a disc at `p` of
    /// `radius` (beyond `tolerance`); `reach` bounds the largest item radius.
    pub fn overlaps(&self, p: Vec2, radius: f64, reach: f64, except: Option<I>, tolerance: f64) -> bool {
        let span = radius + reach;
        let (c0, r0) = self.index(p - Vec2::new(span, span));
        let (c1, r1) = self.index(p + Vec2::new(span, span));
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &(i, q, rq) in &self.cells[r * self.cols + c] {
                    if except.is_none_or(|e| e.index() != i as usize) && q.dist(p) < radius + rq - tolerance {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// What a rebuild split over several threads needs (see
/// `step::snapshot`): the cell a point is filed in, and the arrays to fill
/// once the cell starts are known. The result is the sequential
/// [`Grid::rebuild`]'s, entry for entry, when each cell's entries are
/// written in item order.
impl<I: Id> Grid<I> {
    /// The cell `p` is filed in by a rebuild.
    pub(crate) fn cell_index(&self, p: Vec2) -> u32 {
        (self.row(p.y) * self.cols + self.col(p.x)) as u32
    }

    pub(crate) fn cell_count(&self) -> usize {
        self.cols * self.rows
    }

    /// Sizes the grid for `len` items and hands out its cell starts
    /// (`cell_count() + 1` of them, to be set) and its entries' ids and
    /// positions (to be written, each slot exactly once).
    pub(crate) fn refill(&mut self, len: usize) -> (&mut [u32], &mut [u32], &mut [Vec2]) {
        self.ids.resize(len, 0);
        self.positions.resize(len, Vec2::ZERO);
        (&mut self.start, &mut self.ids, &mut self.positions)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn nearest_matches_brute_force() {
        let pts: Vec<(usize, Vec2)> = (0..50)
            .map(|i| {
                (
                    i,
                    Vec2::new((i * 37 % 31) as f64 + 0.5, (i * 17 % 29) as f64 + 0.25),
                )
            })
            .collect();
        let mut g = Grid::new(31.0, 30.0, 2.0);
        g.rebuild(pts.iter().copied());
        for q in [Vec2::new(0.0, 0.0), Vec2::new(15.0, 15.0), Vec2::new(30.0, 1.0)] {
            let even = |i: usize| i.is_multiple_of(2);
            let want = pts
                .iter()
                .filter(|(i, _)| even(*i))
                .min_by(|a, b| a.1.dist(q).total_cmp(&b.1.dist(q)).then(a.0.cmp(&b.0)))
                .map(|(i, p)| (*i, p.dist(q)));
            assert_eq!(g.nearest(q, 100.0, even), want);
        }
        assert_eq!(g.nearest(Vec2::new(15.0, 15.0), 0.1, |_| true), None);
    }

    #[test]
    fn buckets_find_overlaps() {
        let mut b = Buckets::new(10.0, 10.0, 1.4, 100);
        b.insert(0, Vec2::new(5.0, 5.0), 0.7);
        assert!(b.overlaps(Vec2::new(6.0, 5.0), 0.7, 0.7, None, 1e-9));
        assert!(!b.overlaps(Vec2::new(6.0, 5.0), 0.7, 0.7, Some(0), 1e-9));
        assert!(!b.overlaps(Vec2::new(6.5, 5.0), 0.7, 0.7, None, 1e-9));
    }

    proptest! {
        /// The grid returns exactly what a brute-force scan returns.
        #[test]
        fn query_matches_brute_force(
            pts in proptest::collection::vec((-2.0f64..35.0, -2.0f64..33.0), 0..200),
            qs in proptest::collection::vec((0.0f64..31.0, 0.0f64..30.0, 0.0f64..10.0), 1..20),
            cell in 0.5f64..6.0,
        ) {
            let mut g = Grid::new(31.0, 30.0, cell);
            let items: Vec<(usize, Vec2)> = pts.iter().enumerate().map(|(i, &(x, y))| (i, Vec2::new(x, y))).collect();
            g.rebuild(items.iter().copied());
            prop_assert_eq!(g.len(), items.len());
            for (qx, qy, r) in qs {
                let c = Vec2::new(qx, qy);
                let mut got = Vec::new();
                g.for_each_within(c, r, |i, _| got.push(i));
                got.sort_unstable();
                let want: Vec<usize> = items.iter().filter(|(_, p)| p.dist_sq(c) <= r * r).map(|(i, _)| *i).collect();
                prop_assert_eq!(got, want);
                // The squared-distance variant visits the same items in the
                // same order, handing over exactly the distance it tested.
                let mut plain = Vec::new();
                g.for_each_within(c, r, |i, p| plain.push((i, p)));
                let mut with_d2 = Vec::new();
                g.for_each_within_sq(c, r, |i, p, d2| {
                    assert_eq!(d2.to_bits(), p.dist_sq(c).to_bits());
                    with_d2.push((i, p));
                });
                prop_assert_eq!(plain, with_d2);
            }
        }

        /// A cell index is the one the former saturating f64-to-usize
        /// conversion gave, for any coordinate (NaN, infinities, negative
        /// and far outside the grid included).
        #[test]
        fn cells_match_the_usize_conversion(
            x in proptest::num::f64::ANY,
            cell in 0.001f64..100.0,
            width in 0.5f64..1e6,
        ) {
            let g: Grid = Grid::new(width, width / 2.0, cell);
            prop_assert_eq!(g.col(x), ((x * g.per_cell) as usize).min(g.cols - 1));
            prop_assert_eq!(g.row(x), ((x * g.per_cell) as usize).min(g.rows - 1));
            prop_assert_eq!(g.col(x), ((x * g.per_cell) as u32).min(g.cols as u32 - 1) as usize);
            prop_assert_eq!(g.row(x), ((x * g.per_cell) as u32).min(g.rows as u32 - 1) as usize);
        }
    }
}
