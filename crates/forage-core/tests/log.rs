//! The event log: what it tells agrees with the robots' own counters and
//! the world, is the same on any thread count, and stamps live changes
//! with the step that runs next. (That every change of a puck's state, of
//! what a robot carries and of which robots work is published is checked
//! after every step of every test that uses `common::Checker`, the
//! invariants' random missions among them.)

mod common;

use common::{mission, pucks_at};
use forage_core::id::RobotId;
use forage_core::log::{Event, Logged};
use forage_core::scenario::{Change, Claims, TeamKind, Tiles};
use forage_core::sim::PARALLEL_MIN_ROBOTS;
use forage_core::Simulation;

/// Runs `sim` to its end (at most `steps` steps) keeping the whole log.
fn run_kept(mut sim: Simulation, steps: u64) -> (Simulation, Vec<Logged>) {
    sim.keep_log(true);
    sim.advance(steps);
    let log = sim.log().held().to_vec();
    (sim, log)
}

fn count(log: &[Logged], robot: usize, pick: impl Fn(&Event) -> bool) -> usize {
    log.iter()
        .filter(|e| e.event.robot().map(|r| r.index()) == Some(robot) && pick(&e.event))
        .count()
}

#[test]
fn each_robots_events_add_up_to_its_counters() {
    let (mut conflicts_seen, mut abandons_seen) = (0, 0);
    for (claims, seed) in [(Claims::Global, 3), (Claims::Range(4.0), 5), (Claims::None, 7)] {
        let mut sc = mission(6, &[10, 8], true, TeamKind::Heterogeneous, seed);
        sc.allocation.claims = claims;
        sc.events = vec![forage_core::scenario::Event {
            at: 60.0,
            change: Change::FailRobot { robot: RobotId(2) },
        }];
        let (sim, log) = run_kept(Simulation::new(sc).unwrap(), 40_000);
        let rep = sim.report();
        assert!(rep.mission.delivered > 0);
        for r in &rep.robots {
            let delivered = count(&log, r.id, |e| matches!(e, Event::Delivered { .. }));
            assert_eq!(delivered, r.delivered, "{claims:?} robot {}: deliveries", r.id);
            // Every claim the robot made ends in one of four ways.
            let claimed = count(&log, r.id, |e| {
                matches!(
                    e,
                    Event::Claimed { .. } | Event::Chasing { .. } | Event::ClaimRefused { .. }
                )
            });
            let conflicts = count(&log, r.id, |e| matches!(e, Event::Conflict { .. }));
            assert!(
                claimed <= r.claims && r.claims <= claimed + conflicts,
                "{claims:?} robot {}",
                r.id
            );
            assert_eq!(conflicts, r.conflicts, "{claims:?} robot {}: conflicts", r.id);
            let abandoned = count(&log, r.id, |e| matches!(e, Event::Abandoned { .. }));
            assert_eq!(abandoned, r.abandoned, "{claims:?} robot {}: abandoned", r.id);
            conflicts_seen += conflicts;
            abandons_seen += abandoned;
            let failed = count(&log, r.id, |e| matches!(e, Event::RobotFailed { .. }));
            assert_eq!(failed == 1, r.failed, "{claims:?} robot {}", r.id);
            if claims == Claims::None {
                assert_eq!(count(&log, r.id, |e| matches!(e, Event::Claimed { .. })), 0);
            }
        }
        // The deliveries are kept apart too, and are the report's (which
        // writes times rounded to the step's decimals).
        let kept = sim.log().deliveries();
        assert_eq!(kept.len(), rep.deliveries.len());
        let dt = sim.scenario().dt;
        for (k, d) in kept.iter().zip(&rep.deliveries) {
            assert_eq!(
                (
                    k.robot.index(),
                    k.puck.index(),
                    forage_core::time::round(k.time, dt)
                ),
                (d.robot, d.puck, d.time_s)
            );
            assert_eq!(sim.world().homes[k.home].name, d.home);
        }
        // Stamps never go back, and a delivery is at the end of its step.
        assert!(log
            .windows(2)
            .all(|w| w[0].step <= w[1].step && w[0].time <= w[1].time));
        for e in log.iter().filter(|e| matches!(e.event, Event::Delivered { .. })) {
            assert_eq!(e.time, e.step as f64 * 0.1 + 0.1);
        }
    }
    eprintln!("{conflicts_seen} conflicts, {abandons_seen} abandoned");
    assert!(conflicts_seen > 0, "the missions had no conflict to count");
}

#[test]
fn the_log_is_the_same_on_one_and_two_threads() {
    let mut sc = mission(6, &[24, 16, 14], true, TeamKind::Homogeneous, 11);
    sc.tiles = Tiles { x: 16, y: 12 };
    sc.robots.count = PARALLEL_MIN_ROBOTS + 128;
    let runs: Vec<Vec<Logged>> = [1, 2]
        .into_iter()
        .map(|threads| {
            let mut sim = Simulation::new(sc.clone()).unwrap();
            sim.set_threads(threads).unwrap();
            run_kept(sim, 120).1
        })
        .collect();
    assert!(runs[0].iter().any(|e| matches!(e.event, Event::Grasped { .. })));
    assert_eq!(runs[0], runs[1]);
    // Within a step, what apply publishes comes in robot-id order.
    for step in runs[0].chunk_by(|a, b| a.step == b.step) {
        let ids: Vec<usize> = step
            .iter()
            .filter_map(|e| e.event.robot())
            .map(|r| r.index())
            .collect();
        assert!(ids.windows(2).all(|w| w[0] <= w[1]), "{ids:?}");
    }
}

#[test]
fn a_live_change_belongs_to_the_step_that_runs_next() {
    let mut sim = Simulation::new(mission(2, &[3], false, TeamKind::Homogeneous, 4)).unwrap();
    sim.advance(10);
    let cursor = sim.log().cursor();
    sim.inject(Change::AddPucks(pucks_at(0, &[(12.0, 12.0)])))
        .unwrap();
    sim.inject(Change::FailRobot { robot: RobotId(1) }).unwrap();
    let (new, missed) = sim.log().since(cursor);
    assert_eq!(missed, 0);
    let new = new.to_vec();
    assert_eq!(
        new[0].event,
        Event::PucksAdded {
            first: forage_core::id::PuckId::new(3),
            count: 1,
        }
    );
    assert_eq!(
        new[1].event,
        Event::RobotFailed {
            robot: forage_core::id::RobotId::new(1),
        }
    );
    // Then what the failure did to its claim or load, if it had one.
    assert!(new[2..]
        .iter()
        .all(|e| matches!(e.event, Event::Released { .. } | Event::Dropped { .. })));
    assert!(new.iter().all(|e| e.step == 10 && e.time == sim.time()));
    // Still there after the next step (with its events), gone after one more.
    sim.step();
    assert_eq!(sim.log().recent()[..new.len()], new[..]);
    let held = sim.log().recent().len();
    sim.step();
    assert!(sim.log().recent().iter().all(|e| e.step == 11));
    assert_eq!(
        sim.log().since(cursor).1,
        held as u64,
        "a reader that waited two steps is told"
    );
}
