//! Snapshots: PNGs compared with committed reference images (with a
//! tolerance), SVGs checked for what they draw, GIFs decoded.
//!
//! To regenerate the references after a deliberate change to the drawing
//! rules: `FORAGE_BLESS=1 cargo test -p forage-view --test snapshot`
//! (records the replays again too); `FORAGE_BLESS=png` redraws only the
//! images from the committed replays.

use forage_view::snapshot::Frames;
use forage_view::{draw, replay};
use std::path::{Path, PathBuf};

fn frames(name: &str, until: f64) -> Frames {
    let (sc, _) = forage_scenario::load(name).unwrap();
    let mut sim = forage_core::Simulation::new(sc).unwrap();
    Frames::run(&mut sim, until)
}

/// The frames of a committed replay, so that the reference images test the
/// drawing and not the simulation (which may change). Blessing records them
/// again.
fn recorded(name: &str) -> Frames {
    let path = reference(&format!("{name}.frg"));
    if std::env::var("FORAGE_BLESS").as_deref() == Ok("1") {
        let (sc, _) = forage_scenario::load(name).unwrap();
        let mut sim = forage_core::Simulation::new(sc).unwrap();
        let mut rec = replay::Recorder::new(&sim, replay::RecordOptions { every: 5 });
        while sim.time() < 60.0 - 1e-9 {
            sim.step();
            rec.observe(&sim);
        }
        std::fs::write(&path, rec.finish(&sim)).unwrap();
    }
    Frames::from_replay(&replay::Replay::read(&path).unwrap())
}

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(name)
}

/// Compares `png` with the reference image: same size, mean channel
/// difference under 1.5 (of 255) and under 0.5% of pixels off by more than 40.
fn compare(png: &[u8], name: &str) {
    let path = reference(name);
    if matches!(std::env::var("FORAGE_BLESS").as_deref(), Ok("1" | "png")) {
        std::fs::write(&path, png).unwrap();
        return;
    }
    let got = tiny_skia::Pixmap::decode_png(png).unwrap();
    let want = tiny_skia::Pixmap::load_png(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; regenerate with FORAGE_BLESS=1", path.display()));
    assert_eq!(
        (got.width(), got.height()),
        (want.width(), want.height()),
        "{name}: size"
    );
    let (a, b) = (draw::rgba(&got), draw::rgba(&want));
    let mut sum = 0u64;
    let mut off = 0usize;
    for (p, q) in a.chunks(4).zip(b.chunks(4)) {
        let d: Vec<u32> = p
            .iter()
            .zip(q)
            .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs())
            .collect();
        sum += d.iter().map(|&x| x as u64).sum::<u64>();
        if d.iter().any(|&x| x > 40) {
            off += 1;
        }
    }
    let n = a.len() / 4;
    let mean = sum as f64 / a.len() as f64;
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/snapshots");
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(out.join(name), png);
    assert!(
        mean < 1.5 && (off as f64) < n as f64 * 0.005,
        "{name}: differs from the reference (mean {mean:.2}, {off} of {n} pixels off); see target/snapshots/{name}"
    );
}

#[test]
fn default_mission_at_60_s_matches_the_reference_png() {
    let f = recorded("e4-homogeneous");
    let i = f.index_at(60.0);
    assert!((f.time(i) - 60.0).abs() < 1e-9);
    compare(&draw::to_png(&f.scene(i), 480).unwrap(), "e4-homogeneous-t60.png");
}

#[test]
fn obstacles_and_shapes_match_the_reference_png() {
    // E3's mixed sizes (circles, squares, triangles) and a specialised team.
    let f = recorded("e3-heterogeneous");
    compare(
        &draw::to_png(&f.scene(f.index_at(40.0)), 480).unwrap(),
        "e3-heterogeneous-t40.png",
    );
    let f = recorded("example-obstacles");
    compare(
        &draw::to_png(&f.scene(f.index_at(30.0)), 480).unwrap(),
        "example-obstacles-t30.png",
    );
}

#[test]
fn a_running_scenario_draws_like_its_replay() {
    let live = frames("e3-heterogeneous", 40.0);
    let (sc, _) = forage_scenario::load("e3-heterogeneous").unwrap();
    let mut sim = forage_core::Simulation::new(sc).unwrap();
    let mut rec = replay::Recorder::new(&sim, replay::RecordOptions { every: 5 });
    while sim.time() < 40.0 - 1e-9 {
        sim.step();
        rec.observe(&sim);
    }
    let r = replay::Replay::from_bytes(rec.finish(&sim), "x").unwrap();
    let from_replay = Frames::from_replay(&r);
    let (a, b) = (live.index_at(40.0), from_replay.index_at(40.0));
    assert_eq!(live.frames[a].robots, from_replay.frames[b].robots);
    let png = |f: &Frames, i| draw::to_png(&f.scene(i), 320).unwrap();
    assert_eq!(png(&live, a), png(&from_replay, b));
}

