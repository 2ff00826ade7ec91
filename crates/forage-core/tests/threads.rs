//! The per-robot pass runs on several threads for large teams; results must
//! be bit-identical whatever the thread count.

mod common;

use forage_core::scenario::{Claims, TeamKind, Tiles};
use forage_core::sim::PARALLEL_MIN_ROBOTS;
use forage_core::{Scenario, Simulation};
use std::hash::{DefaultHasher, Hash, Hasher};

/// A tiled E4-like world with a team big enough to go parallel.
fn large(team: TeamKind, claims: Claims, seed: u64) -> Scenario {
    let mut sc = common::mission(6, &[24, 16, 14], true, team, seed);
    sc.tiles = Tiles { x: 16, y: 12 };
    sc.robots.count = PARALLEL_MIN_ROBOTS + 128;
    sc.allocation.claims = claims;
    sc
}

/// Every bit of the state that matters, hashed.
fn state_hash(sim: &Simulation) -> u64 {
    let w = sim.world();
    let mut h = DefaultHasher::new();
    for r in &w.robots {
        (
            r.pos.x.to_bits(),
            r.pos.y.to_bits(),
            r.facing.x.to_bits(),
            r.facing.y.to_bits(),
            r.state,
            r.target,
            r.carrying,
        )
            .hash(&mut h);
    }
    for p in &w.pucks {
        (p.pos.x.to_bits(), p.pos.y.to_bits(), format!("{:?}", p.state)).hash(&mut h);
    }
    h.finish()
}

fn run(sc: &Scenario, threads: usize, steps: usize) -> (String, u64) {
    let mut sim = Simulation::new(sc.clone()).unwrap();
    sim.set_threads(threads).unwrap();
    for _ in 0..steps {
        sim.step();
    }
    (serde_json::to_string(&sim.report()).unwrap(), state_hash(&sim))
}

#[test]
fn one_and_two_threads_give_identical_missions() {
    for (team, claims, seed) in [
        (TeamKind::Homogeneous, Claims::Global, 1),
        (TeamKind::Heterogeneous, Claims::None, 2),
        (TeamKind::Homogeneous, Claims::Range(5.0), 3),
    ] {
        let sc = large(team, claims, seed);
        let one = run(&sc, 1, 150);
        let two = run(&sc, 2, 150);
        assert!(one.0.contains("\"delivered\""));
        assert_eq!(one.1, two.1, "{team:?} {claims:?}: final states differ");
        assert_eq!(one.0, two.0, "{team:?} {claims:?}: reports differ");
        // And something happened: pucks were taken in those 15 s.
        let r: serde_json::Value = serde_json::from_str(&one.0).unwrap();
        assert!(r["robots"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r["claims"].as_u64().unwrap() > 0));
    }
}

/// Robots more than contact reach apart move in parallel, the rest one at a
/// time in id order. That must give exactly what moving every robot one at
/// a time in id order gives, in crowds (where most moves are contested)
/// and in large teams (where most are not), on one thread and on two.
#[test]
fn parallel_contact_pass_equals_moving_everyone_in_id_order() {
    let mut dense = large(TeamKind::Homogeneous, Claims::Global, 4);
    dense.tiles = Tiles { x: 6, y: 4 };
    for (name, sc, steps) in [
        ("crowded room", common::crowded(12, Claims::Global, 5), 600),
        ("large team", large(TeamKind::Homogeneous, Claims::Global, 6), 150),
        ("dense large team", dense, 150),
    ] {
        let reference = {
            let mut sim = Simulation::new(sc.clone()).unwrap();
            sim.set_reference_contacts(true);
            for _ in 0..steps {
                sim.step();
            }
            (serde_json::to_string(&sim.report()).unwrap(), state_hash(&sim))
        };
        for threads in [1, 2] {
            let got = run(&sc, threads, steps);
            assert_eq!(
                got.1, reference.1,
                "{name}, {threads} thread(s): final states differ"
            );
            assert_eq!(got.0, reference.0, "{name}, {threads} thread(s): reports differ");
        }
        // The crowd really touches: robots were blocked by each other.
        if name == "crowded room" {
            let r: serde_json::Value = serde_json::from_str(&reference.0).unwrap();
            assert!(r["mission"]["interference_s"].as_f64().unwrap() > 0.0);
        }
    }
}

/// Every allocation strategy keeps the per-robot pass thread-count
/// independent: strategies with memory, observations of teammates and
/// joint decisions included, under global and range-limited claims.
#[test]
fn every_strategy_gives_identical_missions_on_one_and_two_threads() {
    use forage_core::scenario::{AuctionKind, Strategy};
    for (i, s) in Strategy::ALL.into_iter().enumerate() {
        let claims = if i % 2 == 0 {
            Claims::Global
        } else {
            Claims::Range(8.0)
        };
        let mut sc = large(TeamKind::Homogeneous, claims, 10 + i as u64);
        sc.allocation.strategy = s;
        sc.allocation.threshold.adaptive = true;
        if s == Strategy::Auction {
            sc.allocation.auction.kind = AuctionKind::Bertsekas;
        }
        let one = run(&sc, 1, 100);
        let two = run(&sc, 2, 100);
        assert_eq!(one.1, two.1, "{}: final states differ", s.name());
        assert_eq!(one.0, two.0, "{}: reports differ", s.name());
        let r: serde_json::Value = serde_json::from_str(&one.0).unwrap();
        assert!(
            r["robots"]
                .as_array()
                .unwrap()
                .iter()
                .any(|r| r["claims"].as_u64().unwrap() > 0),
            "{}: nobody took a puck",
            s.name()
        );
    }
}

/// One team of workers serves every step of an `advance` call (the grid
/// rebuild and the per-robot pass as team jobs, parked between phases);
/// three threads split the robots unevenly. Stepping one at a time on one
/// thread gives the same mission.
#[test]
fn one_worker_team_for_many_steps_equals_stepping_on_one_thread() {
    let sc = large(TeamKind::Heterogeneous, Claims::Global, 21);
    let one = run(&sc, 1, 160);
    for threads in [2, 3] {
        let mut sim = Simulation::new(sc.clone()).unwrap();
        sim.set_threads(threads).unwrap();
        assert_eq!(sim.advance(100), 100);
        assert_eq!(sim.advance(60), 60);
        let got = (serde_json::to_string(&sim.report()).unwrap(), state_hash(&sim));
        assert_eq!(got.1, one.1, "{threads} threads: final states differ");
        assert_eq!(got.0, one.0, "{threads} threads: reports differ");
    }
}

#[test]
fn a_thread_count_out_of_range_is_refused() {
    let mut sim = Simulation::new(large(TeamKind::Homogeneous, Claims::Global, 1)).unwrap();
    assert_eq!(
        sim.set_threads(0).unwrap_err(),
        "threads must be 1 to 1024, not 0"
    );
    assert!(sim.set_threads(5000).is_err());
    assert!(sim.set_threads(2).is_ok());
}
