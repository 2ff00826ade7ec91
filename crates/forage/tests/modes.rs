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
}

#[test]
fn an_unknown_overlay_line_is_an_error_with_its_file_and_line() {
    let p = ovl(
        "bad.ovl",
        "MISSION-AREA 20 20\n// a comment\nObject 5 5 3 Container red\nRobot 1 1\nObject 3 x 0.6 Movable red\nWALL 1 1 4 4\nPP Goal 1 1\n",
    );
    let o = forage(&["import", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    let f = p.display().to_string();
    for want in [
        format!("{f}:4: unknown line `Robot`; an overlay line starts with MISSION-AREA, PP, Object, Obstacle or WALL"),
        format!("{f}:5: `x` is not a number"),
        format!("{f}:6: only horizontal or vertical walls can be imported"),
        format!("{f}:7: only the `PP StartPlace X Y` passage point is imported"),
    ] {
        assert!(e.contains(&want), "missing `{want}` in:\n{e}");
    }
}
