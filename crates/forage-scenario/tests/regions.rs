//! Rectangular homes and puck regions (rectangle, disc, near a home): what
//! they read into, and the errors a user sees when one is written wrong.

use forage_core::geom::{Rect, Region, Vec2};
use forage_core::scenario::Placement;
use forage_scenario::parse_str;

/// A two-kind world: a strip home along the west wall for red, a disc home
/// for green, and `pucks` appended as written.
fn world(homes: &str, pucks: &str) -> String {
    format!(
        r#"
[arena]
width = 20
height = 12
start = [10.0, 2.0]

[[kinds]]
name = "red"

[[kinds]]
name = "green"
{homes}
{pucks}
[robots]
count = 2
radius = 0.3
"#
    )
}

const HOMES: &str = r#"
[[homes]]
name = "nest"
rect = { min = [0.0, 0.0], max = [1.0, 12.0] }
accepts = "red"

[[homes]]
name = "green-home"
position = [16.0, 8.0]
radius = 1.5
accepts = "green"
"#;

#[test]
fn rectangular_homes_and_every_region_form_read_into_core_types() {
    let text = world(
        HOMES,
        r#"
[[pucks]]
kind = "red"
count = 4
region = { min = [4.0, 4.0], max = [8.0, 8.0] }

[[pucks]]
kind = "green"
count = 3
region = { centre = [12.0, 6.0], radius = 2.0 }

[[pucks]]
kind = "green"
count = 2
region = { near = "green-home", distance = 2.5 }

[[pucks]]
kind = "red"
count = 2
region = { near = "nest", distance = 1.0 }
"#,
    );
    let s = parse_str(&text, "regions.toml").unwrap();
    let nest = Rect {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(1.0, 12.0),
    };
    assert_eq!(s.homes[0].region, Region::Rect { rect: nest });
    assert_eq!(s.homes[0].position(), Vec2::new(0.5, 6.0));
    assert_eq!(
        s.homes[1].region,
        Region::Disc {
            centre: Vec2::new(16.0, 8.0),
            radius: 1.5
        }
    );
    let regions: Vec<Region> = s
        .pucks
        .iter()
        .map(|g| match &g.placement {
            Placement::Random { region, .. } => *region,
            p => panic!("{p:?}"),
        })
        .collect();
    assert_eq!(
        regions,
        vec![
            Region::Rect {
                rect: Rect {
                    min: Vec2::new(4.0, 4.0),
                    max: Vec2::new(8.0, 8.0)
                }
            },
            Region::Disc {
                centre: Vec2::new(12.0, 6.0),
                radius: 2.0
            },
            // A disc home grown by the distance: radius 1.5 + 2.5.
            Region::Disc {
                centre: Vec2::new(16.0, 8.0),
                radius: 4.0
            },
            // A strip grown by 1 m on every side (the part inside the arena is used).
            Region::Rect {
                rect: Rect {
                    min: Vec2::new(-1.0, -1.0),
                    max: Vec2::new(2.0, 13.0)
                }
            },
        ]
    );
    // And the world builds: every random puck lies in its region, off the homes.
    let w = forage_core::world::World::new(&s).unwrap();
    assert_eq!(w.pucks.len(), 11);
    let groups = [0, 0, 0, 0, 1, 1, 1, 2, 2, 3, 3];
    for (p, &g) in w.pucks.iter().zip(&groups) {
        assert!(
            regions[g].contains(p.pos),
            "puck {} at {:?} outside {:?}",
            p.id,
            p.pos,
            regions[g]
        );
        for h in &w.homes {
            assert!(
                !h.region.overlaps_disc(p.pos, p.radius),
                "puck {} on home {}",
                p.id,
                h.name
            );
        }
    }
}

/// The errors for `text`, one per line.
fn errors(text: &str) -> Vec<String> {
    match parse_str(text, "bad.toml") {
        Ok(_) => panic!("expected errors for:\n{text}"),
        Err(e) => e.to_string().lines().map(str::to_string).collect(),
    }
}

fn has(errs: &[String], prefix: &str) {
    assert!(
        errs.iter().any(|e| e.starts_with(prefix)),
        "no error starting `{prefix}` in:\n{}",
        errs.join("\n")
    );
}

