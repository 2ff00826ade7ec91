//! What a mission measures: the report must agree with itself and with the
//! world it came from.

mod common;

use forage_core::fsa::Behaviour;
use forage_core::id::PuckId;
use forage_core::id::RobotId;
use forage_core::metrics::EndReason;
use forage_core::scenario::{Change, Claims, Event, Scenario, Switch, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

fn scenarios() -> Vec<(&'static str, Scenario)> {
    let mut v = vec![
        (
            "e1-like hom",
            common::arena_mission(20.0, 18.0, 2, &[5, 3], false, TeamKind::Homogeneous, 1),
        ),
        (
            "e1-like het",
            common::arena_mission(20.0, 18.0, 2, &[5, 3], false, TeamKind::Heterogeneous, 2),
        ),
        (
            "e3-like hom",
            common::arena_mission(20.0, 18.0, 3, &[4, 3, 3], true, TeamKind::Homogeneous, 3),
        ),
        (
            "e3-like het",
            common::arena_mission(20.0, 18.0, 3, &[4, 3, 3], true, TeamKind::Heterogeneous, 4),
        ),
    ];
    let mut none = common::arena_mission(16.0, 14.0, 5, &[4, 4], true, TeamKind::Homogeneous, 5);
    none.allocation.claims = Claims::None;
    v.push(("crowded no claims", none));
    let mut failing = common::arena_mission(20.0, 18.0, 4, &[4, 4], true, TeamKind::Heterogeneous, 6);
    failing.robots.switch = Switch::WhenExhausted;
    failing.events.push(Event {
        at: 12.0,
        change: Change::FailRobot { robot: RobotId(3) },
    });
    v.push(("het with a failure", failing));
    let mut stalled = common::arena_mission(20.0, 18.0, 2, &[3, 3], true, TeamKind::Heterogeneous, 7);
    stalled.robots.switch = Switch::Never;
    stalled.events.push(Event {
        at: 0.0,
        change: Change::FailRobot { robot: RobotId(1) },
    });
    v.push(("stalled", stalled));
    for (_, sc) in &mut v {
        sc.max_time = 2500.0;
    }
    v
}

#[test]
fn the_report_adds_up() {
    for (name, sc) in scenarios() {
        let dt = sc.dt;
        let mut sim = Simulation::new(sc).unwrap();
        common::run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        let w = sim.world();
        let m = &rep.mission;
        assert!(sim.ended().is_some(), "{name}: did not end");
        assert_ne!(m.end_reason, EndReason::MaxTime, "{name}");

        // Totals.
        let sum: f64 = rep.robots.iter().map(|r| r.foraging_time_s).sum();
        assert!(
            (sum - m.total_foraging_time_s).abs() < 1e-9,
            "{name}: {sum} vs {}",
            m.total_foraging_time_s
        );
        assert_eq!(m.robots, rep.robots.len());
        assert_eq!(m.pucks, w.pucks.len());
        assert_eq!(m.delivered + m.undelivered, m.pucks);
        assert_eq!(m.delivered, rep.deliveries.len(), "{name}");
        assert_eq!(m.failed_robots, rep.robots.iter().filter(|r| r.failed).count());
        assert_eq!(m.conflicts, rep.robots.iter().map(|r| r.conflicts).sum::<usize>());
        let dist: f64 = rep.robots.iter().map(|r| r.distance_m).sum();
        assert!((dist - m.distance_m).abs() < 1e-6);
        assert!((m.steps as f64 * dt - m.end_time_s).abs() < 1e-9, "{name}");

        // The delivery curve: in time order, each puck once, by the robot
        // and to the home the world says.
        assert!(
            rep.deliveries.windows(2).all(|d| d[0].time_s <= d[1].time_s),
            "{name}"
        );
        let mut pucks: Vec<usize> = rep.deliveries.iter().map(|d| d.puck).collect();
        pucks.sort_unstable();
        pucks.dedup();
        assert_eq!(
            pucks.len(),
            rep.deliveries.len(),
            "{name}: a puck delivered twice"
        );
        assert_eq!(m.wrong_home_deliveries, 0, "{name}");
        for d in &rep.deliveries {
            let p = &w.pucks[PuckId::new(d.puck)];
            let PuckState::Delivered(h) = p.state else {
                panic!("{name}: delivered puck {} is {:?}", p.id, p.state)
            };
            assert_eq!(w.homes[h].name, d.home);
            assert!(
                w.homes[h].accepts(p.kind),
                "{name}: {d:?} went to a home that refuses it"
            );
            assert_eq!(w.kinds[p.kind], d.kind);
            assert!(d.time_s > 0.0 && d.time_s <= m.end_time_s + 1e-9);
        }
        for (i, r) in rep.robots.iter().enumerate() {
            assert_eq!(r.id, i);
            assert_eq!(
                r.delivered,
                rep.deliveries.iter().filter(|d| d.robot == i).count(),
                "{name}"
            );
        }

        // Completion: the last delivery when everything is home; a run
        // that did not finish has none (its end is end_time_s).
        assert_eq!(m.finished, m.delivered == m.pucks, "{name}");
        if m.finished {
            let last = rep.deliveries.last().map_or(0.0, |d| d.time_s);
            assert_eq!(m.completion_time_s, Some(last), "{name}");
            assert!(last <= m.end_time_s);
        } else {
            assert_eq!(m.completion_time_s, None, "{name}");
        }
        match m.end_reason {
            EndReason::AllDelivered => {
                assert_eq!(m.undelivered, 0);
                let working = w.robots.iter().filter(|r| r.alive);
                assert!(
                    working
                        .clone()
                        .all(|r| w.fsa.behaviours[r.state] == Behaviour::Stop),
                    "{name}"
                );
            }
            EndReason::Stalled => assert!(m.undelivered > 0),
            _ => {}
        }

        // Per robot: time accounting.
        for (r, rr) in w.robots.iter().zip(&rep.robots) {
            let until = r.metrics.failed_at.unwrap_or(m.end_time_s);
            let alive = until - r.metrics.joined_at;
            let in_states: f64 = rr.time_in_state_s.iter().map(|s| s.seconds).sum();
            assert!(
                (in_states - alive).abs() < 1e-6,
                "{name}: robot {}: {in_states} s in states, {alive} s alive",
                r.id
            );
            assert_eq!(rr.time_in_state_s.len(), w.fsa.state_names.len());
            assert!(
                rr.foraging_time_s >= 0.0 && rr.foraging_time_s <= alive + 1e-9,
                "{name}"
            );
            assert!(rr.interference_s >= 0.0 && rr.interference_s <= alive + 1e-6);
            let max_speed = sim.scenario().robots.body.max_speed;
            assert!(
                rr.distance_m > 0.0 || rr.failed,
                "{name}: robot {} never moved",
                r.id
            );
            assert!(
                rr.distance_m <= max_speed * alive + 1e-6,
                "{name}: robot {} too fast",
                r.id
            );
            assert_eq!(rr.failed, !r.alive);
            // A robot that ended parked foraged until it (last) entered Stop.
            if r.alive && w.fsa.behaviours[r.state] == Behaviour::Stop {
                assert!(
                    (rr.foraging_time_s - (r.state_since - r.metrics.joined_at)).abs() < 1e-9,
                    "{name}"
                );
            }
        }

        // The report serialises, with the end reason in snake case.
        let json = serde_json::to_value(&rep).unwrap();
        assert_eq!(json["mission"]["end_reason"], m.end_reason.name());
    }
}

/// The dissertation's per-robot foraging time is the time until the robot
/// enters Stop: robots that finish early report less than the mission end.
#[test]
fn foraging_time_stops_when_the_robot_does() {
    // Robot 0 (red) has one puck; robot 1 (green) has eight.
    let mut sc = common::arena_mission(20.0, 18.0, 2, &[1, 8], true, TeamKind::Heterogeneous, 3);
    sc.robots.switch = Switch::Never;
    let rep = Simulation::new(sc).unwrap().run();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    let (a, b) = (&rep.robots[0], &rep.robots[1]);
    assert!(
        a.foraging_time_s + 20.0 < b.foraging_time_s,
        "{} vs {}",
        a.foraging_time_s,
        b.foraging_time_s
    );
    assert!(b.foraging_time_s <= rep.mission.end_time_s);
    let stop = rep.robots[0]
        .time_in_state_s
        .iter()
        .find(|s| s.state == "Stop")
        .unwrap();
    assert!(stop.seconds > 20.0, "robot 0 sat in Stop for {} s", stop.seconds);
}