#[test]
fn svg_draws_every_robot_puck_home_and_obstacle() {
    let f = frames("example-obstacles", 20.0);
    let i = f.index_at(20.0);
    let svg = draw::to_svg(&f.scene(i), 600, &f.title(i));
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.contains("<title>example-obstacles (seed 1) at t = 20.0 s: "));
    let fr = &f.frames[i];
    // Robots are the circles with the behaviour ring width (0.28 x 0.7 m).
    let circles = svg.matches("<circle").count();
    let circle_obstacles = fr
        .obstacles
        .iter()
        .filter(|o| matches!(o, forage_core::geom::Obstacle::Circle { .. }))
        .count();
    // Robots, three homes, circle obstacles and the home base.
    assert!(circles > fr.robots.len() + 3 + circle_obstacles);
    assert_eq!(fr.robots.len(), 6);
    assert_eq!(fr.obstacles.len(), 5);
}

#[test]
fn gif_animates_the_mission() {
    let f = frames("e1-homogeneous", 30.0);
    let last = f.index_at(30.0);
    let gif = draw::to_gif(&f.animation(last, 6), 240, 10).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    let mut d = gif::DecodeOptions::new();
    d.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = d.read_info(gif.as_slice()).unwrap();
    let mut n = 0;
    while dec.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 6);
}

/// Pixel (column, row) of arena point (x, y) in an image `width` wide, by
/// the snapshot's layout (an 8-pixel margin, y up).
fn pixel_of(f: &Frames, width: u32, x: f64, y: f64) -> (u32, u32) {
    let [x0, _, x1, y1] = f.header.arena;
    let k = (width as f64 - 16.0) / (x1 - x0);
    (
        ((x - x0) * k + 8.0).round() as u32,
        ((y1 - y) * k + 8.0).round() as u32,
    )
}

fn close_to(p: &[u8], c: draw::Rgba, tol: i32) -> bool {
    [c.0, c.1, c.2]
        .iter()
        .zip(p)
        .all(|(a, b)| (*a as i32 - *b as i32).abs() <= tol)
}

#[test]
fn ring_palette_is_apart_from_every_kind_colour() {
    // The default kind colours (and so every shipped scenario's) against
    // every state ring: far apart in RGB, so a body never reads as a state.
    let dist = |a: draw::Rgba, b: draw::Rgba| {
        let d = |x: u8, y: u8| (x as f64 - y as f64).powi(2);
        (d(a.0, b.0) + d(a.1, b.1) + d(a.2, b.2)).sqrt()
    };
    let mut kinds: Vec<draw::Rgba> = forage_scenario::validate::PALETTE
        .iter()
        .map(|(_, c)| draw::Rgba::hex(c))
        .collect();
    kinds.push(draw::Rgba::hex(draw::style::ROBOT_ANY));
    for (state, colour, _) in draw::style::BEHAVIOURS {
        for k in &kinds {
            let d = dist(draw::Rgba::hex(colour), *k);
            assert!(
                d > 70.0,
                "{state}'s ring {colour} is {d:.0} from the kind colour {k:?}"
            );
        }
    }
    // Each state is told apart by colour or by dash.
    for (i, a) in draw::style::BEHAVIOURS.iter().enumerate() {
        for b in &draw::style::BEHAVIOURS[i + 1..] {
            assert!((a.1, a.2) != (b.1, b.2), "{} and {} look the same", a.0, b.0);
        }
    }
}

#[test]
fn png_bodies_show_the_speciality_and_rings_the_state() {
    // A specialised team: each body in its kind's colour, each ring in its
    // state's colour (all around if solid, in part if dashed).
    let f = frames("e4-heterogeneous", 60.0);
    let i = f.index_at(60.0);
    let width = 1600;
    let pm = tiny_skia::Pixmap::decode_png(&draw::to_png(&f.scene(i), width).unwrap()).unwrap();
    let px = |x: f64, y: f64| {
        let (c, r) = pixel_of(&f, width, x, y);
        let at = ((r * pm.width() + c) * 4) as usize;
        draw::rgba(&pm)[at..at + 4].to_vec()
    };
    let h = &f.header;
    let rad = h.robot_radius;
    let mut specialities = std::collections::BTreeSet::new();
    for r in &f.frames[i].robots {
        let (x, y) = (r.x as f64 * replay::QUANTUM, r.y as f64 * replay::QUANTUM);
        let a = r.heading as f64 / replay::HEADING_STEPS * std::f64::consts::TAU;
        let kind = &h.kinds[r.speciality.expect("a specialist") as usize];
        specialities.insert(kind.name.clone());
        // Behind the centre: clear of the heading tick and the gripper.
        let back = px(x - a.cos() * rad * 0.45, y - a.sin() * rad * 0.45);
        assert!(
            close_to(&back, draw::Rgba::hex(&kind.colour), 20),
            "robot body {back:?}, want {}",
            kind.colour
        );
        let beh = &h.behaviours[r.state as usize];
        let (ring, dashed) = draw::behaviour_ring(beh);
        let hits = (0..36)
            .filter(|j| {
                let t = *j as f64 / 36.0 * std::f64::consts::TAU;
                close_to(&px(x + t.cos() * rad * 0.86, y + t.sin() * rad * 0.86), ring, 40)
            })
            .count();
        if dashed {
            assert!(
                (4..=30).contains(&hits),
                "{beh}: dashed ring, {hits} of 36 samples"
            );
        } else {
            assert!(hits >= 30, "{beh}: solid ring, {hits} of 36 samples");
        }
    }
    assert_eq!(specialities.len(), 3, "all three kinds on show");
}

