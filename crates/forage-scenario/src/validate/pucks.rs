//! `[[pucks]]`: groups of pucks, at fixed positions or placed at random in
//! a region (also the `add_pucks` of an event).

use super::checker::{list, pt, rect, Checker, Ctx, Short};
use super::obstacles::{obstacle_name, Placed};
use crate::file::{EventFile, PuckFile, RectFile, RegionFile};
use forage_core::geom::{Rect, Region, Vec2};
use forage_core::id::KindId;
use forage_core::mission::change::rules;
use forage_core::scenario::{defaults, HomeSpec, Placement, PuckGroup, Shape};

/// The sound groups; a mission needs pucks, from a group or from an event.
pub(super) fn check(
    c: &mut Checker,
    groups: &[PuckFile],
    events: &[EventFile],
    ctx: &Ctx,
    obstacles: &Placed,
    homes: &[HomeSpec],
) -> Vec<PuckGroup> {
    let mut pucks = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        if let Some(g) = puck_group(c, &format!("pucks[{i}]"), g, ctx, obstacles, homes) {
            pucks.push(g);
        }
    }
    let adds_pucks = events.iter().any(|e| e.add_pucks.is_some());
    if groups.is_empty() && !adds_pucks {
        c.err(
            "pucks",
            "no pucks: add at least one [[pucks]] group, e.g. [[pucks]] kind = \"red\" count = 10",
        );
    }
    pucks
}

pub(super) fn puck_group(
    c: &mut Checker,
    p: &str,
    g: &PuckFile,
    ctx: &Ctx,
    obstacles: &Placed,
    homes: &[HomeSpec],
) -> Option<PuckGroup> {
    let mut ok = true;
    let kind = match &g.kind {
        None => {
            c.err(p, format!("missing `kind`; valid kinds: {}", ctx.kinds_list()));
            ok = false;
            KindId(0)
        }
        Some(k) => match ctx.kind(k) {
            Some(id) => id,
            None => {
                c.err(
                    format!("{p}.kind"),
                    format!("unknown kind `{k}`; valid kinds: {}", ctx.kinds_list()),
                );
                ok = false;
                KindId(0)
            }
        },
    };
    let shape = c.choice(
        &format!("{p}.shape"),
        g.shape.as_deref(),
        defaults::PUCK_SHAPE,
        &[
            ("circle", Shape::Circle),
            ("square", Shape::Square),
            ("triangle", Shape::Triangle),
        ],
    );
    let size = c.positive(&format!("{p}.size"), g.size, defaults::PUCK_SIZE);
    if !rules::liftable(size, ctx.capacity) {
        c.err(
            format!("{p}.size"),
            format!("size {size:?} is above the robots' gripper capacity {:?}, so no robot can lift it; make it at most {0:?} or raise robots.capacity", ctx.capacity),
        );
    }
    let radius = c.positive(&format!("{p}.radius"), g.radius, defaults::PUCK_RADIUS);
    let placement = match (g.count, &g.positions) {
        (Some(_), Some(_)) | (None, None) => {
            c.err(
                p,
                "a puck group needs exactly one of `count` (random placement) or `positions` (fixed)",
            );
            None
        }
        (None, Some(ps)) => {
            if g.region.is_some() {
                c.err(
                    format!("{p}.region"),
                    "only applies with `count` (random placement); remove it",
                );
            }
            if g.edge_margin.is_some() {
                c.err(
                    format!("{p}.edge_margin"),
                    "only applies with `count` (random placement); remove it",
                );
            }
            let mut at = Vec::new();
            for (j, pp) in ps.iter().enumerate() {
                let jp = format!("{p}.positions[{j}]");
                let Some(v) = c.point(&jp, *pp) else { continue };
                if !ctx.circle_inside(v, radius) {
                    c.err(
                        &jp,
                        format!(
                            "puck at {} is outside the {}; with radius {} its centre must be in [{2}, {}] x [{2}, {}]",
                            pt(v),
                            ctx.size(),
                            Short(radius),
                            Short(ctx.arena.width - radius),
                            Short(ctx.arena.height - radius)
                        ),
                    );
                }
                let reach = Rect {
                    min: v - Vec2::new(radius, radius),
                    max: v + Vec2::new(radius, radius),
                };
                for (oi, o) in obstacles.meeting(&reach) {
                    if rules::overlaps(o, v, radius) {
                        c.err_with(&jp, || {
                            format!("puck at {} overlaps {}", pt(v), obstacle_name(*oi, o))
                        });
                    }
                }
                at.push(v);
            }
            Some(Placement::At(at))
        }
        (Some(n), None) => {
            let count = c.count(&format!("{p}.count"), Some(n), 0, 0);
            let region = match &g.region {
                Some(r) => {
                    if g.edge_margin.is_some() {
                        c.err(
                            format!("{p}.edge_margin"),
                            "only applies without `region`; give one or the other",
                        );
                    }
                    puck_region(c, &format!("{p}.region"), r, ctx, homes)
                }
                None => {
                    let m = c.non_negative(&format!("{p}.edge_margin"), g.edge_margin, defaults::EDGE_MARGIN);
                    let rg = ctx.arena.rect().shrink(m);
                    if rg.width() <= 0.0 || rg.height() <= 0.0 {
                        let at = if g.edge_margin.is_some() {
                            format!("{p}.edge_margin")
                        } else {
                            p.to_string()
                        };
                        c.err(
                            at,
                            format!(
                                "an edge margin of {} m leaves no room in the {}; use a margin below {} m or give a `region`",
                                Short(m),
                                ctx.size(),
                                Short(ctx.arena.width.min(ctx.arena.height) / 2.0)
                            ),
                        );
                        None
                    } else {
                        Some((Region::Rect { rect: rg }, rg.width() * rg.height()))
                    }
                }
            };
            if let Some((rg, area)) = region {
                // Random placement keeps pucks apart; refuse groups that could never fit.
                let need = count as f64 * (2.0 * radius) * (2.0 * radius);
                if need > area {
                    let size = match rg {
                        Region::Rect { rect } => {
                            format!("a {:?} x {:?} m region", rect.width(), rect.height())
                        }
                        Region::Disc { .. } => format!("a region of {area:.3} m^2 (inside the arena)"),
                    };
                    c.err(
                        format!("{p}.count"),
                        format!(
                            "{count} pucks of radius {radius:?} cannot fit in {size}; use fewer pucks or a larger region"
                        ),
                    );
                }
            }
            region.map(|(region, _)| Placement::Random { count, region })
        }
    };
    match (ok, placement) {
        (true, Some(placement)) => Some(PuckGroup {
            kind,
            shape,
            size,
            radius,
            placement,
        }),
        _ => None,
    }
}

