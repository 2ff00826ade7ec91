//! `[[homes]]`: discs or rectangles inside the arena, clear of obstacles and
//! of each other, and the kinds each accepts.

use super::checker::{pt, rect, Checker, Ctx, Short};
use super::near::BoxGrid;
use super::obstacles::{obstacle_name, Placed};
use crate::file::{Accepts, HomeFile};
use forage_core::geom::{Region, Vec2};
use forage_core::mission::change::rules;
use forage_core::scenario::{defaults, HomeSpec};

pub(super) fn check(
    c: &mut Checker,
    homes_file: &[HomeFile],
    ctx: &Ctx,
    obstacles: &Placed,
) -> Vec<HomeSpec> {
    if homes_file.is_empty() {
        c.err(
            "homes",
            "at least one [[homes]] table is needed, e.g. [[homes]] position = [2.5, 3.0]",
        );
    }
    let mut homes: Vec<HomeSpec> = Vec::new();
    let mut home_ok: Vec<bool> = Vec::new();
    // The names so far: one look-up per home, not a scan.
    let mut names: std::collections::HashSet<String> = std::collections::HashSet::new();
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
        if !names.insert(name.clone()) {
            c.err(
                format!("{p}.name"),
                format!("home `{name}` is defined twice; home names must be unique"),
            );
        }
        let (region, ok) = home_region(c, &p, h, &name, ctx, obstacles);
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
    overlaps(c, homes_file, &homes, &home_ok);
    homes
}

/// Every pair of sound homes that overlap, reported at the later one, the
/// pairs found through a grid of the homes' bounds ([`pairs`]).
fn overlaps(c: &mut Checker, homes_file: &[HomeFile], homes: &[HomeSpec], home_ok: &[bool]) {
    // The field's path, made once per home (a home may overlap thousands).
    let mut at = (usize::MAX, String::new());
    pairs(homes, home_ok, |i, j| {
        let (h, o) = (&homes[i], &homes[j]);
        if at.0 != i {
            at = (
                i,
                match homes_file[i].rect {
                    Some(_) => format!("homes[{i}].rect"),
                    None => format!("homes[{i}].position"),
                },
            );
        }
        c.err_with(&at.1, || match (o.region, h.region) {
            (Region::Disc { centre: oc, radius: or }, Region::Disc { centre, radius }) => format!(
                "home `{}` overlaps home `{}` (homes[{j}]): centres {:.3} m apart, radii sum {:?} m; move them apart or make them smaller",
                h.name,
                o.name,
                oc.dist(centre),
                or + radius
            ),
            _ => format!(
                "home `{}` overlaps home `{}` (homes[{j}]); move them apart or make them smaller",
                h.name, o.name
            ),
        });
    });
}

/// Calls `f(i, j)` for each pair j < i of sound homes that overlap, by i
/// then j: what comparing every pair finds, comparing only the homes whose
/// bounds meet.
pub(super) fn pairs(homes: &[HomeSpec], ok: &[bool], mut f: impl FnMut(usize, usize)) {
    let sound = |i: usize| ok.get(i).copied().unwrap_or(false);
    let bounds = homes
        .iter()
        .enumerate()
        .map(|(i, h)| {
            if sound(i) {
                h.region.bounds()
            } else {
                // Never met: a home already reported is not compared.
                forage_core::geom::Rect {
                    min: Vec2::new(f64::NAN, f64::NAN),
                    max: Vec2::new(f64::NAN, f64::NAN),
                }
            }
        })
        .collect();
    let grid = BoxGrid::new(bounds);
    let mut near = Vec::new();
    for (i, h) in homes.iter().enumerate() {
        if !sound(i) {
            continue;
        }
        grid.meeting(&h.region.bounds(), &mut near);
        for &j in near.iter().take_while(|&&j| j < i) {
            if homes[j].region.overlaps(&h.region) {
                f(i, j);
            }
        }
    }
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
    obstacles: &Placed,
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
                        "home `{name}` at {} with radius {} does not lie inside the {}; its centre must be in [{1}, {}] x [{1}, {}]",
                        pt(pos),
                        Short(hr),
                        ctx.size(),
                        Short(width - hr),
                        Short(height - hr)
                    ),
                );
                return (region, false);
            }
            (region, format!("{p}.position"))
        }
    };
    for (oi, o) in obstacles.meeting(&region.bounds()) {
        if rules::covers_home(o, &region) {
            c.err(&at, format!("home `{name}` overlaps {}", obstacle_name(*oi, o)));
        }
    }
    (region, true)
}

#[cfg(test)]
mod tests {
    use super::pairs;
    use forage_core::geom::{Rect, Region, Vec2};
    use forage_core::scenario::HomeSpec;
    use proptest::prelude::*;

    fn region() -> impl Strategy<Value = Region> {
        let c = (0i32..30).prop_map(|v| v as f64 * 0.5);
        let size = (1i32..8).prop_map(|v| v as f64 * 0.25);
        prop_oneof![
            (c.clone(), c.clone(), size.clone()).prop_map(|(x, y, r)| Region::Disc {
                centre: Vec2::new(x, y),
                radius: r
            }),
            (c.clone(), c, size.clone(), size).prop_map(|(x, y, w, h)| Region::Rect {
                rect: Rect {
                    min: Vec2::new(x, y),
                    max: Vec2::new(x + w, y + h)
                }
            }),
        ]
    }

    proptest! {
        /// The grid's pairs are every pair's: the same pairs in the same order.
        #[test]
        fn overlapping_homes_are_found_as_comparing_every_pair_finds_them(
            regions in proptest::collection::vec(region(), 0..50),
            ok in proptest::collection::vec(proptest::bool::weighted(0.9), 50),
        ) {
            let homes: Vec<HomeSpec> = regions
                .into_iter()
                .enumerate()
                .map(|(i, region)| HomeSpec { name: format!("h{i}"), region, accepts: None })
                .collect();
            let mut got = Vec::new();
            pairs(&homes, &ok, |i, j| got.push((i, j)));
            let mut want = Vec::new();
            for i in 0..homes.len() {
                for j in 0..i {
                    if ok[i] && ok[j] && homes[j].region.overlaps(&homes[i].region) {
                        want.push((i, j));
                    }
                }
            }
            prop_assert_eq!(got, want);
        }
    }
}
