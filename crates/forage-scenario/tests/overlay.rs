//! MissionLab overlays: every construct of the grammar, what each becomes
//! in the scenario, the warnings for what forage does not model (at the
//! right lines), refusals at the right line and column, and mutated
//! overlays that never panic.

use forage_core::geom::{Obstacle, Vec2};
use forage_core::id::KindId;
use forage_scenario::overlay::{import, Boundaries, ImportOptions, Imported};
use proptest::prelude::*;

const EVERY: &str = include_str!("overlays/every-construct.ovl");

fn opts() -> ImportOptions {
    ImportOptions::new("t", 2)
}

fn ok(text: &str) -> Imported {
    import(text, "t.ovl", &opts()).unwrap_or_else(|e| panic!("refused:\n{}", e.join("\n")))
}

fn refused(text: &str) -> Vec<String> {
    match import(text, "t.ovl", &opts()) {
        Ok(i) => panic!("imported:\n{}", i.toml),
        Err(e) => e,
    }
}

/// Whether some rectangle obstacle covers the point.
fn walled(sc: &forage_core::scenario::Scenario, x: f64, y: f64) -> bool {
    sc.obstacles.iter().any(|o| match o {
        Obstacle::Rect { rect } => rect.min.x <= x && x <= rect.max.x && rect.min.y <= y && y <= rect.max.y,
        Obstacle::Circle { .. } => false,
    })
}

/// The warning naming `line` whose text contains `what`.
fn warned(i: &Imported, line: usize, what: &str) -> bool {
    i.warnings
        .iter()
        .any(|w| w.starts_with(&format!("every.ovl:{line}:")) && w.contains(what))
}

