//! Every shipped scenario validates and builds. Every mission-sized one runs
//! to completion and delivers every puck within its `max_time`; the scale
//! scenarios (too big to finish in a test) keep the dissertation's density.

use forage_core::geom::{Rect, Region, Vec2};
use forage_core::metrics::EndReason;
use forage_core::scenario::{Claims, MissionMode, Placement};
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
        if m.mission == MissionMode::Continuous {
            // Runs to max_time, delivering all along; every delivery respawns.
            if m.end_reason != EndReason::MaxTime || m.delivered == 0 || m.respawned != m.delivered {
                failures.push(format!(
                    "{}: continuous, {:?} with {} delivered, {} respawned",
                    b.name, m.end_reason, m.delivered, m.respawned
                ));
            }
            continue;
        }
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

/// The ARGoS foraging workload (argos3-examples' foraging.argos and its loop
/// functions) as shipped: its world, and that it forages continuously.
#[test]
fn argos_foraging_is_argos_s_workload_and_forages() {
    let (sc, _) = forage_scenario::load("argos-foraging").unwrap();
    assert_eq!((sc.arena.width, sc.arena.height, sc.dt), (4.0, 4.0, 0.1));
    assert_eq!(sc.mission, MissionMode::Continuous);
    assert_eq!((sc.robots.count, sc.robots.body.radius), (20, 0.085));
    assert_eq!(sc.allocation.claims, Claims::None);
    // The nest: ARGoS's x < -1 m of a 4 m arena centred on the origin.
    assert_eq!(sc.homes.len(), 1);
    assert_eq!(
        sc.homes[0].region,
        Region::Rect {
            rect: Rect {
                min: Vec2::new(0.0, 0.0),
                max: Vec2::new(1.0, 4.0)
            }
        }
    );
    // 15 items of radius 0.1 in ARGoS's foraging area, shifted by +2 m.
    assert_eq!(sc.pucks.len(), 1);
    assert_eq!(sc.pucks[0].radius, 0.1);
    match &sc.pucks[0].placement {
        Placement::Random { count, region } => {
            assert_eq!(*count, 15);
            assert_eq!(
                *region,
                Region::Rect {
                    rect: Rect {
                        min: Vec2::new(1.1, 0.3),
                        max: Vec2::new(3.7, 3.7)
                    }
                }
            );
        }
        p => panic!("{p:?}"),
    }
    let mut sim = Simulation::new(sc).unwrap();
    let r = sim.run();
    let m = &r.mission;
    assert_eq!(m.end_reason, EndReason::MaxTime);
    assert_eq!(m.undelivered, 15, "15 items stay in play");
    assert!(m.throughput_per_min > 3.0, "{} items/min", m.throughput_per_min);
    assert!(r.deliveries.iter().all(|d| d.home == "nest"));
    // Every item was put down in the nest strip (the gripper reaches a
    // robot radius plus an item radius ahead of the robot's centre).
    for p in sim
        .world()
        .pucks
        .iter()
        .filter(|p| matches!(p.state, forage_core::world::PuckState::Delivered(_)))
    {
        assert!(
            p.pos.x < 1.0 + 0.085 + 0.1 + 1e-9,
            "item {} put down at {:?}",
            p.id,
            p.pos
        );
    }
}
