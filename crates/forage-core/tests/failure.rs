//! A robot that fails mid-mission returns its task to the pool: the puck it
//! carried is put down and another robot delivers it.

mod common;

use common::{first_carry, run_checked};
use forage_core::id::{PuckId, RobotId};
use forage_core::metrics::EndReason;
use forage_core::scenario::{Change, Claims, Event, Scenario, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

fn team(seed: u64, claims: Claims, kind: TeamKind) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, 4, &[4, 4], true, kind, seed);
    sc.allocation.claims = claims;
    sc.max_time = 2500.0;
    sc
}

/// Runs `sc` until some robot carries a puck, then reruns it with that robot
/// failing at that moment. Returns (robot, puck, fail time, the rerun).
fn fail_a_carrier(sc: &Scenario) -> (RobotId, PuckId, f64, Simulation) {
    let mut probe = Simulation::new(sc.clone()).unwrap();
    let (at, robot) = first_carry(&mut probe, 20_000).expect("somebody picks a puck up");
    let puck = probe.world().robots[robot].carrying.unwrap();
    let mut sc = sc.clone();
    sc.events.push(Event {
        at,
        change: Change::FailRobot { robot },
    });
    let mut sim = Simulation::new(sc).unwrap();
    // The rerun is the same mission up to the event.
    while sim.time() < at - 1e-9 {
        sim.step();
    }
    assert_eq!(
        sim.world().robots[robot].carrying,
        Some(puck),
        "rerun diverged before the event"
    );
    assert_eq!(sim.world().robots[robot].pos, probe.world().robots[robot].pos);
    (robot, puck, at, sim)
}

#[test]
fn a_failed_carrier_puts_its_puck_down_and_others_deliver_it() {
    for (seed, claims, kind) in [
        (1, Claims::Global, TeamKind::Homogeneous),
        (2, Claims::Global, TeamKind::Homogeneous),
        (3, Claims::None, TeamKind::Homogeneous),
        (4, Claims::Range(3.0), TeamKind::Homogeneous),
        // Robots 0 and 2 take red, 1 and 3 green: a partner of the same kind
        // is left to finish the failed robot's work.
        (5, Claims::Global, TeamKind::Heterogeneous),
    ] {
        let (robot, puck, at, mut sim) = fail_a_carrier(&team(seed, claims, kind));
        let pos = sim.world().robots[robot].pos;
        // The step in which the event fires.
        sim.step();
        let w = sim.world();
        let r = &w.robots[robot];
        assert!(!r.alive, "seed {seed}");
        assert_eq!(r.carrying, None);
        assert_eq!(r.target, None);
        assert_eq!(r.pos, pos, "a failed robot stays where it was");
        let p = &w.pucks[puck];
        // Back in the pool (another robot may already have claimed it).
        assert!(p.state.on_ground(), "seed {seed}: puck {puck} is {:?}", p.state);
        assert!(
            p.pos.dist(pos) < r.radius + p.radius + 0.5,
            "seed {seed}: put down at {:?}, {:.2} m from the robot at {pos:?}",
            p.pos,
            p.pos.dist(pos)
        );
        assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());

        run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        let m = &rep.mission;
        assert_eq!(m.end_reason, EndReason::AllDelivered, "seed {seed}: {m:?}");
        assert_eq!(m.delivered, m.pucks);
        assert_eq!(m.failed_robots, 1);
        let rr = &rep.robots[robot.index()];
        assert!(rr.failed);
        assert!(
            (rr.foraging_time_s - at).abs() < 1e-9,
            "foraging time ends at failure: {} vs {at}",
            rr.foraging_time_s
        );
        let d = rep
            .deliveries
            .iter()
            .find(|d| d.puck == puck.index())
            .expect("the dropped puck is delivered");
        assert_ne!(d.robot, robot.index());
        assert!(d.time_s > at);
        assert!(rep
            .deliveries
            .iter()
            .filter(|d| d.robot == robot.index())
            .all(|d| d.time_s <= at));
        assert!(matches!(sim.world().pucks[puck].state, PuckState::Delivered(_)));
    }
}

