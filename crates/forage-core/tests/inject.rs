//! Live injection: what the viewer's "drop a puck" does to a running mission.

mod common;

use common::{mission, pucks_at};
use forage_core::geom::Vec2;
use forage_core::id::{KindId, PuckId, RobotId};
use forage_core::metrics::EndReason;
use forage_core::mission::change::ChangeError;
use forage_core::scenario::{Change, TeamKind};
use forage_core::Simulation;

#[test]
fn a_puck_dropped_after_the_end_reopens_the_mission_and_is_delivered() {
    let mut sim = Simulation::new(mission(2, &[3], false, TeamKind::Homogeneous, 4)).unwrap();
    let first = sim.run();
    assert_eq!(first.mission.end_reason, EndReason::AllDelivered);
    sim.inject(Change::AddPucks(pucks_at(0, &[(12.0, 12.0)])))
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
    let outside = sim.inject(Change::AddPucks(pucks_at(0, &[(40.0, 12.0)])));
    assert_eq!(outside, Err(ChangeError::OutsideArena(Vec2::new(40.0, 12.0))));
    assert_eq!(
        outside.unwrap_err().to_string(),
        "(40.00, 12.00) is outside the arena"
    );
    let kind = sim.inject(Change::AddPucks(pucks_at(5, &[(10.0, 12.0)])));
    assert_eq!(
        kind.unwrap_err().to_string(),
        "there is no kind 5; the only kind is 0"
    );
    // Kinds are counted from 0, and the message gives the last one.
    let mut three = Simulation::new(mission(2, &[3, 3, 3], false, TeamKind::Homogeneous, 4)).unwrap();
    let e = three.inject(Change::AddPucks(pucks_at(3, &[(10.0, 12.0)])));
    assert_eq!(e.unwrap_err().to_string(), "there is no kind 3; kinds are 0 to 2");
    let names: Vec<String> = three.world().kinds.as_slice().to_vec();
    assert_eq!(
        forage_core::mission::change::kind_named(&three, &names[2]),
        Ok(KindId(2))
    );
    assert_eq!(
        forage_core::mission::change::kind_named(&three, "mauve")
            .unwrap_err()
            .to_string(),
        format!("there is no kind `mauve`; kinds are {}", names.join(", "))
    );
    let mut heavy = pucks_at(0, &[(10.0, 12.0)]);
    heavy.size = 9.0;
    assert!(sim
        .inject(Change::AddPucks(heavy))
        .unwrap_err()
        .to_string()
        .contains("capacity"));
    assert!(sim
        .inject(Change::FailRobot { robot: RobotId(9) })
        .unwrap_err()
        .to_string()
        .contains("no robot 9"));
    assert_eq!(sim.world().pucks.len(), before);
}

