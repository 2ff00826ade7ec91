//! Every shipped scenario validates and builds. Every mission-sized one runs
//! to completion and delivers every puck within its `max_time`; the scale
//! scenarios (too big to finish in a test) keep the dissertation's density.

use forage_core::metrics::EndReason;
use forage_core::Simulation;

/// Scale scenarios of at least this many robots are only built and stepped.
const RUN_TO_COMPLETION_MAX_ROBOTS: usize = 200;

#[test]
fn every_shipped_scenario_delivers_every_puck() {
    let mut failures = Vec::new();
    for b in forage_scenario::builtins() {
        let sc = match forage_scenario::parse_str(b.text, b.name) {
            Ok(sc) => sc,
            Err(e) => {
                failures.push(format!("{}: does not validate: {e}", b.name));
                continue;
            }
        };
        if sc.robots.count > RUN_TO_COMPLETION_MAX_ROBOTS {
            continue;
        }
        let max_time = sc.max_time;
        let mut sim = match Simulation::new(sc) {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{}: does not build: {e}", b.name));
                continue;
            }
        };
        let r = sim.run();
        let m = &r.mission;
        if m.end_reason != EndReason::AllDelivered || m.delivered != m.pucks || m.end_time_s > max_time {
            failures.push(format!(
                "{}: {:?} with {}/{} delivered at {:.1} s (max_time {max_time})",
                b.name, m.end_reason, m.delivered, m.pucks, m.end_time_s
            ));
        }
        assert_eq!(m.wrong_home_deliveries, 0, "{}", b.name);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Robots, pucks and homes per square metre of the dissertation's E4 world.
fn density(robots: usize, pucks: usize, homes: usize, area: f64) -> [f64; 3] {
    [robots as f64 / area, pucks as f64 / area, homes as f64 / area]
}

#[test]
fn scale_scenarios_keep_the_dissertations_density() {
    let e4 = density(6, 54, 3, 31.0 * 30.0);
    for (name, robots, robot_factor) in [
        ("scale-100", 100, 1.0),
        ("scale-1000", 1000, 1.0),
        ("scale-10000", 10_000, 1.0),
        ("scale-dense-10000", 10_000, 4.0),
    ] {
        let b = forage_scenario::builtin(name).unwrap();
        let sc = forage_scenario::parse_str(b.text, name).unwrap();
        let mut sim = Simulation::new(sc).unwrap();
        let w = sim.world();
        assert_eq!(w.robots.len(), robots, "{name}");
        let d = density(
            w.robots.len(),
            w.pucks.len(),
            w.homes.len(),
            w.arena.width() * w.arena.height(),
        );
        // Robots are dealt round-robin, so a tiling that does not divide the
        // team evenly is within a few percent of the target.
        assert!(
            (d[0] / (e4[0] * robot_factor) - 1.0).abs() < 0.05,
            "{name}: robot density {}",
            d[0]
        );
        assert!((d[1] / e4[1] - 1.0).abs() < 1e-9, "{name}: puck density");
        assert!((d[2] / e4[2] - 1.0).abs() < 1e-9, "{name}: home density");
        // Every robot starts at its own tile's base and the world is consistent.
        for r in &w.robots {
            assert!(
                r.pos.dist(r.base) < 8.0,
                "{name}: robot {} far from its base",
                r.id
            );
        }
        for _ in 0..20 {
            sim.step();
        }
        assert!(sim.world().consistency_errors().is_empty());
    }
    // The 10^5 scenario parses to the declared size (building it is a bench's job).
    let b = forage_scenario::builtin("scale-100000").unwrap();
    let sc = forage_scenario::parse_str(b.text, "scale-100000").unwrap();
    assert_eq!(sc.robots.count, 100_000);
    assert_eq!(sc.tiles.count() * 54, 898_614);
}