#[test]
fn every_construct_becomes_what_the_docs_say() {
    let i = import(EVERY, "every.ovl", &opts()).unwrap();
    // The round trip: what import returns loads as a scenario, on its own.
    let sc = forage_scenario::parse_str(&i.toml, "every.toml").unwrap();
    assert_eq!((sc.arena.width, sc.arena.height), (40.0, 30.0));
    // ORIGIN 1 1 shifts every later point: PP StartPlace* 2 2 is at (3, 3).
    assert_eq!(sc.arena.start, Vec2::new(3.0, 3.0));
    assert_eq!(
        sc.description,
        "Every construct; imported from the MissionLab overlay every.ovl; site: A test site"
    );
    // Kinds in order of first use; `Red` is red, "Light Blue" X11's lightblue;
    // BASKET is a green container, ATTRACTOR an orange movable object.
    let kinds: Vec<(&str, &str)> = sc
        .kinds
        .iter()
        .map(|k| (k.name.as_str(), k.colour.as_str()))
        .collect();
    assert_eq!(
        kinds,
        [
            ("red", "#d62728"),
            ("lightblue", "#add8e6"),
            ("green", "#2ca02c"),
            ("orange", "#ff7f0e")
        ]
    );
    // Homes: the red container (diameter 3) takes the colours with no
    // container of their own; the basket (default diameter 0.4) green.
    assert_eq!(sc.homes.len(), 2);
    assert_eq!(
        (sc.homes[0].position(), sc.homes[0].region.extent()),
        (Vec2::new(6.0, 26.0), 1.5)
    );
    assert_eq!(sc.homes[0].accepts, Some(vec![KindId(0), KindId(1), KindId(3)]));
    assert_eq!(
        (sc.homes[1].position(), sc.homes[1].region.extent()),
        (Vec2::new(36.0, 6.0), 0.2)
    );
    assert_eq!(sc.homes[1].accepts, Some(vec![KindId(2)]));
    // Pucks: one group per kind and radius, in the overlay's order; the
    // FIXED object is not one.
    let groups: Vec<(KindId, f64, Vec<Vec2>)> = sc
        .pucks
        .iter()
        .map(|g| match &g.placement {
            forage_core::scenario::Placement::At(ps) => (g.kind, g.radius, ps.clone()),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        groups,
        [
            (KindId(0), 0.3, vec![Vec2::new(11.0, 11.0), Vec2::new(13.0, 11.0)]),
            (KindId(1), 0.5, vec![Vec2::new(15.0, 11.0)]),
            (KindId(3), 0.2, vec![Vec2::new(31.0, 6.0)]),
        ]
    );
    // Obstacles: the three circles (a height ignored, a stray comma
    // skipped), then the walls.
    let circles: Vec<(Vec2, f64)> = sc
        .obstacles
        .iter()
        .filter_map(|o| match o {
            Obstacle::Circle { centre, radius } => Some((*centre, *radius)),
            Obstacle::Rect { .. } => None,
        })
        .collect();
    assert_eq!(
        circles,
        [
            (Vec2::new(21.0, 6.0), 1.0),
            (Vec2::new(26.0, 6.0), 0.5),
            (Vec2::new(11.0, 6.0), 1.0)
        ]
    );
    // WALL w1: one 0.2 m thick rectangle along (16, 16)-(26, 16).
    assert!(sc.obstacles.iter().any(|o| matches!(o, Obstacle::Rect { rect }
        if (rect.min.x, rect.min.y, rect.max.x, rect.max.y) == (15.9, 15.9, 26.1, 16.1))));
    // WALL w2, slanted over two lines: a staircase covering its line.
    for f in 0..=10 {
        let t = f as f64 / 10.0;
        assert!(walled(&sc, 29.0 + 6.0 * t, 13.0 + 6.0 * t), "w2 at {t}");
    }
    assert!(!walled(&sc, 32.0, 14.0) && !walled(&sc, 30.0, 18.0));
    // The BOUNDARY over three lines is a wall: (1, 29)-(9, 29)-(9, 23)-(1, 23) ...
    for (x, y) in [
        (2.0, 29.0),
        (8.0, 29.0),
        (9.0, 28.0),
        (9.0, 23.5),
        (2.0, 23.0),
        (7.0, 23.0),
    ] {
        assert!(walled(&sc, x, y), "boundary at ({x}, {y})");
    }
    // ... with the DOOR (4..6 on y = 23) and the GAP (1 m on x = 9, centred
    // on y = 25) cut out of it, as wide as they are.
    for (x, y) in [
        (4.01, 23.0),
        (5.0, 23.0),
        (5.99, 23.0),
        (9.0, 24.51),
        (9.0, 25.0),
        (9.0, 25.49),
    ] {
        assert!(!walled(&sc, x, y), "opening at ({x}, {y})");
    }
    for (x, y) in [(3.99, 23.0), (6.01, 23.0), (9.0, 24.49), (9.0, 25.51)] {
        assert!(walled(&sc, x, y), "no wall at ({x}, {y})");
    }
    // The weather zone is not a wall.
    assert!(!walled(&sc, 2.5, 2.5));
    // What is not modelled is a warning at its line.
    for (line, what) in [
        (7, "`HEADING`"),
        (8, "`GLOBAL_REF_POINT`"),
        (9, "`LOAD-MAP` (a background map image)"),
        (10, "`HEIGHTMAP`"),
        (11, "`SET` (a display setting"),
        (12, "`SCALE` (a display setting"),
        (17, "`SP` (a labelled point other than the start"),
        (18, "`PP` (a labelled point other than the start, `StartPlace`): forage does not model labelled points; not imported (also line 51)"),
        (24, "`OBJECT ... FIXED`"),
        (29, "`OBSTACLE` height"),
        (30, "`,` is not part of the overlay language"),
        (32, "`WALL` height"),
        (33, "slanted `WALL`: imported as a staircase of axis-aligned rectangles"),
        (40, "`ROOM`"),
        (41, "`HALLWAY`"),
        (42, "`AA` (an assembly area"),
        (43, "`ATK` (an attack position"),
        (44, "`AXIS` (an axis of advance"),
        (45, "`BP` (a battle position"),
        (46, "`OBJ` (an objective"),
        (47, "`LD/LC` (a line of departure, a labelled line MissionLab draws): forage does not model labelled lines; not imported (also line 48)"),
        (49, "`PL` (a phase line"),
        (50, "`WAYPOINT-FILE`"),
        (52, "`BOUNDARY` named `WeatherZone`"),
    ] {
        assert!(warned(&i, line, what), "no warning `{what}` at line {line} in:\n{}", i.warnings.join("\n"));
    }
    // Nothing else: the DOOR and the GAP opened the boundary, every other
    // construct is imported.
    assert_eq!(i.warnings.len(), 24, "{}", i.warnings.join("\n"));
    // The header of the scenario lists them too.
    assert!(i.toml.contains("# lines 47, 48: `LD/LC` (a line of departure"));
}

#[test]
fn keywords_are_case_insensitive_and_comments_start_with_two_dashes() {
    let upper = ok("MISSION-AREA 20 20 -- the area\nCONTROL MEASURES:\nPP StartPlace 3 3\nOBJECT 5 5 3 CONTAINER RED\nOBJECT 10 10 0.6 MOVABLE RED\nOBSTACLE 15 15 1\nWALL W 2 18 8 18\n");
    let mixed = ok("Mission-Area 20 20\n--CONTROL MEASURES: not this one\nControl Measures:\npp StartPlace 3 3\nObject 5 5 3 Container red\nobject 10 10 0.6 Movable Red -- a comment\nObstacle 15 15 1\nWall W 2 18\n     8 18\n");
    let strip = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split("  #").next().unwrap_or(l).to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&upper.toml), strip(&mixed.toml));
    assert!(
        upper.warnings.is_empty() && mixed.warnings.is_empty(),
        "{:?} {:?}",
        upper.warnings,
        mixed.warnings
    );
}

