//! Live sessions: changes made while the mission runs are kept as timed
//! events, and the saved scenario reproduces the session exactly.

use forage_core::geom::{Obstacle, Vec2};
use forage_core::Simulation;
use forage_view::replay::{self, RecordOptions, Replay};
use forage_view::session::{rect_obstacle, Edit, Session};

fn session(name: &str) -> Session {
    let (sc, text) = forage_scenario::load(name).unwrap();
    Session::new(sc, text, name, RecordOptions { every: 3 }).unwrap()
}

fn steps(s: &mut Session, n: usize) {
    for _ in 0..n {
        s.step();
    }
}

#[test]
fn saved_session_reproduces_the_run() {
    for name in ["e4-homogeneous", "example-events"] {
        let mut s = session(name);
        steps(&mut s, 300);
        let total = s.sim().world().pucks.len();
        s.apply(Edit::AddPuck {
            kind: 1,
            x: 15.5,
            y: 15.0,
        })
        .unwrap();
        assert_eq!(s.sim().world().pucks.len(), total + 1, "the total rises by one");
        steps(&mut s, 101);
        s.apply(Edit::AddObstacle(rect_obstacle(
            Vec2::new(11.0, 19.5),
            Vec2::new(9.0, 21.0),
        )))
        .unwrap();
        steps(&mut s, 57);
        s.apply(Edit::FailRobot(2)).unwrap();
        s.apply(Edit::AddObstacle(Obstacle::Circle {
            centre: Vec2::new(20.0, 8.0),
            radius: 1.0,
        }))
        .unwrap();
        while s.sim().ended().is_none() {
            s.step();
        }
        assert_eq!(s.edits().len(), 4);
        let toml = s.scenario_toml().unwrap();
        assert!(toml.contains("fail_robot = 2"), "{toml}");
        let sc = forage_scenario::parse_str(&toml, "session.toml")
            .unwrap_or_else(|e| panic!("the saved scenario does not validate:\n{e}\n{toml}"));
        let mut again = Simulation::new(sc).unwrap();
        let replayed = again.run();
        let live = s.sim().report();
        assert_eq!(
            serde_json::to_value(&replayed.mission).unwrap(),
            serde_json::to_value(&live.mission).unwrap(),
            "{name}: the saved scenario runs the same mission"
        );
        assert_eq!(replayed.deliveries, live.deliveries, "{name}: same deliveries");
        // The added puck was delivered.
        assert!(
            live.deliveries.iter().any(|d| d.puck == total),
            "{name}: added puck delivered"
        );
    }
}

#[test]
fn a_restart_takes_a_new_seed_and_drops_the_changes() {
    let mut s = session("e1-homogeneous");
    steps(&mut s, 50);
    s.apply(Edit::AddPuck {
        kind: 0,
        x: 10.0,
        y: 10.0,
    })
    .unwrap();
    s.restart(9).unwrap();
    assert_eq!(s.sim().scenario().seed, 9);
    assert_eq!(s.sim().steps(), 0);
    assert!(s.edits().is_empty());
    assert!(s.scenario_toml().unwrap().contains("seed = 9"));
}

#[test]
fn bad_changes_are_refused_with_a_reason() {
    let mut s = session("e4-homogeneous");
    steps(&mut s, 10);
    let cases = [
        (
            Edit::AddPuck {
                kind: 9,
                x: 10.0,
                y: 10.0,
            },
            "kind",
        ),
        (
            Edit::AddPuck {
                kind: 0,
                x: -3.0,
                y: 10.0,
            },
            "outside the arena",
        ),
        (
            Edit::AddPuck {
                kind: 0,
                x: f64::NAN,
                y: 10.0,
            },
            "not a number",
        ),
        (Edit::FailRobot(99), "robot 99"),
        (
            Edit::AddObstacle(rect_obstacle(Vec2::new(-5.0, 1.0), Vec2::new(3.0, 4.0))),
            "inside the arena",
        ),
        (
            Edit::AddObstacle(Obstacle::Circle {
                centre: Vec2::new(2.5, 27.0),
                radius: 1.0,
            }),
            "home",
        ),
    ];
    for (e, want) in cases {
        let err = s.apply(e.clone()).expect_err(&format!("{e:?} was accepted"));
        assert!(err.contains(want), "{e:?}: {err}");
    }
    assert!(s.edits().is_empty());
}

#[test]
fn the_live_recording_is_a_valid_replay_at_any_moment() {
    let mut s = session("e4-homogeneous");
    steps(&mut s, 200);
    s.apply(Edit::AddPuck {
        kind: 2,
        x: 20.0,
        y: 20.0,
    })
    .unwrap();
    steps(&mut s, 10);
    // What a page has received so far, plus an end record, reads back.
    let bytes = s.bytes().to_vec();
    assert!(
        Replay::from_bytes(bytes.clone(), "live").is_err(),
        "no end record yet"
    );
    let r = Replay::from_bytes(
        {
            let mut b = bytes;
            b.extend_from_slice(&replay::end_record(&replay::EndInfo {
                steps: 210,
                time: 21.0,
                end_reason: "interrupted".into(),
                delivered: 0,
                pucks: 55,
                robots: 6,
                frames: Some(s.frames()),
            }));
            b
        },
        "live",
    )
    .unwrap();
    let mut it = r.states();
    let mut last = None;
    while let Some(f) = it.next_state() {
        last = Some(f.clone());
    }
    assert_eq!(last.unwrap().pucks.len(), 55);
}
