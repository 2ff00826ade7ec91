//! MissionLab 7.0's rules as separate scenario fields: MoveTo's target
//! range, PickUp's range, robots that pass through each other, avoidance
//! of walls and obstacles only. Each is checked against the default it
//! replaces, in a world small enough to predict.

mod common;

use common::{pucks_at, world_errors};
use forage_core::fsa::{Behaviour, Condition, Fsa, State, Transition};
use forage_core::geom::Vec2;
use forage_core::scenario::*;
use forage_core::Simulation;

/// A machine that starts in `first` (MoveToObject or PickUp) and stops
/// once it holds a puck: Start -> `first` (Always); MoveToObject -> PickUp
/// on NearObject; PickUp -> Done (Stop) once holding.
fn machine(first: Behaviour) -> Fsa {
    let state = |name: &str, behaviour| State {
        name: name.into(),
        behaviour,
    };
    let go = |from: &str, to: &str, when: &str| Transition {
        from: from.into(),
        to: to.into(),
        when: Condition::parse(when).unwrap(),
    };
    let mut states = vec![state("Start", Behaviour::Start)];
    let mut transitions = Vec::new();
    if first == Behaviour::MoveToObject {
        states.push(state("Go", Behaviour::MoveToObject));
        transitions.push(go("Start", "Go", "Always"));
        transitions.push(go("Go", "Take", "NearObject"));
    } else {
        transitions.push(go("Start", "Take", "Always"));
    }
    states.push(state("Take", Behaviour::PickUp));
    states.push(state("Done", Behaviour::Stop));
    transitions.push(go("Take", "Done", "HoldingObject"));
    Fsa {
        name: "literal-test".into(),
        states,
        transitions,
    }
}

/// One robot at (5, 10) in a 40 x 20 m arena, nothing wandering (a robot
/// without a target stands still), `pucks` of kind 0, a home far away.
fn world(first: Behaviour, pucks: &[(f64, f64)]) -> Scenario {
    let mut sc = common::mission(1, &[0], false, TeamKind::Homogeneous, 1);
    sc.arena.width = 40.0;
    sc.arena.height = 20.0;
    sc.arena.start = Vec2::new(5.0, 10.0);
    sc.homes[0].place_at(Vec2::new(37.0, 17.0));
    sc.pucks = vec![pucks_at(0, pucks)];
    sc.motion.wander_gain = 0.0;
    sc.robots.body.sensor_range = 8.0;
    sc.robots.fsa = machine(first);
    sc.max_time = 60.0;
    sc
}

/// Steps until the robot holds a puck (its id) or `max_s` pass.
fn grasped_within(sc: Scenario, max_s: f64) -> Option<usize> {
    let mut sim = Simulation::new(sc).unwrap();
    while sim.time() < max_s && sim.ended().is_none() {
        sim.step();
        if let Some(p) = sim.world().robots.as_slice()[0].carrying {
            return Some(p.index());
        }
    }
    None
}

/// A puck 20 m away: beyond the 8 m sensor, within MissionLab's 1000 m
/// MoveTo range. The default robot never learns of it and stands still;
/// with the target range it drives there (19.0 m to the grasp at 1 m/s)
/// and picks it up.
#[test]
fn moveto_heads_for_a_puck_beyond_sensing_within_the_target_range() {
    let far = [(25.0, 10.0)];
    let sc = world(Behaviour::MoveToObject, &far);
    assert_eq!(grasped_within(sc.clone(), 60.0), None, "default: out of sight");
    let mut sim = Simulation::new(sc.clone()).unwrap();
    sim.advance(600);
    assert_eq!(sim.world().robots.as_slice()[0].pos, Vec2::new(5.0, 10.0));

    let mut literal = sc.clone();
    literal.robots.body.target_range = Some(defaults::MISSIONLAB_TARGET_RANGE);
    let mut sim = Simulation::new(literal.clone()).unwrap();
    let mut t = None;
    while sim.time() < 60.0 && t.is_none() {
        sim.step();
        if sim.world().robots.as_slice()[0].carrying.is_some() {
            t = Some(sim.time());
        }
    }
    // Edge to edge 20 - 0.7 - 0.3 = 19 m, grasped within reach 0.1 m.
    let t = t.expect("the literal robot reaches the puck at 20 m");
    assert!((18.5..=20.5).contains(&t), "grasped at t = {t}");

    // A target range short of the puck's distance does not reach it.
    let mut short = sc;
    short.robots.body.target_range = Some(19.0);
    assert_eq!(grasped_within(short, 60.0), None);
}