#[test]
fn an_overlay_without_container_pucks_or_start_still_imports_and_says_so() {
    let i = ok("MISSION-AREA 20 15\nCONTROL MEASURES:\nOBSTACLE 10 10 1\n");
    let sc = forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
    assert_eq!(sc.arena.start, Vec2::new(2.5, 3.0));
    assert_eq!(sc.homes.len(), 1);
    assert_eq!(sc.homes[0].position(), Vec2::new(2.5, 3.0));
    // As large as fits, up to 1.5 m: 2.5 m from the west wall, 3 from the south.
    assert_eq!(sc.homes[0].region.extent(), 1.5);
    assert_eq!(sc.pucks.iter().map(|g| g.count()).sum::<usize>(), 0);
    let all = i.warnings.join("\n");
    for w in [
        "t.ovl:1:1: no `PP StartPlace X Y`: the robots start at forage's default start (2.5, 3.0)",
        "t.ovl:1:1: no `OBJECT X Y D CONTAINER COLOUR`: forage needs a home, so one of radius 1.5 m is made at the start (2.5, 3.0), accepting every kind",
        "t.ovl:1:1: no `OBJECT X Y D MOVABLE COLOUR`: the scenario has no pucks to forage",
    ] {
        assert!(all.contains(w), "missing `{w}` in\n{all}");
    }
    // No MISSION-AREA: MissionLab's 1000 x 1000 m.
    let i = ok("SITE here\nCONTROL MEASURES:\nPP StartPlace 5 5\n");
    assert!(i.toml.contains("width = 1000.0"));
    assert!(i.warnings[0].contains("no `MISSION-AREA W H`: MissionLab's default mission area, 1000 x 1000 m"));
}

#[test]
fn a_start_without_room_for_a_robot_moves_to_the_nearest_place_with_room() {
    // The start 0.3 m from a wall: a robot of radius 0.7 needs 0.75 m
    // (with 5 cm to spare) from the wall's face at y = 5.1.
    let text = "MISSION-AREA 20 20\nCONTROL MEASURES:\nPP StartPlace 10 5.4\nWALL w 2 5 18 5\n";
    let i = ok(text);
    let sc = forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
    assert_eq!(sc.arena.start, Vec2::new(10.0, 5.85));
    assert!(i.warnings.iter().any(|w| w.starts_with("t.ovl:3:1: the start (10.0, 5.4) has no room for a robot of radius 0.7 m (MissionLab's robots have no body): moved 0.45 m to (10.0, 5.85)")), "{:?}", i.warnings);
    // A smaller robot fits where it is.
    let small = import(
        text,
        "t.ovl",
        &ImportOptions {
            robot_radius: Some(0.2),
            ..opts()
        },
    )
    .unwrap();
    let sc = forage_scenario::parse_str(&small.toml, "x.toml").unwrap();
    assert_eq!(
        (sc.arena.start, sc.robots.body.radius),
        (Vec2::new(10.0, 5.4), 0.2)
    );
}