/// `Simulation::inject` is the one check of a live change: each refusal is
/// its own `ChangeError`, with the message the viewer and Python show, and
/// leaves the mission exactly as it was.
#[test]
fn every_refusal_is_typed_and_changes_nothing() {
    use forage_core::geom::{Obstacle, Rect};
    let mut sim = Simulation::new(mission(2, &[3], false, TeamKind::Homogeneous, 4)).unwrap();
    for _ in 0..20 {
        sim.step();
    }
    let wall = Obstacle::Rect {
        rect: Rect {
            min: Vec2::new(20.0, 20.0),
            max: Vec2::new(22.0, 22.0),
        },
    };
    assert_eq!(sim.inject(Change::AddObstacle(wall)), Ok(None));
    assert_eq!(sim.inject(Change::FailRobot { robot: RobotId(1) }), Ok(None));
    let before = format!("{:?}", sim.world());
    let puck = |x: f64, y: f64| Change::AddPucks(pucks_at(0, &[(x, y)]));
    let mut flat = pucks_at(0, &[(10.0, 10.0)]);
    flat.radius = 0.0;
    let circle = |x: f64, y: f64, radius: f64| {
        Change::AddObstacle(Obstacle::Circle {
            centre: Vec2::new(x, y),
            radius,
        })
    };
    let cases = [
        (
            puck(f64::NAN, 3.0),
            ChangeError::PositionNotANumber,
            "the puck position is not a number",
        ),
        (
            Change::AddPucks(flat),
            ChangeError::PuckNotPositive,
            "puck radius and size must be greater than 0",
        ),
        (
            puck(21.0, 21.0),
            ChangeError::InsideObstacle(Vec2::new(21.0, 21.0)),
            "(21.00, 21.00) is inside an obstacle",
        ),
        (
            circle(30.5, 15.0, 1.0),
            ChangeError::BadObstacle,
            "an obstacle must have a positive size and lie inside the arena",
        ),
        (
            circle(10.0, 15.0, 0.0),
            ChangeError::BadObstacle,
            "an obstacle must have a positive size and lie inside the arena",
        ),
        (
            circle(15.5, 3.0, 1.0),
            ChangeError::ObstacleOverHome,
            "an obstacle must not cover a home",
        ),
        (
            Change::FailRobot { robot: RobotId(1) },
            ChangeError::RobotFailed(RobotId(1)),
            "fail_robot: robot 1 has already failed",
        ),
        (
            Change::SetKindFractions {
                fractions: vec![0.5],
                redraw: true,
            },
            ChangeError::KindFractions { kinds: 1 },
            "kind fractions must be 1 numbers in [0, 1] summing to 1",
        ),
    ];
    for (action, want, message) in cases {
        let got = sim
            .inject(action.clone())
            .expect_err(&format!("{action:?} was accepted"));
        assert_eq!(got, want);
        assert_eq!(got.to_string(), message);
        assert_eq!(
            format!("{:?}", sim.world()),
            before,
            "{action:?} changed the world"
        );
    }
    // A mission that ran out of time takes no more changes.
    let mut sc = mission(2, &[3], false, TeamKind::Homogeneous, 4);
    sc.max_time = 2.0;
    let mut sim = Simulation::new(sc).unwrap();
    assert_eq!(sim.run().mission.end_reason, EndReason::MaxTime);
    let e = sim.inject(puck(10.0, 10.0)).unwrap_err();
    assert_eq!(e, ChangeError::Ended(EndReason::MaxTime));
    assert_eq!(
        e.to_string(),
        "the mission has ended (max_time); restart to run it again"
    );
}

/// An obstacle over a robot that finds no free place anywhere is added all
/// the same, with a warning (not refused: the world has changed, so a
/// session keeps it and its saved file reproduces the run).
#[test]
fn an_obstacle_that_traps_a_robot_is_added_with_a_warning() {
    use forage_core::geom::{Obstacle, Rect};
    use forage_core::scenario::{Arena, HomeSpec};
    let mut sc = mission(1, &[1], false, TeamKind::Homogeneous, 4);
    sc.arena = Arena {
        width: 4.0,
        height: 4.0,
        start: Vec2::new(2.0, 1.5),
    };
    sc.homes = vec![HomeSpec::disc("home", Vec2::new(0.5, 3.5), 0.5)];
    sc.pucks = vec![pucks_at(0, &[(3.0, 1.0)])];
    let mut sim = Simulation::new(sc).unwrap();
    // Leaves a strip 1.1 m high along the north wall: room for the puck,
    // none for the robot (0.7 m radius).
    let slab = Obstacle::Rect {
        rect: Rect {
            min: Vec2::new(0.01, 0.01),
            max: Vec2::new(3.99, 2.9),
        },
    };
    let warning = sim.inject(Change::AddObstacle(slab)).unwrap();
    assert_eq!(warning.as_deref(), Some("robot 0 is trapped by the new obstacle"));
    assert_eq!(sim.world().obstacles.as_slice(), [slab]);
    assert!(
        sim.world().pucks[PuckId(0)].pos.y >= 2.9 + 0.3 - 1e-9,
        "the puck moved out from under it"
    );
}
