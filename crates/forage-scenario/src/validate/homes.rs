//! `[[homes]]`: discs or rectangles inside the arena, clear of obstacles and
//! of each other, and the kinds each accepts.

use super::checker::{pt, rect, Checker, Ctx};
use super::obstacles::obstacle_name;
use crate::file::{Accepts, HomeFile};
use forage_core::geom::{Obstacle, Region, Vec2};
use forage_core::mission::change::rules;
use forage_core::scenario::{defaults, HomeSpec};

pub(super) fn check(
    c: &mut Checker,
    homes_file: &[HomeFile],
    ctx: &Ctx,
    obstacles: &[(usize, Obstacle)],
) -> Vec<HomeSpec> {
    if homes_file.is_empty() {
        c.err(
            "homes",
            "at least one [[homes]] table is needed, e.g. [[homes]] position = [2.5, 3.0]",
        );
    }
    let mut homes: Vec<HomeSpec> = Vec::new();
    let mut home_ok: Vec<bool> = Vec::new();
    for (i, h) in homes_file.iter().enumerate() {
        let p = format!("homes[{i}]");
        let name = match &h.name {
            Some(n) if n.trim().is_empty() => {
                c.err(
                    format!("{p}.name"),
                    "must not be empty; leave it out for the default `home-{index}`",
                );
                n.clone()
            }
            Some(n) => n.clone(),
            None => defaults::home_name(i),
        };
        if homes.iter().any(|o| o.name == name) {
            c.err(
                format!("{p}.name"),
                format!("home `{name}` is defined twice; home names must be unique"),
            );
        }
        let (region, ok) = home_region(c, &p, h, &name, ctx, obstacles);
        if ok {
            for (j, o) in homes.iter().enumerate() {
                if !home_ok[j] || !o.region.overlaps(&region) {
                    continue;
                }
                let at = match h.rect {
                    Some(_) => format!("{p}.rect"),
                    None => format!("{p}.position"),
                };
                let msg = match (o.region, region) {
                    (
                        Region::Disc { centre: oc, radius: or },
                        Region::Disc { centre, radius },
                    ) => format!(
                        "home `{name}` overlaps home `{}` (homes[{j}]): centres {:.3} m apart, radii sum {} m; move them apart or make them smaller",
                        o.name,
                        oc.dist(centre),
                        or + radius
                    ),
                    _ => format!(
                        "home `{name}` overlaps home `{}` (homes[{j}]); move them apart or make them smaller",
                        o.name
                    ),
                };
                c.err(at, msg);
            }
        }
        let accepts = match &h.accepts {
            None => None,
            Some(Accepts::One(s)) if s == "all" => None,
            Some(Accepts::One(s)) => match ctx.kind(s) {
                Some(k) => Some(vec![k]),
                None => {
                    c.err(
                        format!("{p}.accepts"),
                        format!("unknown kind `{s}`; valid: \"all\" or {}", ctx.kinds_list()),
                    );
                    Some(vec![])
                }
            },
            Some(Accepts::List(v)) => {
                if v.is_empty() {
                    c.err(
                        format!("{p}.accepts"),
                        "an empty list accepts nothing; name at least one kind or use \"all\"",
                    );
                }
                let mut ids = Vec::new();
                for (j, s) in v.iter().enumerate() {
                    match ctx.kind(s) {
                        Some(k) if !ids.contains(&k) => ids.push(k),
                        Some(_) => {}
                        None => c.err(
                            format!("{p}.accepts[{j}]"),
                            format!("unknown kind `{s}`; valid kinds: {}", ctx.kinds_list()),
                        ),
                    }
                }
                Some(ids)
            }
        };
        homes.push(HomeSpec {
            name,
            region,
            accepts,
        });
        home_ok.push(ok);
    }
    homes
}

/// A home's area: `position` (+ `radius`) for a disc, or `rect` for a
/// rectangle; inside the arena and clear of obstacles. Returns the region
/// and whether it is sound enough to compare with other homes.
fn home_region(
    c: &mut Checker,
    p: &str,
    h: &HomeFile,
    name: &str,
    ctx: &Ctx,
    obstacles: &[(usize, Obstacle)],
) -> (Region, bool) {
    let nowhere = Region::Disc {
        centre: Vec2::ZERO,
        radius: defaults::HOME_RADIUS,
    };
    let (width, height) = (ctx.arena.width, ctx.arena.height);
    let (region, at) = match (&h.position, &h.rect) {
        (Some(_), Some(_)) => {
            c.err(
                format!("{p}.rect"),
                "a home is either a disc (`position` and `radius`) or a rectangle (`rect`), not both; remove one",
            );
            return (nowhere, false);
        }
        (None, None) => {
            c.err(
                p,
                "missing `position`, e.g. position = [2.5, 3.0] (or `rect = { min = [x, y], max = [x, y] }` for a rectangular home)",
            );
            return (nowhere, false);
        }
        (None, Some(r)) => {
            if h.radius.is_some() {
                c.err(
                    format!("{p}.radius"),
                    "only applies to a disc home (`position`); a rectangular home's size is its `rect`",
                );
            }
            let Some(rect) = rect(c, &format!("{p}.rect"), r) else {
                return (nowhere, false);
            };
            let region = Region::Rect { rect };
            if !ctx.rect_inside(&rect) {
                c.err(
                    format!("{p}.rect"),
                    format!(
                        "home `{name}` {} .. {} does not lie inside the {}",
                        pt(rect.min),
                        pt(rect.max),
                        ctx.size()
                    ),
                );
                return (region, false);
            }
            let room = ctx.arena.rect().shrink(ctx.wall_keep);
            if rect.max.x <= room.min.x
                || rect.min.x >= room.max.x
                || rect.max.y <= room.min.y
                || rect.min.y >= room.max.y
            {
                c.err(
                    format!("{p}.rect"),
                    format!(
                        "home `{name}` is too close to the walls for a robot's centre to get inside it (robots keep their centre robots.radius + motion.safety_margin = {:?} m from a wall); widen it to reach at least {:?} m from the walls",
                        ctx.wall_keep, ctx.wall_keep
                    ),
                );
            }
            (region, format!("{p}.rect"))
        }
        (Some(pp), None) => {
            let hr = c.positive(&format!("{p}.radius"), h.radius, defaults::HOME_RADIUS);
            let Some(pos) = c.point(&format!("{p}.position"), *pp) else {
                return (nowhere, false);
            };
            let region = Region::Disc {
                centre: pos,
                radius: hr,
            };
            if !ctx.circle_inside(pos, hr) {
                c.err(
                    format!("{p}.position"),
                    format!(
                        "home `{name}` at {} with radius {hr} does not lie inside the {}; its centre must be in [{hr}, {}] x [{hr}, {}]",
                        pt(pos),
                        ctx.size(),
                        width - hr,
                        height - hr
                    ),
                );
                return (region, false);
            }
            (region, format!("{p}.position"))
        }
    };
    for (oi, o) in obstacles {
        if rules::covers_home(o, &region) {
            c.err(&at, format!("home `{name}` overlaps {}", obstacle_name(*oi, o)));
        }
    }
    (region, true)
}