#[test]
fn boundaries_give_way_to_objects_on_them_and_can_be_left_out() {
    let text = "MISSION-AREA 20 20\nCONTROL MEASURES:\nPP StartPlace 3 3\nOBJECT 15 15 2 Container red\nBOUNDARY b 2 10 18 10\nOBJECT 10 10 0.6 Movable red\nDOOR d 4 10 6 10\n";
    let i = ok(text);
    let sc = forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
    assert!(walled(&sc, 3.0, 10.0) && walled(&sc, 14.0, 10.0));
    // The puck's radius, the wall's half thickness and 5 cm: 0.45 m each way.
    // The cut ends are padded like any wall end: the gap is 9.65 .. 10.35.
    assert!(!walled(&sc, 9.7, 10.0) && !walled(&sc, 10.3, 10.0) && walled(&sc, 9.6, 10.0));
    assert!(!walled(&sc, 4.01, 10.0) && !walled(&sc, 5.99, 10.0) && walled(&sc, 3.99, 10.0));
    assert!(
        i.warnings
            .iter()
            .any(|w| w.starts_with("t.ovl:5:12: `BOUNDARY` cut where an object or the start lies on it")),
        "{:?}",
        i.warnings
    );
    // --boundaries drawn: no walls, each boundary and opening a warning.
    let drawn = import(
        text,
        "t.ovl",
        &ImportOptions {
            boundaries: Boundaries::Drawn,
            ..opts()
        },
    )
    .unwrap();
    let sc = forage_scenario::parse_str(&drawn.toml, "x.toml").unwrap();
    assert!(sc.obstacles.is_empty());
    assert!(drawn.warnings.iter().any(|w| w.starts_with("t.ovl:5:1: `BOUNDARY` (a line MissionLab draws but its robots do not sense): not imported (--boundaries drawn)")));
    assert!(drawn
        .warnings
        .iter()
        .any(|w| w.starts_with("t.ovl:7:1: `DOOR` opens nothing: boundaries are not imported")));
}

#[test]
fn utm_points_are_metres_from_a_utm_origin() {
    // 0.0001 degrees of latitude north and 0.0001 of longitude east, at 35 N.
    let i = ok("MISSION-AREA 30 30\nORIGIN UTM LAT 34.9999 LON 85.9999\nCONTROL MEASURES:\nPP StartPlace* UTM LON 86.0 LAT 35.0 0.01\n");
    let sc = forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
    // Metres on the ground, estimated on a sphere: the distance within
    // 0.5 %, the bearing within 1.5 degrees (UTM's grid north is turned from
    // true north by about half a degree here, a degree off its meridian).
    let r = 6_371_000.0f64;
    let north = r * 0.0001f64.to_radians();
    let east = north * 35.0f64.to_radians().cos();
    let (x, y) = (sc.arena.start.x, sc.arena.start.y);
    assert!(
        (x.hypot(y) / east.hypot(north) - 1.0).abs() < 5e-3,
        "({x}, {y}) vs ({east}, {north})"
    );
    assert!(
        (y.atan2(x) - north.atan2(east)).to_degrees().abs() < 1.5,
        "({x}, {y}) vs ({east}, {north})"
    );
}

#[test]
fn many_slanted_walls_are_drawn_coarser_to_stay_within_the_obstacle_limit() {
    // Forty 45-degree walls 100 m long would be 40 x 500 steps at the usual
    // size, over the limit of 10,000 obstacles.
    let mut text = String::from("MISSION-AREA 500 500\nCONTROL MEASURES:\nPP StartPlace 490 5\n");
    for k in 0..40 {
        text += &format!("WALL w{k} {} 10 {} 110\n", 10 + 10 * k, 110 + 10 * k);
    }
    let i = ok(&text);
    let sc = forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
    assert!(
        sc.obstacles.len() <= 10_000 && sc.obstacles.len() > 5_000,
        "{}",
        sc.obstacles.len()
    );
    assert!(i.warnings.iter().any(|w| w.contains("within 0.55 m of the line (steps coarser than the usual so that the walls stay within forage's obstacle limit)")), "{:?}", i.warnings);
}

