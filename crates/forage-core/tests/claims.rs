//! How the task pool is shared: with no claims robots chase the same puck and
//! lose it to each other (conflicts); a global task board never lets two
//! robots pursue one puck.

mod common;

use common::{crowded, run_checked};
use forage_core::id::PuckId;
use forage_core::metrics::EndReason;
use forage_core::scenario::Claims;
use forage_core::world::PuckState;
use forage_core::Simulation;

const SEEDS: std::ops::Range<u64> = 1..6;

fn conflicts(claims: Claims, seed: u64) -> (usize, forage_core::Report) {
    let mut sim = Simulation::new(crowded(8, claims, seed)).unwrap();
    run_checked(&mut sim, usize::MAX);
    let rep = sim.report();
    assert_eq!(
        rep.mission.conflicts,
        rep.robots.iter().map(|r| r.conflicts).sum::<usize>(),
        "mission conflicts are the sum of the robots'"
    );
    (rep.mission.conflicts, rep)
}

#[test]
fn no_claims_in_a_crowd_records_conflicts() {
    let mut total = 0;
    for seed in SEEDS {
        let (c, rep) = conflicts(Claims::None, seed);
        // The losers re-plan: the mission still finishes.
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.mission.delivered, 4);
        total += c;
    }
    assert!(
        total > 0,
        "8 robots chasing 4 clustered pucks without claims never conflicted"
    );
}

#[test]
fn a_global_board_records_no_conflicts() {
    for seed in SEEDS {
        let (c, rep) = conflicts(Claims::Global, seed);
        assert_eq!(
            c,
            0,
            "seed {seed}: {:?}",
            rep.robots.iter().map(|r| r.conflicts).collect::<Vec<_>>()
        );
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
    }
}

/// With a global board, at every step no two robots target the same puck and
/// every robot's target is claimed by that robot; without claims, several
/// robots do target the same puck at some point in the crowd.
#[test]
fn who_targets_what() {
    let mut shared = false;
    for seed in SEEDS {
        for claims in [Claims::Global, Claims::None] {
            let mut sim = Simulation::new(crowded(8, claims, seed)).unwrap();
            while sim.ended().is_none() {
                sim.step();
                let w = sim.world();
                let targets: Vec<PuckId> = w.robots.iter().filter_map(|r| r.target).collect();
                let mut uniq = targets.clone();
                uniq.sort_unstable();
                uniq.dedup();
                if claims == Claims::Global {
                    assert_eq!(
                        uniq.len(),
                        targets.len(),
                        "t = {}: shared targets {targets:?}",
                        sim.time()
                    );
                    for r in &w.robots {
                        if let Some(t) = r.target {
                            assert_eq!(w.pucks[t].state, PuckState::Claimed(r.id), "t = {}", sim.time());
                        }
                    }
                } else {
                    shared |= uniq.len() < targets.len();
                    assert!(w.pucks.iter().all(|p| !matches!(p.state, PuckState::Claimed(_))));
                }
            }
        }
    }
    assert!(shared, "without claims no two robots ever chased the same puck");
}

fn curve(claims: Claims, seed: u64) -> (usize, String) {
    let (c, rep) = conflicts(claims, seed);
    (c, serde_json::to_string(&rep.deliveries).unwrap())
}

/// A claim is heard only by robots within range of the claimer: a range
/// covering the whole arena must play out exactly like the global board.
#[test]
fn range_claims_covering_the_arena_play_out_like_a_global_board() {
    for seed in SEEDS {
        assert_eq!(
            curve(Claims::Range(100.0), seed),
            curve(Claims::Global, seed),
            "seed {seed}"
        );
    }
}

/// Solid robots are never closer than a body diameter (1.4 m), so a 0.5 m
/// claim range is heard by nobody and must play out exactly like no claims:
/// in particular `NoTaskLeft`, `TaskAvailable` and the `WhenExhausted`
/// switch must count a puck claimed by a robot out of earshot as still open
/// (they once counted only `PuckState::Free`, and robots parked early).
#[test]
fn range_claims_nobody_can_hear_play_out_like_no_claims() {
    for seed in SEEDS {
        assert_eq!(
            curve(Claims::Range(0.5), seed),
            curve(Claims::None, seed),
            "seed {seed}"
        );
    }
}
