//! Live sessions: changes made while the mission runs are kept as timed
//! events, and the saved scenario reproduces the session exactly.

use forage_core::geom::{Obstacle, Vec2};
use forage_core::id::{KindId, RobotId};
use forage_core::scenario::Change;
use forage_core::Simulation;
use forage_view::replay::{self, RecordOptions, Replay};
use forage_view::session::{rect_obstacle, Session};

/// The change a page's "add a puck of `kind` at (x, y)" makes.
fn puck(s: &Session, kind: u32, x: f64, y: f64) -> Change {
    Change::add_puck(s.sim().scenario(), KindId(kind), Vec2::new(x, y))
}

/// The change a page's "fail robot `r`" makes.
fn fail(r: u32) -> Change {
    Change::FailRobot { robot: RobotId(r) }
}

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
        s.apply(puck(&s, 1, 15.5, 15.0)).unwrap();
        assert_eq!(s.sim().world().pucks.len(), total + 1, "the total rises by one");
        steps(&mut s, 101);
        s.apply(Change::AddObstacle(rect_obstacle(
            Vec2::new(11.0, 19.5),
            Vec2::new(9.0, 21.0),
        )))
        .unwrap();
        steps(&mut s, 57);
        s.apply(fail(2)).unwrap();
        s.apply(Change::AddObstacle(Obstacle::Circle {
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
    s.apply(puck(&s, 0, 10.0, 10.0)).unwrap();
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
        (puck(&s, 9, 10.0, 10.0), "kind"),
        (puck(&s, 0, -3.0, 10.0), "outside the arena"),
        (puck(&s, 0, f64::NAN, 10.0), "not a number"),
        (fail(99), "robot 99"),
        (
            Change::AddObstacle(rect_obstacle(Vec2::new(-5.0, 1.0), Vec2::new(3.0, 4.0))),
            "inside the arena",
        ),
        (
            Change::AddObstacle(Obstacle::Circle {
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
    s.apply(puck(&s, 2, 20.0, 20.0)).unwrap();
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
                header_crc: replay::header_crc(&b),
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

mod edit_sequences {
    use super::*;
    use forage_view::session::MAX_SEED;
    use proptest::prelude::*;

    #[derive(Clone, Debug)]
    enum Op {
        Steps(usize),
        /// Add a puck of a kind at (x, y).
        Puck(u32, f64, f64),
        Change(Change),
        Restart(u64),
    }

    fn op() -> impl Strategy<Value = Op> {
        let coord = -2.0f64..32.0;
        prop_oneof![
            (1usize..150).prop_map(Op::Steps),
            (0u32..3, coord.clone(), coord.clone()).prop_map(|(kind, x, y)| Op::Puck(kind, x, y)),
            (coord.clone(), coord.clone(), 0.2f64..4.0, 0.2f64..4.0).prop_map(|(x, y, w, h)| Op::Change(
                Change::AddObstacle(rect_obstacle(Vec2::new(x, y), Vec2::new(x + w, y + h)))
            )),
            (coord.clone(), coord, 0.1f64..2.0).prop_map(|(x, y, radius)| Op::Change(Change::AddObstacle(
                Obstacle::Circle {
                    centre: Vec2::new(x, y),
                    radius
                }
            ))),
            (0u32..4).prop_map(|r| Op::Change(fail(r))),
            prop_oneof![
                0u64..100,
                Just(MAX_SEED),
                Just(MAX_SEED + 1),
                Just(u64::MAX),
                any::<u64>()
            ]
            .prop_map(Op::Restart),
        ]
    }

    /// Applies `c`: kept if it was applied, gone without a trace if refused.
    fn kept_once_applied(s: &mut Session, c: Change) -> Result<(), TestCaseError> {
        let before = s.edits().len();
        match s.apply(c) {
            Ok(_) => prop_assert_eq!(s.edits().len(), before + 1),
            Err(_) => prop_assert_eq!(s.edits().len(), before),
        }
        s.flush();
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Whatever a user does, the saved session validates and runs the
        /// mission the live session ran; refused changes and seeds leave no trace.
        #[test]
        fn a_saved_session_always_loads_and_reproduces_the_run(ops in proptest::collection::vec(op(), 1..14)) {
            let mut s = session("e1-homogeneous");
            for o in ops {
                match o {
                    Op::Steps(n) => steps(&mut s, n),
                    Op::Puck(kind, x, y) => {
                        let c = puck(&s, kind, x, y);
                        kept_once_applied(&mut s, c)?;
                    }
                    Op::Change(c) => kept_once_applied(&mut s, c)?,
                    Op::Restart(seed) => {
                        let was = s.sim().scenario().seed;
                        match s.restart(seed) {
                            Ok(()) => prop_assert_eq!(s.sim().scenario().seed, seed),
                            Err(e) => {
                                prop_assert!(seed > MAX_SEED, "seed {} refused: {}", seed, e);
                                prop_assert!(e.contains("too large"), "{}", e);
                                prop_assert_eq!(s.sim().scenario().seed, was);
                            }
                        }
                    }
                }
            }
            while s.sim().ended().is_none() {
                s.step();
            }
            let toml = s.scenario_toml().unwrap();
            let sc = forage_scenario::parse_str(&toml, "session.toml")
                .map_err(|e| TestCaseError::fail(format!("the saved session does not validate:\n{e}\n{toml}")))?;
            prop_assert_eq!(sc.seed, s.sim().scenario().seed);
            let replayed = Simulation::new(sc).unwrap().run();
            let live = s.sim().report();
            prop_assert_eq!(
                serde_json::to_value(&replayed.mission).unwrap(),
                serde_json::to_value(&live.mission).unwrap(),
                "the saved session runs another mission:\n{}", toml
            );
            prop_assert_eq!(replayed.deliveries, live.deliveries);
        }
    }
}
