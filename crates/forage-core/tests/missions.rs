//! Whole missions of the dissertation's size complete, under forage's own
//! physics and under the MissionLab compatibility profile.

mod common;

use common::run_checked;
use forage_core::metrics::EndReason;
use forage_core::scenario::{defaults, Contacts, Scenario, TeamKind};
use forage_core::Simulation;

/// E4: 6 robots, 24/16/14 = 54 pucks, one home per colour.
fn e4(team: TeamKind, seed: u64) -> Scenario {
    common::mission(6, &[24, 16, 14], true, team, seed)
}

fn missionlab(mut sc: Scenario) -> Scenario {
    sc.physics = defaults::physics_missionlab();
    sc.robots.body.sensor_range = defaults::MISSIONLAB_SENSOR_RANGE;
    sc
}

fn assert_complete(sc: Scenario, what: &str) {
    let mut sim = Simulation::new(sc).unwrap();
    run_checked(&mut sim, usize::MAX);
    let rep = sim.report();
    let m = &rep.mission;
    assert_eq!(m.end_reason, EndReason::AllDelivered, "{what}: {m:?}");
    assert_eq!(m.delivered, m.pucks, "{what}");
    assert_eq!(m.wrong_home_deliveries, 0, "{what}");
    assert!(
        m.finished
            && m.completion_time_s
                .is_some_and(|c| c > 0.0 && c < sim.scenario().max_time),
        "{what}"
    );
    assert!(
        rep.robots.iter().all(|r| r.delivered > 0),
        "{what}: an idle robot"
    );
}

#[test]
fn e4_completes_with_forage_physics() {
    assert_complete(e4(TeamKind::Homogeneous, 1), "E4 homogeneous");
    assert_complete(e4(TeamKind::Heterogeneous, 1), "E4 heterogeneous");
}

#[test]
fn e4_completes_with_missionlab_physics() {
    for seed in [1, 2] {
        let sc = missionlab(e4(TeamKind::Homogeneous, seed));
        assert_eq!(sc.physics.contacts, Contacts::None);
        assert_complete(sc, "E4 homogeneous, MissionLab profile");
        assert_complete(
            missionlab(e4(TeamKind::Heterogeneous, seed)),
            "E4 heterogeneous, MissionLab profile",
        );
    }
}

/// E1 (2 robots, 12/8 pucks, one home) and E3 (3 robots, 12/8/7, a home per
/// colour), both teams.
#[test]
fn e1_and_e3_complete() {
    for team in [TeamKind::Homogeneous, TeamKind::Heterogeneous] {
        assert_complete(common::mission(2, &[12, 8], false, team, 3), "E1");
        assert_complete(common::mission(3, &[12, 8, 7], true, team, 3), "E3");
    }
}

/// Without contacts robots pass through each other (MissionLab): with the
/// avoid schema off and no claims, robots converging on one puck overlap,
/// which solid contacts never allow (see the invariants tests).
#[test]
fn missionlab_robots_pass_through_each_other() {
    let mut sc = missionlab(common::crowded(8, forage_core::scenario::Claims::None, 1));
    sc.motion.avoid_gain = 0.0;
    let mut sim = Simulation::new(sc).unwrap();
    let mut overlapped = false;
    while sim.ended().is_none() && !overlapped {
        sim.step();
        let rs = &sim.world().robots;
        overlapped = rs.as_slice().iter().enumerate().any(|(i, a)| {
            rs.as_slice()[i + 1..]
                .iter()
                .any(|b| a.pos.dist(b.pos) < a.radius + b.radius - 0.05)
        });
    }
    assert!(
        overlapped,
        "8 robots in a 12 m arena without contacts never overlapped"
    );
}
