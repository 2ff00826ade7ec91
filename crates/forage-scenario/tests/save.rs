//! A saved live session round-trips: written, parsed and validated, it is
//! the scenario it came from with its seed and the changes as events.

use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::id::{KindId, RobotId};
use forage_core::scenario::{defaults, Change, Event, Placement, PuckGroup, Scenario};
use forage_scenario::save::{session_toml, MAX_SEED};
use proptest::prelude::*;

/// A change as a session makes one: what the viewer's or a program's
/// user asks for.
#[derive(Clone, Debug)]
enum Ask {
    AddPuck { kind: usize, x: f64, y: f64 },
    AddObstacle(Obstacle),
    AddRobots { count: usize, x: f64, y: f64 },
    FailRobot(usize),
    Fractions { first: f64, redraw: bool },
}

/// The change `ask` becomes, worked out here from the scenario's own puck
/// groups (the first group of the kind gives an added puck's look).
fn change(sc: &Scenario, ask: &Ask) -> Change {
    match *ask {
        Ask::AddPuck { kind, x, y } => {
            let kind = KindId::new(kind);
            let g = sc.pucks.iter().find(|g| g.kind == kind);
            let c = Change::AddPucks(PuckGroup {
                kind,
                shape: g.map_or(defaults::PUCK_SHAPE, |g| g.shape),
                size: g.map_or(defaults::PUCK_SIZE, |g| g.size),
                radius: g.map_or(defaults::PUCK_RADIUS, |g| g.radius),
                placement: Placement::At(vec![Vec2::new(x, y)]),
            });
            // The viewer's and Python's "add a puck" makes the same.
            assert_eq!(Change::add_puck(sc, kind, Vec2::new(x, y)), c);
            c
        }
        Ask::AddObstacle(o) => Change::AddObstacle(o),
        Ask::AddRobots { count, x, y } => Change::AddRobots {
            count,
            near: Vec2::new(x, y),
        },
        Ask::FailRobot(robot) => Change::FailRobot {
            robot: RobotId::new(robot),
        },
        Ask::Fractions { first, redraw } => {
            // The first kind `first`, the others sharing the rest.
            let k = sc.kinds.len();
            let fractions = match k {
                1 => vec![1.0],
                _ => (0..k)
                    .map(|i| {
                        if i == 0 {
                            first
                        } else {
                            (1.0 - first) / (k - 1) as f64
                        }
                    })
                    .collect(),
            };
            Change::SetKindFractions { fractions, redraw }
        }
    }
}

/// `example-events` keeps its events as `[[events]]`; the same file with
/// them as an inline array, and `e4-homogeneous` with none, cover the
/// writer's three cases.
fn sources() -> Vec<(String, String)> {
    let events = forage_scenario::source_text("example-events").unwrap();
    let inline = {
        let mut doc: toml_edit::DocumentMut = events.parse().unwrap();
        let tables = doc["events"].as_array_of_tables().unwrap().clone();
        let mut a = toml_edit::Array::new();
        for t in tables.iter() {
            a.push(toml_edit::Value::InlineTable(t.clone().into_inline_table()));
        }
        doc["events"] = toml_edit::value(a);
        doc.to_string()
    };
    vec![
        (
            "e4-homogeneous".into(),
            forage_scenario::source_text("e4-homogeneous").unwrap(),
        ),
        ("example-events".into(), events),
        ("inline-events".into(), inline),
    ]
}

fn an_ask() -> impl Strategy<Value = Ask> {
    prop_oneof![
        (0usize..3, 4.0f64..27.0, 4.0f64..26.0).prop_map(|(kind, x, y)| Ask::AddPuck { kind, x, y }),
        (6.0f64..24.0, 6.0f64..24.0, 0.1f64..3.0).prop_map(|(x, y, radius)| Ask::AddObstacle(
            Obstacle::Circle {
                centre: Vec2::new(x, y),
                radius
            }
        )),
        (1.0f64..25.0, 1.0f64..25.0, 0.1f64..5.0, 0.1f64..4.0).prop_map(|(x, y, w, h)| Ask::AddObstacle(
            Obstacle::Rect {
                rect: Rect {
                    min: Vec2::new(x, y),
                    max: Vec2::new(x + w, y + h),
                },
            }
        )),
        (1usize..4, 4.0f64..27.0, 4.0f64..26.0).prop_map(|(count, x, y)| Ask::AddRobots { count, x, y }),
        (0usize..6).prop_map(Ask::FailRobot),
        (0.0f64..1.0, any::<bool>()).prop_map(|(first, redraw)| Ask::Fractions { first, redraw }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_saved_session_reads_back_as_the_scenario_and_its_changes(
        source in 0usize..3,
        seed in 0..=MAX_SEED,
        asks in proptest::collection::vec((0u8..3, an_ask()), 0..8),
    ) {
        let (name, text) = &sources()[source];
        let mut sc = forage_scenario::parse_str(text, name).unwrap();
        sc.seed = seed;
        // Changes as a session makes them: in time order, each robot failed once,
        // pucks clear of the file's obstacles (the file's rule for events).
        let mut at = 0.0;
        let mut failed: Vec<usize> = sc
            .events
            .iter()
            .filter_map(|e| match e.change {
                Change::FailRobot { robot } => Some(robot.index()),
                _ => None,
            })
            .collect();
        let mut changes = Vec::new();
        for (dt, a) in asks {
            at += 10.0 * f64::from(dt); // often at the same time as a file's event
            match a {
                Ask::FailRobot(r) if failed.contains(&r) || r >= sc.robots.count => continue,
                Ask::FailRobot(r) => failed.push(r),
                Ask::AddPuck { kind, .. } if kind >= sc.kinds.len() => continue,
                Ask::AddPuck { x, y, .. } if sc.obstacles.iter().any(|o| o.surface(Vec2::new(x, y)).0 < 1.0) => continue,
                _ => {}
            }
            changes.push((at, change(&sc, &a)));
        }
        let saved = session_toml(text, name, &sc, &changes).unwrap();
        let back = forage_scenario::parse_str(&saved, name)
            .map_err(|e| TestCaseError::fail(format!("the saved file does not validate:\n{e}\n{saved}")))?;
        let mut want = sc.clone();
        let mut events: Vec<Event> = changes
            .iter()
            .map(|(at, change)| Event { at: *at, change: change.clone() })
            .collect();
        events.extend(sc.events.iter().cloned());
        events.sort_by(|a, b| a.at.total_cmp(&b.at)); // stable: changes first on ties
        want.events = events;
        prop_assert_eq!(back, want);
        // The user's text is kept: its first line and comments survive.
        let first = text.lines().next().unwrap();
        prop_assert!(saved.contains(first), "{}", saved);
    }
}

#[test]
fn a_seed_a_file_cannot_hold_is_refused() {
    let text = forage_scenario::source_text("e4-homogeneous").unwrap();
    let mut sc = forage_scenario::parse_str(&text, "e4").unwrap();
    sc.seed = MAX_SEED + 1;
    assert_eq!(
        session_toml(&text, "e4", &sc, &[]),
        Err(format!(
            "seed {} is too large to save in a scenario file; use a seed from 0 to {MAX_SEED}",
            MAX_SEED + 1
        ))
    );
    sc.seed = MAX_SEED;
    let saved = session_toml(&text, "e4", &sc, &[]).unwrap();
    assert_eq!(forage_scenario::parse_str(&saved, "e4").unwrap().seed, MAX_SEED);
}
