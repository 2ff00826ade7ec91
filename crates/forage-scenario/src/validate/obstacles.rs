//! `[[obstacles]]`: circles and rectangles inside the arena (also the
//! `add_obstacle` of an event).

use super::checker::{pt, rect, Checker, Ctx, Short};
use super::near::BoxGrid;
use crate::file::ObstacleFile;
use forage_core::geom::{Obstacle, Rect};
use forage_core::mission::change::rules::{self, Broken};
use std::cell::RefCell;

/// The sound obstacles, with their index in the file, and a grid of their
/// bounds, so what must stay clear of them (homes, pucks) is compared only
/// with the ones nearby.
pub(super) struct Placed {
    pub(super) list: Vec<(usize, Obstacle)>,
    grid: BoxGrid,
    found: RefCell<Vec<usize>>,
}

impl Placed {
    pub(super) fn new(list: Vec<(usize, Obstacle)>) -> Placed {
        let grid = BoxGrid::new(list.iter().map(|(_, o)| o.bounds()).collect());
        Placed {
            list,
            grid,
            found: RefCell::new(Vec::new()),
        }
    }

    /// The obstacles whose bounds meet `r`, in file order.
    pub(super) fn meeting(&self, r: &Rect) -> Vec<&(usize, Obstacle)> {
        let mut found = self.found.borrow_mut();
        self.grid.meeting(r, &mut found);
        found.iter().map(|&k| &self.list[k]).collect()
    }
}

/// The obstacles that are sound, with their index in the file.
pub(super) fn check(c: &mut Checker, obstacles: &[ObstacleFile], ctx: &Ctx) -> Placed {
    let mut out = Vec::new();
    for (i, o) in obstacles.iter().enumerate() {
        if let Some(o) = obstacle(c, &format!("obstacles[{i}]"), o, ctx) {
            out.push((i, o));
        }
    }
    Placed::new(out)
}

pub(super) fn obstacle(c: &mut Checker, p: &str, o: &ObstacleFile, ctx: &Ctx) -> Option<Obstacle> {
    let ob = match (&o.circle, &o.rect) {
        (Some(_), Some(_)) | (None, None) => {
            c.err(p, "an obstacle needs exactly one of `circle = { centre = [x, y], radius = r }` or `rect = { min = [x, y], max = [x, y] }`");
            return None;
        }
        (Some(ci), None) => {
            let centre = c.point(&format!("{p}.circle.centre"), ci.centre)?;
            let rp = format!("{p}.circle.radius");
            if !c.finite(&rp, ci.radius) {
                return None;
            }
            let circle = Obstacle::Circle {
                centre,
                radius: ci.radius,
            };
            match rules::obstacle(&circle, &ctx.arena.rect()) {
                Err(Broken::NotPositive) => {
                    c.err(rp, format!("must be greater than 0, got {:?}", ci.radius));
                    return None;
                }
                Err(_) => c.err(
                    format!("{p}.circle.centre"),
                    format!(
                        "circle at {} with radius {} does not lie inside the {}",
                        pt(centre),
                        Short(ci.radius),
                        ctx.size()
                    ),
                ),
                Ok(()) => {}
            }
            circle
        }
        (None, Some(r)) => {
            let rect = rect(c, &format!("{p}.rect"), r)?;
            // `rect` has refused a rectangle of no size: only the arena is left.
            if rules::obstacle(&Obstacle::Rect { rect }, &ctx.arena.rect()).is_err() {
                c.err(
                    format!("{p}.rect"),
                    format!(
                        "rect {} .. {} does not lie inside the {}",
                        pt(rect.min),
                        pt(rect.max),
                        ctx.size()
                    ),
                );
            }
            Obstacle::Rect { rect }
        }
    };
    Some(ob)
}

/// How a message names obstacle `i`.
pub(super) fn obstacle_name(i: usize, o: &Obstacle) -> String {
    match o {
        Obstacle::Circle { .. } => format!("obstacles[{i}] (circle)"),
        Obstacle::Rect { .. } => format!("obstacles[{i}] (rect)"),
    }
}
