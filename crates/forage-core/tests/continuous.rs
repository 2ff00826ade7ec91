//! Continuous foraging: delivered pucks respawn in their region, the mission
//! runs to max_time and reports throughput; step changes in the kind mix.

mod common;

use common::{pucks_at, run_checked};
use forage_core::geom::{Rect, Region, Vec2};
use forage_core::id::KindId;
use forage_core::id::PuckId;
use forage_core::metrics::EndReason;
use forage_core::respawn;
use forage_core::scenario::{Change, Event, MissionMode, Placement, Scenario, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

/// Two kinds in a small arena, one shared home, continuous.
fn continuous(robots: usize, pucks: &[usize], seed: u64) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, robots, pucks, false, TeamKind::Homogeneous, seed);
    sc.mission = MissionMode::Continuous;
    sc.max_time = 400.0;
    sc
}

#[test]
fn delivered_pucks_respawn_in_their_region_and_the_mission_runs_to_max_time() {
    for seed in 1..=3 {
        let mut sc = continuous(3, &[4, 3], seed);
        // One group in a disc, one at fixed positions.
        let disc = Region::Disc {
            centre: Vec2::new(9.0, 9.0),
            radius: 3.0,
        };
        if let Placement::Random { region, .. } = &mut sc.pucks[0].placement {
            *region = disc;
        }
        sc.pucks[1] = pucks_at(1, &[(5.0, 12.0), (13.0, 12.0), (9.0, 5.5)]);
        let fixed = [Vec2::new(5.0, 12.0), Vec2::new(13.0, 12.0), Vec2::new(9.0, 5.5)];
        let mut sim = Simulation::new(sc.clone()).unwrap();
        run_checked(&mut sim, 10_000);
        let rep = sim.report();
        let w = sim.world();
        assert_eq!(rep.mission.end_reason, EndReason::MaxTime, "seed {seed}");
        assert_eq!(rep.mission.end_time_s, 400.0);
        assert_eq!(rep.mission.mission, MissionMode::Continuous);
        assert!(
            rep.mission.delivered >= 10,
            "seed {seed}: only {} deliveries",
            rep.mission.delivered
        );
        // Every delivery came back: 7 in play, the rest delivered.
        assert_eq!(rep.mission.respawned, rep.mission.delivered);
        assert_eq!(w.pucks.len(), 7 + rep.mission.respawned);
        assert_eq!(rep.mission.undelivered, 7);
        let per_kind: Vec<usize> = respawn::in_play(&w.pucks, 2);
        assert_eq!(per_kind, vec![4, 3], "seed {seed}: the mix stays");
        // Respawns are new pucks of the delivered one's kind and look, in
        // its group's region (where those still lying there are); they
        // appear when it was delivered.
        for p in &w.pucks[PuckId(7)..] {
            let spawn = w.spawns[p.spawn as usize];
            if p.state != PuckState::Free {
                continue;
            }
            match p.kind {
                KindId(0) => assert!(
                    disc.contains(p.pos),
                    "seed {seed}: respawn {} at {:?}",
                    p.id,
                    p.pos
                ),
                _ => assert!(
                    fixed.iter().any(|f| f.dist(p.pos) < 1.5),
                    "seed {seed}: fixed respawn {} at {:?}",
                    p.id,
                    p.pos
                ),
            }
            assert!(spawn.contains(p.pos) || p.kind == KindId(1));
        }
        for p in &w.pucks[PuckId(7)..] {
            assert_eq!(
                (p.radius, p.size, p.shape),
                (0.3, 1.0, forage_core::scenario::Shape::Circle)
            );
            assert!(rep
                .deliveries
                .iter()
                .any(|d| (d.time_s - p.appeared_at).abs() < 1e-9));
        }
        // Throughput: deliveries per simulated minute, overall and per kind.
        let minutes = 400.0 / 60.0;
        assert!((rep.mission.throughput_per_min - rep.mission.delivered as f64 / minutes).abs() < 1e-9);
        for (k, t) in rep.mission.throughput_by_kind.iter().enumerate() {
            let n = rep
                .deliveries
                .iter()
                .filter(|d| d.kind == sc.kinds[k].name)
                .count();
            assert_eq!((t.kind.as_str(), t.delivered), (sc.kinds[k].name.as_str(), n));
            assert!((t.per_min - n as f64 / minutes).abs() < 1e-9);
        }
        // Same seed, same respawns.
        let again = Simulation::new(sc).unwrap().run();
        assert_eq!(again, rep, "seed {seed}");
    }
}

#[test]
fn a_complete_mission_reports_no_respawns() {
    let mut sim = Simulation::new(common::arena_mission(
        18.0,
        16.0,
        2,
        &[3],
        false,
        TeamKind::Homogeneous,
        1,
    ))
    .unwrap();
    let rep = sim.run();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    assert_eq!((rep.mission.respawned, sim.world().pucks.len()), (0, 3));
    assert_eq!(rep.mission.mission, MissionMode::Complete);
}

/// Pucks in play per kind, and free pucks per kind.
fn mix(sim: &Simulation) -> (Vec<usize>, Vec<usize>) {
    let w = sim.world();
    let mut free = vec![0; w.kinds.len()];
    for p in w.pucks.iter().filter(|p| p.state == PuckState::Free) {
        free[p.kind.index()] += 1;
    }
    (respawn::in_play(&w.pucks, w.kinds.len()), free)
}

fn step_change(redraw: bool, seed: u64) -> Scenario {
    let mut sc = continuous(4, &[5, 5], seed);
    sc.max_time = 800.0;
    sc.events.push(Event {
        at: 100.0,
        change: Change::SetKindFractions {
            fractions: vec![0.8, 0.2],
            redraw,
        },
    });
    sc
}

