//! Snapshots: PNGs compared with committed reference images (with a
//! tolerance), SVGs checked for what they draw, GIFs decoded.
//!
//! To regenerate the references after a deliberate change to the drawing
//! rules: `FORAGE_BLESS=1 cargo test -p forage-view --test snapshot`.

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
    if std::env::var("FORAGE_BLESS").as_deref() == Ok("1") {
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
