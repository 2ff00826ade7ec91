//! The stop rules on small hand-made missions. `local` (the dissertation's
//! section 3.3 and Figure 4.4): after a delivery, a robot that sees no puck
//! it may take goes to the home base and stops for good. `global`: a robot
//! stops once no puck it may take is left anywhere, and resumes when one
//! appears.

mod common;

use forage_core::fsa::{self, Behaviour, StopRule};
use forage_core::id::RobotId;
use forage_core::metrics::EndReason;
use forage_core::scenario::{Change, Scenario, Switch, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

/// One robot, one home for all kinds at (15.5, 2.5), base at (2.5, 3.0).
/// Puck A at (9, 4) is 6.6 m from the base and 6.7 m from the home; puck B
/// at (26, 25) is 24.8 m from the home.
fn lone_robot(stop: StopRule, sensor_range: f64) -> Scenario {
    let mut sc = common::mission(1, &[0], false, TeamKind::Homogeneous, 1);
    sc.pucks = vec![common::pucks_at(0, &[(9.0, 4.0), (26.0, 25.0)])];
    sc.robots.fsa = fsa::builtin_with("table-4.4", stop).unwrap();
    sc.robots.body.sensor_range = sensor_range;
    sc
}

fn is_stopped(sim: &Simulation, robot: usize) -> bool {
    let w = sim.world();
    w.fsa.behaviours[w.robots[RobotId::new(robot)].state] == Behaviour::Stop
}

/// Runs to the end; returns when each robot first entered Stop and whether
/// any left Stop again.
fn run(sim: &mut Simulation) -> (Vec<Option<f64>>, bool) {
    let n = sim.world().robots.len();
    let mut first_stop = vec![None; n];
    let mut resumed = false;
    let mut c = common::Checker::new(sim);
    while sim.ended().is_none() {
        let was: Vec<bool> = (0..n).map(|i| is_stopped(sim, i)).collect();
        sim.step();
        assert!(c.check(sim).is_empty());
        for (i, stopped_before) in was.into_iter().enumerate() {
            let now = is_stopped(sim, i);
            if now && first_stop[i].is_none() {
                first_stop[i] = Some(sim.time());
            }
            resumed |= stopped_before && !now;
        }
    }
    (first_stop, resumed)
}

#[test]
fn local_stop_leaves_a_puck_out_of_sight_and_stalls() {
    let mut sim = Simulation::new(lone_robot(StopRule::Local, 8.0)).unwrap();
    let (stops, resumed) = run(&mut sim);
    let rep = sim.report();
    // A was delivered; from the home B is out of sight, so the robot went
    // to the base and stopped for good, leaving B.
    assert_eq!(rep.mission.delivered, 1);
    assert_eq!(rep.deliveries[0].puck, 0);
    assert_eq!(rep.mission.end_reason, EndReason::Stalled);
    assert!(!resumed);
    let w = sim.world();
    assert!(w.robots[RobotId(0)].pos.dist(w.robots[RobotId(0)].base) <= sc_base_radius(&sim) + 1e-9);
    // Its foraging time ends when it stopped (the start of the step in
    // which it entered Stop), the mission right after.
    let stop = stops[0].unwrap();
    assert!((rep.robots[0].foraging_time_s - (stop - 0.1)).abs() < 1e-9);
    assert!(
        rep.mission.end_time_s - stop < 0.2 + 1e-9,
        "{} {stop}",
        rep.mission.end_time_s
    );
}

fn sc_base_radius(sim: &Simulation) -> f64 {
    sim.scenario().physics.base_radius
}

#[test]
fn local_stop_with_the_far_puck_in_sight_delivers_both() {
    // 30 m sensing sees B from the home: the robot goes on and delivers it.
    let mut sim = Simulation::new(lone_robot(StopRule::Local, 30.0)).unwrap();
    let (_, resumed) = run(&mut sim);
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    assert_eq!(rep.mission.delivered, 2);
    assert!(!resumed);
}

#[test]
fn global_stop_searches_until_every_puck_is_delivered() {
    let mut sim = Simulation::new(lone_robot(StopRule::Global, 8.0)).unwrap();
    let (stops, _) = run(&mut sim);
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    assert_eq!(rep.mission.delivered, 2);
    // It stopped only after the last delivery.
    assert!(stops[0].unwrap() >= rep.deliveries[1].time_s);
}

/// After the robot has stopped, a puck appears next to it: the global rule
/// resumes and delivers it, the local rule has stopped for good.
#[test]
fn a_new_puck_wakes_a_global_robot_but_not_a_local_one() {
    for stop in StopRule::ALL {
        let mut sc = lone_robot(stop, 30.0);
        sc.pucks = vec![common::pucks_at(0, &[(9.0, 4.0)])];
        let mut sim = Simulation::new(sc).unwrap();
        while !is_stopped(&sim, 0) {
            sim.step();
            assert!(sim.time() < 500.0, "{stop:?}: never stopped");
        }
        let base = sim.world().robots[RobotId(0)].base;
        let g = common::pucks_at(0, &[(base.x + 4.0, base.y + 3.0)]);
        sim.inject(Change::AddPucks(g)).unwrap();
        let (_, resumed) = run(&mut sim);
        let rep = sim.report();
        match stop {
            StopRule::Global => {
                assert!(resumed);
                assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
                assert_eq!(rep.mission.delivered, 2);
            }
            StopRule::Local => {
                assert!(!resumed);
                assert_eq!(rep.mission.end_reason, EndReason::Stalled);
                assert_eq!(rep.mission.delivered, 1);
            }
        }
    }
}

/// Figure 4.4's specialists: with `switch = never` and the local rule each
/// robot collects only its own colour and stops when none is in sight, so
/// the red specialist with one puck stops long before the green one with
/// four; the team still delivers everything.
#[test]
fn figure_4_4_specialists_stop_on_their_own() {
    let mut sc = common::mission(2, &[0, 0], true, TeamKind::Heterogeneous, 3);
    // Homes: red (2.5, 27), green (28.5, 27). One red puck by its home,
    // four green ones by theirs.
    sc.pucks = vec![
        common::pucks_at(0, &[(6.0, 24.0)]),
        common::pucks_at(1, &[(25.0, 24.0), (26.0, 22.0), (24.0, 22.5), (27.0, 24.5)]),
    ];
    sc.robots.switch = Switch::Never;
    sc.robots.body.sensor_range = 15.0;
    sc.robots.fsa = fsa::builtin_with("table-4.5", StopRule::Local).unwrap();
    let mut sim = Simulation::new(sc).unwrap();
    let mut c = common::Checker::new(&sim);
    while sim.ended().is_none() {
        sim.step();
        assert!(c.check(&sim).is_empty());
        let w = sim.world();
        for r in &w.robots {
            for p in r.target.iter().chain(&r.carrying) {
                // Robot i specialises in kind i.
                assert_eq!(
                    w.pucks[*p].kind.index(),
                    r.id.index(),
                    "robot {} took puck {p}",
                    r.id
                );
            }
        }
    }
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    assert_eq!((rep.robots[0].delivered, rep.robots[1].delivered), (1, 4));
    let (red, green) = (rep.robots[0].foraging_time_s, rep.robots[1].foraging_time_s);
    assert!(red < green, "red {red} s, green {green} s");
    assert!(sim
        .world()
        .pucks
        .iter()
        .all(|p| matches!(p.state, PuckState::Delivered(_))));
}
