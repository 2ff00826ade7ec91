//! Reproducibility: the same scenario and seed give a byte-identical report;
//! a different seed gives a different mission.

mod common;

use forage_core::geom::Vec2;
use forage_core::id::RobotId;
use forage_core::scenario::{Change, Claims, Event, TeamKind};
use forage_core::{Report, Scenario, Simulation};

fn json(sc: &Scenario) -> String {
    let rep: Report = Simulation::new(sc.clone()).unwrap().run();
    serde_json::to_string(&rep).unwrap()
}

/// A small mission with every source of randomness in play: random pucks,
/// random robot placement and headings, wander noise, and events (random
/// pucks added later, robots added, a robot failing).
fn busy(seed: u64, team: TeamKind, claims: Claims) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, 4, &[4, 3], true, team, seed);
    sc.allocation.claims = claims;
    sc.max_time = 1500.0;
    sc.events = vec![
        Event {
            at: 20.0,
            change: Change::AddPucks(forage_core::scenario::PuckGroup {
                placement: forage_core::scenario::Placement::Random {
                    count: 2,
                    region: forage_core::geom::Region::Rect {
                        rect: forage_core::geom::Rect {
                            min: Vec2::new(5.0, 5.0),
                            max: Vec2::new(13.0, 11.0),
                        },
                    },
                },
                ..common::pucks_at(1, &[])
            }),
        },
        Event {
            at: 30.0,
            change: Change::AddRobots {
                count: 1,
                near: Vec2::new(9.0, 8.0),
            },
        },
        Event {
            at: 45.0,
            change: Change::FailRobot { robot: RobotId(1) },
        },
    ];
    sc
}

#[test]
fn same_seed_gives_byte_identical_reports() {
    for (seed, team, claims) in [
        (1, TeamKind::Homogeneous, Claims::Global),
        (2, TeamKind::Heterogeneous, Claims::Range(4.0)),
        (3, TeamKind::Homogeneous, Claims::None),
    ] {
        let sc = busy(seed, team, claims);
        let a = json(&sc);
        let b = json(&sc);
        assert_eq!(a, b, "seed {seed}: two runs of the same scenario differ");
        // Not a trivial mission: it did something worth reproducing.
        let rep: serde_json::Value = serde_json::from_str(&a).unwrap();
        assert!(
            rep["mission"]["delivered"].as_u64().unwrap() > 0,
            "seed {seed}: {a}"
        );
        assert_eq!(rep["mission"]["pucks"], 9);
        assert_eq!(rep["mission"]["robots"], 5);
        assert_eq!(rep["mission"]["failed_robots"], 1);
    }
}

#[test]
fn stepping_and_running_agree() {
    let sc = busy(7, TeamKind::Homogeneous, Claims::Global);
    let mut a = Simulation::new(sc.clone()).unwrap();
    while a.ended().is_none() {
        a.step();
    }
    // Extra steps after the end change nothing.
    let steps = a.steps();
    a.step();
    assert_eq!(a.steps(), steps);
    let a = serde_json::to_string(&a.report()).unwrap();
    assert_eq!(a, json(&sc));
}

#[test]
fn different_seeds_give_different_reports() {
    let base = busy(11, TeamKind::Homogeneous, Claims::Global);
    let reports: Vec<String> = (11..15)
        .map(|seed| {
            let mut sc = base.clone();
            sc.seed = seed;
            json(&sc)
        })
        .collect();
    for i in 0..reports.len() {
        for j in i + 1..reports.len() {
            assert_ne!(
                reports[i],
                reports[j],
                "seeds {} and {} gave the same report",
                11 + i,
                11 + j
            );
        }
    }
    // And not only in the echoed seed: the missions themselves differ.
    let curves: Vec<serde_json::Value> = reports
        .iter()
        .map(|r| serde_json::from_str::<serde_json::Value>(r).unwrap()["deliveries"].clone())
        .collect();
    assert!(
        curves.windows(2).any(|w| w[0] != w[1]),
        "every seed gave the same delivery curve"
    );
}

#[test]
fn seed_changes_the_world_it_builds() {
    let a = Simulation::new(common::mission(3, &[5, 5], true, TeamKind::Homogeneous, 1)).unwrap();
    let b = Simulation::new(common::mission(3, &[5, 5], true, TeamKind::Homogeneous, 2)).unwrap();
    let a2 = Simulation::new(common::mission(3, &[5, 5], true, TeamKind::Homogeneous, 1)).unwrap();
    let pos = |s: &Simulation| -> Vec<Vec2> { s.world().pucks.iter().map(|p| p.pos).collect() };
    assert_ne!(pos(&a), pos(&b));
    assert_eq!(pos(&a), pos(&a2));
    let heads = |s: &Simulation| -> Vec<f64> { s.world().robots.iter().map(|r| r.heading()).collect() };
    assert_ne!(heads(&a), heads(&b));
    assert_eq!(heads(&a), heads(&a2));
}