/// MissionLab's PickUp takes the nearest object whose edge is within 1.0 m
/// of the robot's centre, target or not: a robot that starts in PickUp
/// grasps a puck whose edge is 0.9 m away and not one 1.1 m away; without
/// the range it grasps nothing (it has no target). Of two within range it
/// takes the nearer.
#[test]
fn pickup_takes_the_nearest_puck_within_its_range() {
    // The robot (radius 0.7) at x = 5; a puck (radius 0.3) `edge` m from
    // its centre, to the right (or, negative, to the left).
    let (x0, r) = (5.0, 0.3);
    let at = |edge: f64| (x0 + edge + edge.signum() * r, 10.0);
    let with_range = |pucks: &[(f64, f64)], range: Option<f64>| {
        let mut sc = world(Behaviour::PickUp, pucks);
        sc.robots.body.pickup_range = range;
        grasped_within(sc, 2.0)
    };
    let ml = Some(defaults::MISSIONLAB_PICKUP_RANGE);
    assert_eq!(with_range(&[at(0.9)], ml), Some(0));
    assert_eq!(with_range(&[at(1.1)], ml), None);
    assert_eq!(
        with_range(&[at(0.9)], None),
        None,
        "no range: no target, no grasp"
    );
    assert_eq!(with_range(&[at(0.9), at(-0.75)], ml), Some(1), "the nearer");
    assert_eq!(with_range(&[at(0.75), at(-0.9)], ml), Some(0), "the nearer");
}

/// Two robots driving head-on along y = 10 for pucks behind each other (a
/// heterogeneous team: robot 0 takes red, robot 1 green). With robot
/// collisions off and avoidance of robots off they overlap and nothing
/// pushes either off its line; solid robots that avoid each other never
/// overlap.
#[test]
fn robots_pass_through_each_other_only_without_collisions() {
    let head_on = |collide: bool| {
        let mut sc = world(Behaviour::MoveToObject, &[]);
        sc.kinds.push(KindSpec {
            name: "green".into(),
            colour: "#2ca02c".into(),
        });
        sc.robots.kind = TeamKind::Heterogeneous;
        sc.robots.switch = Switch::Never;
        sc.pucks = vec![pucks_at(0, &[(36.0, 10.0)]), pucks_at(1, &[(4.0, 10.0)])];
        sc.arena.start = Vec2::new(10.0, 10.0);
        sc.robots.body.target_range = Some(1000.0);
        if !collide {
            sc.physics.contacts = Contacts::StaticOnly;
            sc.motion.avoid_robots = false;
        }
        let mut sim = Simulation::new(sc).unwrap();
        sim.inject(Change::AddRobots {
            count: 1,
            near: Vec2::new(30.0, 10.0),
        })
        .unwrap();
        let rs = &sim.world().robots;
        assert_eq!(rs.len(), 2);
        assert_eq!(
            (rs.as_slice()[0].pos, rs.as_slice()[1].pos),
            (Vec2::new(10.0, 10.0), Vec2::new(30.0, 10.0))
        );
        let mut closest = f64::INFINITY;
        let mut off_line: f64 = 0.0;
        for _ in 0..300 {
            sim.step();
            let w = sim.world();
            let (a, b) = (w.robots.as_slice()[0].pos, w.robots.as_slice()[1].pos);
            closest = closest.min(a.dist(b));
            off_line = off_line.max((a.y - 10.0).abs()).max((b.y - 10.0).abs());
            let errs = world_errors(w, sim.scenario().physics.contacts, 0.0);
            assert!(errs.is_empty(), "t = {}: {errs:?}", sim.time());
        }
        let w = sim.world();
        let (a, b) = (w.robots.as_slice()[0].pos, w.robots.as_slice()[1].pos);
        (closest, off_line, a.x > b.x)
    };
    let (closest, off_line, crossed) = head_on(false);
    assert!(closest < 0.2, "they overlap: closest centres {closest} m");
    assert_eq!(off_line, 0.0, "no separation force");
    assert!(crossed, "each passed through the other");

    let (closest, _, _) = head_on(true);
    assert!(closest >= 1.4 - 1e-6, "solid robots never overlap: {closest} m");
    assert!(
        closest < 3.4,
        "they met, within each other's avoidance: {closest} m"
    );
}
