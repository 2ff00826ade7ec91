//! Live injection: what the viewer's "drop a puck" does to a running mission.

mod common;

use common::{mission, pucks_at};
use forage_core::metrics::EndReason;
use forage_core::scenario::{EventAction, TeamKind};
use forage_core::Simulation;

#[test]
fn a_puck_dropped_after_the_end_reopens_the_mission_and_is_delivered() {
    let mut sim = Simulation::new(mission(2, &[3], false, TeamKind::Homogeneous, 4)).unwrap();
    let first = sim.run();
    assert_eq!(first.mission.end_reason, EndReason::AllDelivered);
    sim.inject(EventAction::AddPucks(pucks_at(0, &[(12.0, 12.0)])))
        .unwrap();
    assert_eq!(sim.ended(), None, "the mission resumes");
    let r = sim.run();
    assert_eq!(r.mission.pucks, 4);
    assert_eq!(r.mission.delivered, 4);
    assert_eq!(r.mission.end_reason, EndReason::AllDelivered);
    assert!(r
        .deliveries
        .iter()
        .any(|d| d.puck == 3 && d.time_s > first.mission.end_time_s));
}

#[test]
fn bad_injections_are_refused_and_change_nothing() {
    let mut sim = Simulation::new(mission(2, &[3], false, TeamKind::Homogeneous, 4)).unwrap();
    let before = sim.world().pucks.len();
    let outside = sim.inject(EventAction::AddPucks(pucks_at(0, &[(40.0, 12.0)])));
    assert!(outside.unwrap_err().contains("outside the arena"));
    let kind = sim.inject(EventAction::AddPucks(pucks_at(5, &[(10.0, 12.0)])));
    assert!(kind.unwrap_err().contains("kind 5 does not exist"));
    let mut heavy = pucks_at(0, &[(10.0, 12.0)]);
    heavy.size = 9.0;
    assert!(sim
        .inject(EventAction::AddPucks(heavy))
        .unwrap_err()
        .contains("capacity"));
    assert!(sim
        .inject(EventAction::FailRobot { robot: 9 })
        .unwrap_err()
        .contains("no robot 9"));
    assert_eq!(sim.world().pucks.len(), before);
}