/// A robot that fails while it has a claim releases it: the puck goes back
/// to the pool and is delivered by someone else.
#[test]
fn a_failed_claimer_releases_its_claim() {
    let sc = team(6, Claims::Global, TeamKind::Homogeneous);
    let mut probe = Simulation::new(sc.clone()).unwrap();
    let (at, robot, puck) = loop {
        probe.step();
        let w = probe.world();
        if let Some(p) = w.pucks.iter().find(|p| matches!(p.state, PuckState::Claimed(_))) {
            let PuckState::Claimed(r) = p.state else {
                unreachable!()
            };
            break (probe.time(), r, p.id);
        }
        assert!(probe.ended().is_none());
    };
    let mut sc = sc;
    sc.events.push(Event {
        at,
        change: Change::FailRobot { robot },
    });
    let mut sim = Simulation::new(sc).unwrap();
    while sim.time() < at - 1e-9 {
        sim.step();
    }
    assert_eq!(sim.world().pucks[puck].state, PuckState::Claimed(robot));
    sim.step();
    assert_ne!(sim.world().pucks[puck].state, PuckState::Claimed(robot));
    run_checked(&mut sim, usize::MAX);
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    let d = rep.deliveries.iter().find(|d| d.puck == puck.index()).unwrap();
    assert_ne!(d.robot, robot.index());
}

/// Every robot failing ends the mission at once, with the pucks left.
#[test]
fn no_robot_left_ends_the_mission() {
    let mut sc = team(7, Claims::Global, TeamKind::Homogeneous);
    for robot in 0..4u32 {
        sc.events.push(Event {
            at: 10.0 + robot as f64,
            change: Change::FailRobot {
                robot: RobotId(robot),
            },
        });
    }
    let mut sim = Simulation::new(sc).unwrap();
    run_checked(&mut sim, usize::MAX);
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::NoRobotLeft);
    assert!(
        (rep.mission.end_time_s - 13.1).abs() < 1e-9,
        "{}",
        rep.mission.end_time_s
    );
    assert_eq!(rep.mission.failed_robots, 4);
    assert!(rep.mission.undelivered > 0);
    // Failing a robot twice, or one that does not exist, is a warning, not a panic.
    let mut sc = team(7, Claims::Global, TeamKind::Homogeneous);
    for robot in [1, 1, 9] {
        sc.events.push(Event {
            at: 1.0,
            change: Change::FailRobot {
                robot: RobotId(robot),
            },
        });
    }
    let mut sim = Simulation::new(sc).unwrap();
    for _ in 0..20 {
        sim.step();
    }
    assert_eq!(sim.warnings().len(), 2, "{:?}", sim.warnings());
    assert_eq!(sim.world().robots.iter().filter(|r| !r.alive).count(), 1);
}

/// The worst place to fail: inside the home, the step before putting the
/// puck in. The dead body now sits in the home; the puck is put down there
/// and another robot still delivers it, and the home stays usable.
#[test]
fn a_carrier_failing_inside_the_home() {
    for seed in 1..5 {
        let sc = team(seed, Claims::Global, TeamKind::Homogeneous);
        let probe = Simulation::new(sc.clone()).unwrap().run();
        let first = &probe.deliveries[0];
        let at = first.time_s - sc.dt;
        let mut sc = sc;
        sc.events.push(Event {
            at,
            change: Change::FailRobot {
                robot: RobotId::new(first.robot),
            },
        });
        let mut sim = Simulation::new(sc).unwrap();
        run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        assert!(rep.robots[first.robot].failed, "seed {seed}");
        assert_eq!(
            rep.robots[first.robot].delivered, 0,
            "seed {seed}: failed before its first delivery"
        );
        assert_eq!(
            rep.mission.end_reason,
            EndReason::AllDelivered,
            "seed {seed}: {:?}",
            rep.mission
        );
        let d = rep.deliveries.iter().find(|d| d.puck == first.puck).unwrap();
        assert_ne!(d.robot, first.robot);
    }
}