/// Steps until just after the event at 100 s; returns the mix just before it.
fn to_the_step(sim: &mut Simulation) -> (Vec<usize>, Vec<usize>) {
    while sim.time() < 100.0 - 1e-9 {
        sim.step();
    }
    let before = mix(sim);
    sim.step();
    before
}

#[test]
fn a_step_change_redraws_the_free_pucks_at_once_and_respawns_keep_the_new_mix() {
    for seed in 1..=3 {
        let mut sim = Simulation::new(step_change(true, seed)).unwrap();
        let (before, _) = to_the_step(&mut sim);
        assert_eq!(before, vec![5, 5], "seed {seed}");
        let (now, free) = mix(&sim);
        // 80/20 of 10 is 8/2: only free kind-1 pucks could change, so kind 1
        // keeps just its claimed or carried ones above 2.
        let busy1 = now[1] - free[1];
        assert_eq!(now[1], 2.max(busy1), "seed {seed}: {now:?} (free {free:?})");
        assert_eq!(now.iter().sum::<usize>(), 10);
        // Once the pucks that were busy at the step are delivered, respawns
        // hold 8/2 exactly.
        run_checked(&mut sim, 10_000);
        assert_eq!(mix(&sim).0, vec![8, 2], "seed {seed}");
        assert!(sim.report().mission.delivered > 20);
    }
}

#[test]
fn without_redraw_only_respawns_follow_the_new_fractions() {
    for seed in 1..=3 {
        let mut sim = Simulation::new(step_change(false, seed)).unwrap();
        to_the_step(&mut sim);
        // Nothing changed kind at the step itself...
        let (now, _) = mix(&sim);
        assert!(now[0] <= 6, "seed {seed}: {now:?}");
        // ...but deliveries bring the mix to 8/2 and keep it there.
        run_checked(&mut sim, 10_000);
        assert_eq!(mix(&sim).0, vec![8, 2], "seed {seed}");
    }
}

#[test]
fn a_fixed_puck_whose_spot_is_covered_respawns_at_the_nearest_clear_spot() {
    // One fixed puck whose spot an obstacle covers from the start.
    let mut sc = continuous(1, &[0], 1);
    sc.arena.width = 14.0;
    sc.arena.height = 14.0;
    sc.homes[0].place_at(Vec2::new(7.0, 2.5));
    sc.pucks = vec![pucks_at(0, &[(7.0, 10.0)])];
    sc.max_time = 200.0;
    sc.events.push(Event {
        at: 0.0,
        change: Change::AddObstacle(forage_core::geom::Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(0.0, 8.0),
                max: Vec2::new(14.0, 14.0),
            },
        }),
    });
    let mut sim = Simulation::new(sc).unwrap();
    // The obstacle pushes the puck out (to y = 7.7) and the robot delivers
    // it; its spot (7, 10) is inside the obstacle, so it respawns at the
    // nearest clear spot outside (the world checks say none lies inside).
    run_checked(&mut sim, 3000);
    let rep = sim.report();
    assert!(rep.mission.delivered >= 1);
    assert_eq!(rep.mission.respawned, rep.mission.delivered);
    assert!(sim
        .world()
        .pucks
        .iter()
        .all(|p| p.pos.y < 8.0 - 0.3 + 1e-9 || !p.state.on_ground()));
}

/// `pickup = "consume"` (the well-mixed world): a grasped puck is delivered
/// in the same step where it lay, so no robot ever carries one and none
/// goes home; each consumed puck respawns at once (the pucks in play and
/// their mix stay), every delivery is its grasp's, and the run is the
/// same on one thread and on two.
#[test]
fn consumed_pucks_are_delivered_on_the_spot_and_respawn() {
    use forage_core::log::Event as Logged;
    use forage_core::scenario::Pickup;
    for seed in 1..=2 {
        let mut sc = continuous(4, &[5, 3], seed);
        sc.pickup = Pickup::Consume;
        sc.max_time = 150.0;
        let mut sim = Simulation::new(sc.clone()).unwrap();
        let (mut carried, mut paired) = (0, 0);
        let mut checker = common::run_checked(&mut sim, 0);
        while sim.ended().is_none() {
            sim.step();
            assert!(checker.check(&sim).is_empty());
            carried += sim.world().robots.iter().filter(|r| r.carrying.is_some()).count();
            // Each delivery comes in the step of its puck's grasp, by the grasper.
            let recent = sim.log().recent();
            for e in recent {
                if let Logged::Delivered { robot, puck, .. } = e.event {
                    assert!(
                        recent
                            .iter()
                            .any(|g| matches!(g.event, Logged::Grasped { robot: r, puck: p } if r == robot && p == puck)),
                        "seed {seed}: delivery of {puck:?} without its grasp in step {}",
                        e.step
                    );
                    paired += 1;
                }
            }
        }
        assert_eq!(
            carried, 0,
            "seed {seed}: a robot held a puck at the end of a step"
        );
        let rep = sim.report();
        assert!(
            rep.mission.delivered >= 10,
            "seed {seed}: {} consumed",
            rep.mission.delivered
        );
        assert_eq!(paired, rep.mission.delivered);
        assert_eq!(rep.mission.respawned, rep.mission.delivered);
        assert_eq!(respawn::in_play(&sim.world().pucks, 2), vec![5, 3], "seed {seed}");
        let mut two = Simulation::new(sc).unwrap();
        two.set_threads(2).unwrap();
        while two.ended().is_none() {
            two.step();
        }
        assert_eq!(two.report(), rep, "seed {seed}: two threads");
    }
}