#[test]
fn svg_has_a_legend_of_bodies_and_rings() {
    let f = frames("e4-heterogeneous", 30.0);
    let i = f.index_at(30.0);
    let svg = draw::to_svg(&f.scene(i), 800, &f.title(i));
    assert!(svg.contains(">body = speciality:</text>") && svg.contains(">ring = state:</text>"));
    for k in &f.header.kinds {
        assert!(svg.contains(&format!("fill=\"{}\"", k.colour)), "{}", k.colour);
        assert!(svg.contains(&format!(">{}</text>", k.name)), "{}", k.name);
    }
    assert_eq!(svg.matches("class=\"legend-body\"").count(), f.header.kinds.len());
    // One entry per state of the machine (each once), so every robot's
    // ring can be looked up.
    let mut states: Vec<&str> = Vec::new();
    for s in &f.header.states {
        if !states.contains(&s.as_str()) {
            states.push(s);
        }
    }
    assert!(states.len() >= 5, "{states:?}");
    assert_eq!(svg.matches("class=\"legend-ring\"").count(), states.len());
    for s in states {
        assert!(svg.contains(&format!(">{s}</text>")), "{s}");
    }
    // Every robot has its state ring.
    assert_eq!(
        svg.matches("<circle class=\"ring\"").count(),
        f.frames[i].robots.len()
    );
    // The legend sits below the arena: the image is taller than the arena.
    let height: u32 = svg
        .split("height=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let (_, arena_bottom) = pixel_of(&f, 800, f.header.arena[0], f.header.arena[1]);
    assert!(height > arena_bottom + 30, "{height} vs {arena_bottom}");
}

#[test]
fn png_and_gif_carry_the_legend_under_the_arena() {
    let f = frames("e4-heterogeneous", 30.0);
    let i = f.index_at(30.0);
    let width = 700;
    let pm = tiny_skia::Pixmap::decode_png(&draw::to_png(&f.scene(i), width).unwrap()).unwrap();
    let (_, arena_bottom) = pixel_of(&f, width, f.header.arena[0], f.header.arena[1]);
    assert!(pm.height() > arena_bottom + 30, "a strip under the arena");
    let px = draw::rgba(&pm);
    let strip: Vec<&[u8]> = px
        .chunks(4)
        .enumerate()
        .filter(|(n, _)| *n as u32 / pm.width() > arena_bottom + 8)
        .map(|(_, p)| p)
        .collect();
    // A disc of each kind's colour, and the text.
    for k in &f.header.kinds {
        let n = strip
            .iter()
            .filter(|p| close_to(p, draw::Rgba::hex(&k.colour), 12))
            .count();
        assert!(n >= 40, "{}: {n} pixels of its swatch", k.name);
    }
    let text = strip
        .iter()
        .filter(|p| close_to(p, draw::Rgba::hex("#d8dde3"), 8))
        .count();
    assert!(text > 500, "legend text: {text} pixels");
    // A GIF's frames share one legend, so one size.
    let gif = draw::to_gif(&f.animation(i, 4), 300, 10).unwrap();
    let mut d = gif::DecodeOptions::new();
    d.set_color_output(gif::ColorOutput::RGBA);
    let dec = d.read_info(gif.as_slice()).unwrap();
    let (_, gif_bottom) = pixel_of(&f, 300, f.header.arena[0], f.header.arena[1]);
    assert!(
        dec.height() as u32 > gif_bottom + 30,
        "the GIF has the legend too"
    );
}

/// A 6 m x 100 km arena (within the default limits) draws as an image at
/// most four times taller than wide, with a few grid lines, not a 26
/// million pixel column of 20,000 lines.
#[test]
fn a_tall_arena_draws_a_bounded_image() {
    let text = r#"
[arena]
width = 6.0
height = 100000.0
start = [3.0, 10.0]
[[kinds]]
name = "red"
[[homes]]
position = [3.0, 3.0]
[[pucks]]
kind = "red"
positions = [[3.0, 50000.0]]
[robots]
count = 1
"#;
    let sc = forage_scenario::parse_str(text, "tall.toml").unwrap();
    let mut sim = forage_core::Simulation::new(sc).unwrap();
    let f = Frames::run(&mut sim, 0.0);
    let scene = f.scene(0);
    let png = draw::to_png(&scene, 200).unwrap();
    let img = image_size(&png);
    // At most 4 x 200 px of arena, plus the legend strip under it.
    assert!(img.1 <= 1200 && img.0 == 200, "{img:?}");
    let svg = draw::to_svg(&scene, 200, "tall");
    assert!(
        svg.matches("<polyline").count() + svg.matches("<line").count() < 400,
        "{} bytes of SVG",
        svg.len()
    );
}

/// (width, height) from a PNG's IHDR chunk.
fn image_size(png: &[u8]) -> (u32, u32) {
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&png[16..20]), be(&png[20..24]))
}
