//! Continuous missions and MissionLab overlays from the command line.

use forage_core::id::KindId;
use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn a_continuous_mission_reports_throughput_in_the_summary_and_the_json() {
    let o = forage(&["run", "argos-foraging", "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &j["mission"];
    assert_eq!(m["mission"], "continuous");
    assert_eq!(m["end_reason"], "max_time");
    let delivered = m["delivered"].as_u64().unwrap();
    assert!(delivered > 0);
    assert_eq!(m["respawned"].as_u64(), Some(delivered));
    let per_min = m["throughput_per_min"].as_f64().unwrap();
    let end = m["end_time_s"].as_f64().unwrap();
    assert!((per_min - delivered as f64 * 60.0 / end).abs() < 1e-9);
    assert_eq!(m["throughput_by_kind"][0]["kind"], "food");
    assert_eq!(m["throughput_by_kind"][0]["delivered"].as_u64(), Some(delivered));

    let o = forage(&["run", "argos-foraging", "--summary"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("(seed 1, continuous): 20 robots, 15 pucks in play, 1 home\n"),
        "{out}"
    );
    let line = out
        .lines()
        .find(|l| l.starts_with("Throughput:"))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(
        line.contains(&format!("{per_min:.2} deliveries/min (food {per_min:.2})")),
        "{line}"
    );
    assert!(
        out.contains(&format!(
            "Delivered:            {delivered} ({delivered} respawned, 15 in play at the end"
        )),
        "{out}"
    );
    assert!(!out.contains("Completion time"), "{out}");
}

fn ovl(name: &str, body: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("forage-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn a_missionlab_overlay_imports_as_a_scenario_that_runs() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/overlays/e1.ovl");
    let out = std::env::temp_dir().join(format!("forage-import-{}-e1.toml", std::process::id()));
    let o = forage(&["import", shipped, "--robots", "2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // The note names the file written (and -q silences it).
    let err = text(&o.stderr);
    assert!(
        err.starts_with(&format!("wrote {} (", out.display()))
            && err.ends_with("; 0 warnings covering 0 constructs)\n"),
        "{err}"
    );
    let (sc, _) = forage_scenario::load(out.to_str().unwrap()).unwrap();
    assert_eq!((sc.arena.width, sc.arena.height), (31.0, 30.0));
    assert_eq!((sc.arena.start.x, sc.arena.start.y), (2.5, 3.0));
    assert_eq!(sc.robots.count, 2);
    let kinds: Vec<&str> = sc.kinds.iter().map(|k| k.name.as_str()).collect();
    assert_eq!(kinds, ["red", "green"]);
    // The container: a home of diameter 3 at (15.5, 2.5); it also takes
    // green, which has no container of its own.
    assert_eq!(sc.homes.len(), 1);
    assert_eq!(sc.homes[0].position(), forage_core::geom::Vec2::new(15.5, 2.5));
    assert_eq!(sc.homes[0].region.extent(), 1.5);
    assert_eq!(sc.homes[0].accepts, Some(vec![KindId(0), KindId(1)]));
    assert_eq!(sc.pucks.iter().map(|g| g.count()).sum::<usize>(), 5);
    assert!(sc.pucks.iter().all(|g| g.radius == 0.3));
    assert_eq!(sc.obstacles.len(), 2);
    let rep = forage_core::Simulation::new(sc).unwrap().run();
    assert_eq!(
        rep.mission.end_reason,
        forage_core::metrics::EndReason::AllDelivered
    );
    // `forage validate` takes what was written.
    let v = forage(&["validate", out.to_str().unwrap()]);
    assert!(v.status.success(), "{}", text(&v.stderr));
    let q = forage(&["-q", "import", shipped, "--out", out.to_str().unwrap()]);
    assert!(q.status.success() && q.stderr.is_empty(), "{}", text(&q.stderr));
    let _ = std::fs::remove_file(&out);
}

#[test]
fn an_overlay_with_rooms_imports_with_warnings_and_its_robots_finish() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/overlays/rooms.ovl");
    let o = forage(&["import", shipped]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // Printed when there is no --out; warnings on stderr, even with -q.
    let toml = text(&o.stdout);
    let err = text(&o.stderr);
    for want in [
        format!(
            "warning: {shipped}:26:1: `ROOM` (a labelled region for MissionLab's room and hallway perception"
        ),
        format!("warning: {shipped}:30:14: slanted `WALL`: imported as a staircase"),
    ] {
        assert!(err.contains(&want), "missing `{want}` in:\n{err}");
    }
    assert_eq!(err.lines().count(), 2, "{err}");
    let q = forage(&["-q", "import", shipped]);
    assert_eq!(text(&q.stderr), err);
    let sc = forage_scenario::parse_str(&toml, "rooms.toml").unwrap();
    assert_eq!(sc.homes.len(), 2);
    assert_eq!(sc.pucks.iter().map(|g| g.count()).sum::<usize>(), 6);
    // The robots get through the doors and deliver everything.
    let rep = forage_core::Simulation::new(sc).unwrap().run();
    assert_eq!(
        rep.mission.end_reason,
        forage_core::metrics::EndReason::AllDelivered
    );
}

#[test]
fn a_malformed_overlay_is_refused_with_its_line_and_column_and_nothing_written() {
    let p = ovl(
        "bad.ovl",
        "MISSION-AREA 20 20\n// a comment\nCONTROL MEASURES:\nOBJECT 5 5 3 Container red\nOBSTACLE 3 x 0.6\nGap Door 1 1 2 2\n",
    );
    let out = p.with_extension("toml");
    let o = forage(&["import", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    let f = p.display().to_string();
    for want in [
        format!("error: {f}:2:4: the word `a` where a statement should begin"),
        format!("{f}:5:12: `OBSTACLE` needs a y coordinate in metres (coordinates come in pairs) (a number), got the word `x`"),
        format!("{f}:6:5: `GAP` needs a name"),
    ] {
        assert!(e.contains(&want), "missing `{want}` in:\n{e}");
    }
    assert!(!out.exists());
    let o = forage(&["import", p.to_str().unwrap(), "--robot-radius", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--robot-radius must be a number of metres greater than 0, got 0"));
}