#[test]
fn home_shape_errors_name_the_field_and_what_is_valid() {
    // Both shapes at once; a radius on a rectangle; a rectangle outside the
    // arena; two homes overlapping (rectangle and disc).
    let text = world(
        r#"
[[homes]]
name = "both"
position = [5.0, 5.0]
rect = { min = [4.0, 4.0], max = [6.0, 6.0] }

[[homes]]
name = "strip"
rect = { min = [0.0, 0.0], max = [1.0, 12.0] }
radius = 2.0

[[homes]]
name = "outside"
rect = { min = [18.0, 0.0], max = [21.0, 3.0] }

[[homes]]
name = "on-strip"
position = [1.5, 6.0]
radius = 1.0
"#,
        "[[pucks]]\nkind = \"red\"\ncount = 1\n",
    );
    let e = errors(&text);
    has(&e, "bad.toml:16:8: homes[0].rect: a home is either a disc (`position` and `radius`) or a rectangle (`rect`), not both");
    has(
        &e,
        "bad.toml:21:10: homes[1].radius: only applies to a disc home (`position`)",
    );
    has(&e, "bad.toml:25:8: homes[2].rect: home `outside` (18.0, 0.0) .. (21.0, 3.0) does not lie inside the 20 x 12 m arena");
    has(
        &e,
        "bad.toml:29:12: homes[3].position: home `on-strip` overlaps home `strip` (homes[1])",
    );
    // A strip too thin for a robot's centre to enter (radius 0.3 + margin 0.3 from the wall).
    let e = errors(&world(
        "[[homes]]\nrect = { min = [0.0, 0.0], max = [0.5, 12.0] }\n",
        "[[pucks]]\nkind = \"red\"\ncount = 1\n",
    ));
    has(&e, "bad.toml:13:8: homes[0].rect: home `home-0` is too close to the walls for a robot's centre to get inside it (robots keep their centre robots.radius + motion.safety_margin = 0.6 m from a wall)");
    // Neither shape.
    let e = errors(&world(
        "[[homes]]\nname = \"x\"\n",
        "[[pucks]]\nkind = \"red\"\ncount = 1\n",
    ));
    has(&e, "bad.toml:12:1: homes[0]: missing `position`, e.g. position = [2.5, 3.0] (or `rect = { min = [x, y], max = [x, y] }`");
}

#[test]
fn region_errors_name_the_field_and_what_is_valid() {
    let pucks = r#"
[[pucks]]
kind = "red"
count = 2
region = { centre = [5.0, 5.0], min = [1.0, 1.0], max = [2.0, 2.0] }

[[pucks]]
kind = "red"
count = 2
region = { near = "garage", distance = 2.0 }

[[pucks]]
kind = "green"
count = 2
region = { near = "green-home", distance = -1.0 }

[[pucks]]
kind = "green"
count = 2
region = { centre = [19.0, 6.0], radius = 2.0 }

[[pucks]]
kind = "green"
count = 2
region = { centre = [10.0, 6.0] }

[[pucks]]
kind = "green"
count = 100
region = { centre = [10.0, 6.0], radius = 1.0 }
"#;
    let e = errors(&world(HOMES, pucks));
    has(&e, "bad.toml:28:10: pucks[0].region: a region is exactly one of `{ min = [x, y], max = [x, y] }` (a rectangle), `{ centre = [x, y], radius = r }` (a disc) or `{ near = \"HOME\", distance = d }` (around a home)");
    has(
        &e,
        "bad.toml:33:19: pucks[1].region.near: unknown home `garage`; valid: `nest`, `green-home`",
    );
    has(
        &e,
        "bad.toml:38:44: pucks[2].region.distance: must be greater than 0, got -1.0",
    );
    has(&e, "bad.toml:43:21: pucks[3].region.centre: the disc at (19.0, 6.0) with radius 2.0 does not lie inside the 20 x 12 m arena");
    has(
        &e,
        "bad.toml:48:10: pucks[4].region: a disc region needs both `centre` and `radius`",
    );
    has(&e, "bad.toml:52:9: pucks[5].count: 100 pucks of radius 0.3 cannot fit in a region of 3.142 m^2 (inside the arena)");
}