#[test]
fn malformed_overlays_are_refused_at_their_line_and_column() {
    let head = "MISSION-AREA 20 20\nCONTROL MEASURES:\nPP StartPlace 3 3\nOBJECT 5 5 3 Container red\n";
    for (body, want) in [
        ("OBSTACLE 1 x 3\n", "t.ovl:5:12: `OBSTACLE` needs a y coordinate in metres (coordinates come in pairs) (a number), got the word `x`"),
        ("OBSTACLE 5a 1 1\n", "t.ovl:5:10: `OBSTACLE` needs an x coordinate in metres (a number), got `5a`"),
        ("OBSTACLE 5 5 0\n", "t.ovl:5:14: `OBSTACLE`: the radius must be greater than 0 m, got 0"),
        ("OBSTACLE 5 5 1e999\n", "t.ovl:5:14: `OBSTACLE`: a radius in metres is too large to be a number"),
        ("Gap Door 1 1 2 2\n", "t.ovl:5:5: `GAP` needs a name (a word, or a \"quoted string\"; keywords such as `Door` or `Fixed` must be quoted), got the keyword `DOOR`"),
        ("BOUNDARY b 1 1\n  2 2 3\n", "t.ovl:6:7: `BOUNDARY`: a number left over after 2 points; its points are X Y pairs and it takes no width"),
        ("OBJECT 1 1 1 red\n", "t.ovl:5:14: `OBJECT X Y DIAMETER` is followed by MOVABLE, FIXED or CONTAINER, got the word `red`"),
        ("OBJECT 1 1 1 Movable \"x/y\"\n", "t.ovl:5:22: the colour `x/y` cannot name a forage kind"),
        ("OBJECT 1 1 0 Movable red\n", "t.ovl:5:12: `OBJECT`: the diameter must be greater than 0 m, got 0"),
        ("OBJECT 1 1 1 Movable\n", "t.ovl:5:21: `OBJECT ... MOVABLE` needs a colour"),
        ("SITE \"open\nOBSTACLE 1 1 1\n", "t.ovl:5:6: a string opened with `\"` is not closed on its line"),
        ("MISSION-AREA 10 10\n", "t.ovl:5:1: `MISSION-AREA` belongs to the header, before `CONTROL MEASURES:` (line 2); move it up"),
        ("CONTROL MEASURES:\n", "t.ovl:5:1: a second `CONTROL MEASURES:` (the first is on line 2); an overlay has one"),
        ("Robot 1 1\n", "t.ovl:5:1: the word `Robot` where a statement should begin"),
        ("// a comment\n", "t.ovl:5:4: the word `a` where a statement should begin; a statement begins with a keyword such as MISSION-AREA, OBSTACLE, WALL, BOUNDARY or OBJECT (a comment in an overlay starts with `--`)"),
        ("HALLWAY h CENTERLINE 1 1 2 2 EXTENTS 1 1\n", "t.ovl:5:30: `HALLWAY` expects `WIDTH` here, got the keyword `EXTENTS`"),
        ("PP p UTM LAT 95 LON 3\n", "t.ovl:5:14: `PP`: UTM covers latitudes from -84 to 84 degrees"),
        ("PP p UTM 95 3\n", "t.ovl:5:10: `PP`: `UTM` is followed by `LAT a LON b` or `LON b LAT a`, got the number 95"),
        ("WALL\n", "t.ovl:5:5: `WALL` needs a name"),
        // The validator's findings, at the overlay line that made them.
        ("OBJECT 30 30 0.6 Movable red\n", "t.ovl:5: `OBJECT ... MOVABLE` (pucks[0].positions[0]): pucks[0].positions[0]: puck at (30.0, 30.0) is outside the 20 x 20 m arena"),
        ("OBJECT 5 5 2 Container red\n", "t.ovl:5: `OBJECT ... CONTAINER` (homes[1]): homes[1].position: home `home-red-1` overlaps home `home-red-0` (homes[0])"),
        ("OBJECT 10 10 0.6 Movable red\nWALL w 8 10 12 10\n", "t.ovl:5: `OBJECT ... MOVABLE` (pucks[0].positions[0]): pucks[0].positions[0]: puck at (10.0, 10.0) overlaps obstacles[0] (rect) (obstacles[0] is the `WALL` on line 6)"),
    ] {
        let errs = refused(&format!("{head}{body}"));
        assert!(errs.iter().any(|e| e.starts_with(want)), "want `{want}`, got:\n{}", errs.join("\n"));
        for e in &errs {
            assert!(e.starts_with("t.ovl:") && !e.contains('\n'), "{e:?}");
        }
    }
    for (text, want) in [
        ("MISSION-AREA 10 10\nOBSTACLE 1 1 1\n", "t.ovl:2:1: `OBSTACLE` before `CONTROL MEASURES:`; MissionLab reads control measures and objects only after that line: add it above this one"),
        ("MISSION-AREA 10 10\n", "t.ovl:1:19: no `CONTROL MEASURES:` line"),
        ("MISSION-AREA 10 10\nCONTROL MEASURES:\n", "t.ovl:2:1: nothing after `CONTROL MEASURES:`"),
        ("CONTROL MEASURES:\nPP StartPlace 1 1\n", "t.ovl:1:1: `CONTROL MEASURES:` before any header statement"),
        ("MISSION-AREA 0 10\nCONTROL MEASURES:\nPP StartPlace 1 1\n", "t.ovl:1:14: `MISSION-AREA`: the width must be greater than 0 m, got 0"),
        ("MISSION-AREA 1e6 10\nCONTROL MEASURES:\nPP StartPlace 1 1\n", "t.ovl:1:14: `MISSION-AREA`: the width, 1000000.0 m, is above forage's limit of 100000 m for the arena's side"),
        ("MISSION-AREA 10\nCONTROL MEASURES:\nPP StartPlace 1 1\n", "t.ovl:2:1: `MISSION-AREA` needs a height in metres (a number), got the keyword `CONTROL MEASURES:`"),
    ] {
        let errs = refused(text);
        assert!(errs.iter().any(|e| e.starts_with(want)), "want `{want}`, got:\n{}", errs.join("\n"));
    }
    // Every error at once: the reader picks up at the next keyword.
    let errs = refused(&format!(
        "{head}OBSTACLE 1 x 3\nOBSTACLE 2 2 2\nWALL\nOBSTACLE 1 1 -1\n"
    ));
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(errs[0].starts_with("t.ovl:5:12:") && errs[1].starts_with("t.ovl:8:1:"));
}