/// A random group's `region`: a rectangle `{ min, max }` or a disc
/// `{ centre, radius }`, each wholly inside the arena, or `{ near, distance }`:
/// the named home grown by `distance` (a disc around a disc home, a
/// rectangle around a rectangular one), of which the part inside the arena
/// is used. Returns the region and the area pucks can use in it.
fn puck_region(
    c: &mut Checker,
    p: &str,
    r: &RegionFile,
    ctx: &Ctx,
    homes: &[HomeSpec],
) -> Option<(Region, f64)> {
    const FORMS: &str = "`{ min = [x, y], max = [x, y] }` (a rectangle), `{ centre = [x, y], radius = r }` (a disc) or `{ near = \"HOME\", distance = d }` (around a home)";
    let rect_form = r.min.is_some() || r.max.is_some();
    let disc_form = r.centre.is_some() || r.radius.is_some();
    let near_form = r.near.is_some() || r.distance.is_some();
    if [rect_form, disc_form, near_form].iter().filter(|b| **b).count() != 1 {
        c.err(p, format!("a region is exactly one of {FORMS}"));
        return None;
    }
    let arena = ctx.arena.rect();
    if rect_form {
        let (Some(min), Some(max)) = (r.min, r.max) else {
            c.err(p, "a rectangular region needs both `min` and `max`");
            return None;
        };
        let rg = rect(c, p, &RectFile { min, max })?;
        if !ctx.rect_inside(&rg) {
            c.err(
                p,
                format!(
                    "region {} .. {} does not lie inside the {}",
                    pt(rg.min),
                    pt(rg.max),
                    ctx.size()
                ),
            );
        }
        return Some((Region::Rect { rect: rg }, rg.width() * rg.height()));
    }
    if disc_form {
        let (Some(centre), Some(radius)) = (r.centre, r.radius) else {
            c.err(p, "a disc region needs both `centre` and `radius`");
            return None;
        };
        let centre = c.point(&format!("{p}.centre"), centre)?;
        let rp = format!("{p}.radius");
        if !c.finite(&rp, radius) {
            return None;
        }
        if radius <= 0.0 {
            c.err(rp, format!("must be greater than 0, got {radius:?}"));
            return None;
        }
        let region = Region::Disc { centre, radius };
        if !ctx.circle_inside(centre, radius) {
            c.err(
                format!("{p}.centre"),
                format!(
                    "the disc at {} with radius {radius:?} does not lie inside the {}",
                    pt(centre),
                    ctx.size()
                ),
            );
        }
        return Some((region, region.area()));
    }
    let names: Vec<&str> = homes.iter().map(|h| h.name.as_str()).collect();
    let Some(near) = &r.near else {
        c.err(
            p,
            "a region around a home needs `near = \"HOME\"` (a home's name)",
        );
        return None;
    };
    let Some(home) = homes.iter().find(|h| &h.name == near) else {
        c.err(
            format!("{p}.near"),
            format!(
                "unknown home `{near}`; valid: {}",
                if names.is_empty() {
                    "none are defined".to_string()
                } else {
                    list(&names)
                }
            ),
        );
        return None;
    };
    let Some(distance) = r.distance else {
        c.err(
            p,
            "a region around a home needs `distance` (metres beyond the home's edge, > 0)",
        );
        return None;
    };
    let d = c.positive(&format!("{p}.distance"), Some(distance), 1.0);
    if d != distance {
        return None;
    }
    let region = home.region.grown(d);
    let area = usable_area(&region, &arena, &home.region);
    if area <= 0.0 {
        c.err(
            format!("{p}.distance"),
            format!(
                "the area within {d:?} m of home `{near}` has no room inside the {}; use a larger distance",
                ctx.size()
            ),
        );
        return None;
    }
    Some((region, area))
}

/// The area of `region` inside `arena` and outside `hole`, estimated on a
/// 200 x 200 lattice over the region's bounds (deterministic; close enough
/// for the "can the pucks fit" check).
fn usable_area(region: &Region, arena: &Rect, hole: &Region) -> f64 {
    const N: usize = 200;
    let b = region.bounds();
    let (dx, dy) = (b.width() / N as f64, b.height() / N as f64);
    let mut inside = 0usize;
    for i in 0..N {
        for j in 0..N {
            let q = Vec2::new(b.min.x + (i as f64 + 0.5) * dx, b.min.y + (j as f64 + 0.5) * dy);
            if region.contains(q) && arena.contains(q) && !hole.contains(q) {
                inside += 1;
            }
        }
    }
    inside as f64 * dx * dy
}
