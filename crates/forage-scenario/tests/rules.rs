//! A change is held to one set of rules (`forage_core::mission::change::rules`)
//! whether it is a file's `[[events]]` entry or a live change: for pucks and
//! obstacles on and around the arena's walls and the obstacles' edges, the
//! file validator accepts the event exactly when the live check accepts the
//! same change at the start of the mission.

use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::id::KindId;
use forage_core::mission::change::rules;
use forage_core::scenario::Change;
use forage_core::Simulation;
use proptest::prelude::*;

/// example-obstacles (31 x 30 m, circles and rectangles, homes in three
/// corners) with one event at t = 1 s whose action is `action`.
fn with_event(action: &str) -> Result<forage_core::Scenario, forage_scenario::Diagnostics> {
    let mut text = forage_scenario::source_text("example-obstacles").unwrap();
    text.push_str(&format!("\n[[events]]\nat = 1.0\n{action}\n"));
    forage_scenario::parse_str(&text, "rules.toml")
}

fn live(change: Change) -> bool {
    let (sc, _) = forage_scenario::load("example-obstacles").unwrap();
    let mut sim = Simulation::new(sc).unwrap();
    let ok = sim.mission().check(&change).is_ok();
    // A refusal leaves the mission as it was; an acceptance is carried out.
    let before = (sim.world().pucks.len(), sim.world().obstacles.len());
    let applied = sim.inject(change).is_ok();
    assert_eq!(applied, ok, "inject agrees with check");
    if !ok {
        assert_eq!((sim.world().pucks.len(), sim.world().obstacles.len()), before);
    }
    ok
}

/// A coordinate on a wall or an obstacle's edge, or a hair either side.
fn near(edges: &'static [f64]) -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::sample::select(edges),
        (proptest::sample::select(edges), -1e-9f64..1e-9).prop_map(|(e, d)| e + d),
        (proptest::sample::select(edges), -0.6f64..0.6).prop_map(|(e, d)| e + d),
        -1.0f64..32.0,
    ]
}

/// Where the walls (less a puck's radius 0.3 or 0.5), the circles' and the
/// rectangles' edges are in example-obstacles.
const EDGES: &[f64] = &[
    0.0, 0.3, 0.5, 30.0, 30.5, 30.7, 31.0, 29.5, 29.7, 7.0, 8.0, 9.0, 11.0, 14.0, 17.0, 19.0, 20.0, 21.0,
    22.0, 24.0,
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn a_puck_is_held_to_the_same_rules_in_a_file_and_live(
        x in near(EDGES),
        y in near(EDGES),
        radius in prop_oneof![Just(0.3), Just(0.5)],
    ) {
        let file = with_event(&format!(
            "add_pucks = {{ kind = \"red\", radius = {radius:?}, positions = [[{x:?}, {y:?}]] }}"
        ));
        let sc = forage_scenario::parse_str(&forage_scenario::source_text("example-obstacles").unwrap(), "e").unwrap();
        let mut change = Change::add_puck(&sc, KindId(0), Vec2::new(x, y));
        if let Change::AddPucks(g) = &mut change {
            g.radius = radius;
            g.size = 1.0;
        }
        let file_ok = file.is_ok();
        prop_assert_eq!(file_ok, live(change), "puck of radius {} at ({:?}, {:?}): {:?}", radius, x, y, file.err().map(|e| e.to_string()));
    }

    #[test]
    fn an_obstacle_is_held_to_the_same_rules_in_a_file_and_live(
        x in near(EDGES),
        y in near(EDGES),
        w in prop_oneof![Just(0.0), -0.5f64..4.0],
        h in 0.1f64..4.0,
        circle in any::<bool>(),
    ) {
        let (action, o) = if circle {
            (
                format!("add_obstacle = {{ circle = {{ centre = [{x:?}, {y:?}], radius = {h:?} }} }}"),
                Obstacle::Circle { centre: Vec2::new(x, y), radius: h },
            )
        } else {
            (
                format!("add_obstacle = {{ rect = {{ min = [{x:?}, {y:?}], max = [{:?}, {:?}] }} }}", x + w, y + h),
                Obstacle::Rect { rect: Rect { min: Vec2::new(x, y), max: Vec2::new(x + w, y + h) } },
            )
        };
        // A live obstacle must also keep off the homes, a file's event need
        // not (a difference the validator keeps so that no file's verdict
        // changes): such cases are left out. Whether an obstacle covers a
        // home is only asked of a sound one (both checks refuse the rest
        // first; a rectangle with min > max has no nearest point).
        let (sc, _) = forage_scenario::load("example-obstacles").unwrap();
        let sound = rules::obstacle(&o, &sc.arena.rect()).is_ok();
        prop_assume!(!(sound && sc.homes.iter().any(|h| rules::covers_home(&o, &h.region))));
        let file = with_event(&action);
        let file_ok = file.is_ok();
        prop_assert_eq!(file_ok, live(Change::AddObstacle(o)), "{}: {:?}", action, file.err().map(|e| e.to_string()));
    }
}

#[test]
fn kind_fractions_are_held_to_the_same_tolerance_in_a_file_and_live() {
    for (red, green, blue) in [
        (0.5, 0.25, 0.25),
        (0.5, 0.25, 0.25 + 0.9e-6),
        (0.5, 0.25, 0.25 + 1.1e-6),
        (0.5, 0.25, 0.25 - 1.1e-6),
        (1.0, 0.0, 0.0),
        (1.0 + 1e-7, 0.0, 0.0),
        (0.6, 0.6, -0.2),
    ] {
        let file = with_event(&format!(
            "kind_fractions = {{ red = {red:?}, green = {green:?}, blue = {blue:?} }}"
        ));
        let change = Change::SetKindFractions {
            fractions: vec![red, green, blue],
            redraw: false,
        };
        assert_eq!(
            file.is_ok(),
            live(change),
            "{red} {green} {blue}: {:?}",
            file.err().map(|e| e.to_string())
        );
    }
}