#[test]
fn the_shipped_overlays_import() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/overlays");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let i =
            import(&text, &p.display().to_string(), &opts()).unwrap_or_else(|e| panic!("{}", e.join("\n")));
        forage_scenario::parse_str(&i.toml, "x.toml").unwrap();
        n += 1;
    }
    assert!(n >= 2);
}

/// A mutated overlay: lines deleted, duplicated or swapped, bytes changed,
/// numbers and keywords replaced.
#[derive(Clone, Debug)]
enum Edit {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    SetByte(usize, u8),
    Insert(usize, &'static str),
}

const PIECES: &[&str] = &[
    " 1e308",
    " -1e308",
    " 0",
    " -1",
    " 5e-324",
    " nan",
    " \"",
    " --",
    " UTM LAT 90 LON 0",
    " UTM",
    " CONTROL MEASURES:",
    " OBJECT",
    " Movable",
    " 1.2.3",
    "\n",
    " BOUNDARY b 0 0 1e6 1e6",
    " WALL w 0 0 40 30",
    " OBSTACLE 3 3 100",
    " PP StartPlace -5 -5",
    " \u{1b}[2J",
    " ORIGIN 1e300 1e300",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::DeleteLine),
        any::<usize>().prop_map(Edit::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::SetByte(a, b)),
        (any::<usize>(), 0..PIECES.len()).prop_map(|(a, p)| Edit::Insert(a, PIECES[p])),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let mut lines: Vec<Vec<u8>> = b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
        let n = lines.len().max(1);
        match e {
            Edit::DeleteLine(i) => {
                lines.remove(i % n);
            }
            Edit::DuplicateLine(i) => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Edit::SwapLines(i, j) => lines.swap(i % n, j % n),
            Edit::SetByte(i, v) => {
                if !b.is_empty() {
                    let k = i % b.len();
                    b[k] = *v;
                }
                continue;
            }
            Edit::Insert(i, s) => {
                let k = i % (b.len() + 1);
                b.splice(k..k, s.bytes());
                continue;
            }
        }
        b = lines.join(&b'\n');
    }
    String::from_utf8_lossy(&b).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    /// A mutant never panics; what it imports loads, and every refusal and
    /// warning is one line naming the file.
    #[test]
    fn mutated_overlays_never_panic(seed in 0usize..3, edits in proptest::collection::vec(edit(), 1..4)) {
        let seeds = [EVERY, include_str!("../../../scenarios/overlays/e1.ovl"), include_str!("../../../scenarios/overlays/rooms.ovl")];
        let text = apply(seeds[seed], &edits);
        let limits = forage_scenario::limits::Limits { obstacles: 2_000.0, ..forage_scenario::limits::Limits::DEFAULT };
        match forage_scenario::overlay::import_with(&text, "m.ovl", &opts(), &limits) {
            Ok(i) => {
                prop_assert!(forage_scenario::parse_str_with(&i.toml, "m.toml", &limits).is_ok());
                for w in &i.warnings {
                    prop_assert!(w.starts_with("m.ovl:") && !w.contains('\n') && !w.chars().any(forage_core::text::is_unsafe), "{:?}", w);
                }
            }
            Err(es) => {
                prop_assert!(!es.is_empty());
                for e in &es {
                    prop_assert!(e.starts_with("m.ovl:") && !e.contains('\n') && !e.chars().any(forage_core::text::is_unsafe), "{:?}", e);
                }
            }
        }
    }
}
