//! The step's hand-worked cases: a mission set up by hand, then stepped.

use super::*;
use crate::allocation::MaxPriority;
use crate::geom::Vec2;
use crate::id::RobotId;
use crate::robot::fsa;
use crate::scenario::*;

/// Two robots and nothing to forage in an open 31 x 30 m arena, base at
/// (20, 15): robot 0 is put at `a` heading home (ReturnHome), robot 1
/// parked (Stop) at `b`. Stepped by a pipeline made after the robots
/// were put in place.
struct TwoRobots {
    mission: Mission,
    pipeline: Pipeline,
}

impl TwoRobots {
    fn step(&mut self) {
        self.pipeline.step(&mut self.mission, &MaxPriority);
    }
    fn world(&self) -> &crate::world::World {
        &self.mission.world
    }
    fn report(&self) -> crate::Report {
        crate::metrics::report(&self.mission)
    }
}

fn two_robots(a: Vec2, b: Vec2) -> TwoRobots {
    let sc = Scenario {
        name: "two".into(),
        description: String::new(),
        seed: 1,
        dt: 0.1,
        max_time: 100.0,
        arena: Arena {
            width: 31.0,
            height: 30.0,
            start: Vec2::new(20.0, 15.0),
        },
        physics: defaults::physics(),
        motion: defaults::motion(),
        kinds: vec![KindSpec {
            name: "red".into(),
            colour: "#d62728".into(),
        }],
        homes: vec![HomeSpec {
            name: "home".into(),
            region: crate::geom::Region::Disc {
                centre: Vec2::new(28.0, 27.0),
                radius: 1.5,
            },
            accepts: None,
        }],
        obstacles: vec![],
        pucks: vec![],
        robots: Team {
            count: 2,
            kind: TeamKind::Homogeneous,
            body: defaults::body(),
            switch: Switch::WhenExhausted,
            fsa: fsa::builtin("table-4.5").unwrap(),
        },
        allocation: AllocationSpec::new(Strategy::MaxPriority, Claims::Global),
        mission: MissionMode::Complete,
        pickup: crate::scenario::Pickup::Carry,
        events: vec![],
        tiles: Tiles::ONE,
        output: Default::default(),
    };
    let mut mission = Mission::new(sc).unwrap();
    let names = &mission.world.fsa.state_names;
    let home = names.iter().position(|n| n == "ReturnHome").unwrap();
    let stop = names.iter().position(|n| n == "Stop").unwrap();
    for (r, (pos, state)) in mission.world.robots.iter_mut().zip([(a, home), (b, stop)]) {
        r.pos = pos;
        r.state = state;
        r.state_since = 0.0;
    }
    TwoRobots {
        pipeline: Pipeline::new(&mission),
        mission,
    }
}

#[test]
fn interference_is_the_time_another_robot_cost_hand_worked() {
    // Robot 0 at (10, 15) drives to the base 10 m east at 1 m/s. Robot 1
    // stands 2.55 m ahead: surface gap 2.55 - 2 x 0.7 = 1.15 m, so its
    // repulsion is (2.0 - 1.15) / (2.0 - 0.3) = 0.5 (sphere of influence
    // 2 m, safety margin 0.3 m), straight back. Robot 0 drives
    // (1 - 0.5) = 0.5 m/s and makes 0.05 m of the 0.1 m it would have made
    // alone in the 0.1 s step: it lost 0.05 m at 1 m/s = 0.05 s, while
    // the proximity measure books the whole step, 0.1 s. Robot 1 is
    // parked and wanted to go nowhere: it lost nothing.
    let mut sim = two_robots(Vec2::new(10.0, 15.0), Vec2::new(12.55, 15.0));
    sim.step();
    let w = sim.world();
    assert!(
        (w.robots[RobotId(0)].pos.x - 10.05).abs() < 1e-12,
        "{:?}",
        w.robots[RobotId(0)].pos
    );
    let (m0, m1) = (&w.robots[RobotId(0)].metrics, &w.robots[RobotId(1)].metrics);
    assert!((m0.interference - 0.05).abs() < 1e-12, "{}", m0.interference);
    assert!((m0.proximity - 0.1).abs() < 1e-12, "{}", m0.proximity);
    assert_eq!((m1.interference, m1.proximity), (0.0, 0.0));
    let rep = sim.report();
    assert!((rep.mission.interference_s - 0.05).abs() < 1e-12);
    assert!((rep.mission.proximity_s - 0.1).abs() < 1e-12);

    // Out of the sphere of influence (gap 2.1 m): the full 0.1 m, nothing lost.
    let mut sim = two_robots(Vec2::new(10.0, 15.0), Vec2::new(13.5, 15.0));
    sim.step();
    let w = sim.world();
    assert!((w.robots[RobotId(0)].pos.x - 10.1).abs() < 1e-12);
    assert_eq!(
        (
            w.robots[RobotId(0)].metrics.interference,
            w.robots[RobotId(0)].metrics.proximity
        ),
        (0.0, 0.0)
    );
}

#[test]
fn time_lost_against_the_unobstructed_step() {
    let free = Vec2::new(1.0, 0.0);
    // Full step: nothing lost; half the step: half of dt; stopped: all of it.
    assert_eq!(time_lost(free, Vec2::new(0.1, 0.0), 0.1, 1.0), 0.0);
    assert!((time_lost(free, Vec2::new(0.05, 0.0), 0.1, 1.0) - 0.05).abs() < 1e-15);
    assert!((time_lost(free, Vec2::ZERO, 0.1, 1.0) - 0.1).abs() < 1e-15);
    // Deflected 90 degrees: no progress along the wished direction.
    assert!((time_lost(free, Vec2::new(0.0, 0.1), 0.1, 1.0) - 0.1).abs() < 1e-15);
    // Pushed back: more than the step itself.
    assert!((time_lost(free, Vec2::new(-0.05, 0.0), 0.1, 1.0) - 0.15).abs() < 1e-15);
    // Slower wish (0.5 m/s), at full speed 1 m/s: 0.05 m short = 0.05 s.
    assert!((time_lost(free * 0.5, Vec2::ZERO, 0.1, 1.0) - 0.05).abs() < 1e-15);
    // Nowhere to go: nothing to lose.
    assert_eq!(time_lost(Vec2::ZERO, Vec2::new(0.3, 0.0), 0.1, 1.0), 0.0);
}

/// An E4-like mission with `count` small obstacles (circles and
/// rectangles on a lattice, clear of the start and the home) that block
/// sight, 12 robots and 30 pucks.
fn obstacle_field(count: usize, seed: u64) -> Scenario {
    let mut sc = two_robots(Vec2::ZERO, Vec2::ZERO).mission.scenario.clone();
    sc.seed = seed;
    sc.arena.start = defaults::START;
    sc.homes = vec![HomeSpec::disc("home", Vec2::new(15.5, 2.5), 1.5)];
    sc.physics.occlusion = true;
    sc.robots.count = 12;
    sc.robots.fsa = fsa::builtin("table-4.4").unwrap();
    sc.pucks = vec![PuckGroup {
        kind: crate::id::KindId::new(0),
        shape: Shape::Circle,
        size: 1.0,
        radius: 0.3,
        placement: Placement::Random {
            count: 30,
            region: crate::geom::Region::Rect {
                rect: crate::geom::Rect {
                    min: Vec2::new(5.0, 5.0),
                    max: Vec2::new(26.0, 25.0),
                },
            },
        },
    }];
    let clear = |p: Vec2| p.dist(defaults::START) > 4.0 && p.dist(Vec2::new(15.5, 2.5)) > 4.0;
    sc.obstacles = (0..200)
        .map(|k| Vec2::new(2.0 + (k % 10) as f64 * 2.9, 2.0 + (k / 10) as f64 * 2.7))
        .filter(|&p| clear(p) && p.y < 28.5)
        .enumerate()
        .map(|(k, p)| match k % 2 {
            0 => crate::geom::Obstacle::Circle {
                centre: p,
                radius: 0.35,
            },
            _ => crate::geom::Obstacle::Rect {
                rect: crate::geom::Rect {
                    min: p - Vec2::new(0.4, 0.25),
                    max: p + Vec2::new(0.4, 0.25),
                },
            },
        })
        .take(count)
        .collect();
    assert_eq!(sc.obstacles.len(), count);
    sc
}

/// A mission among obstacles runs bit for bit the same whether the contact
/// move, wall and obstacle avoidance and occlusion read the obstacles
/// through the grid or the whole list: with many obstacles (the grid's
/// case) and with a few (the grid forced on).
#[test]
fn the_obstacle_grid_changes_no_result() {
    for (count, seed) in [(5, 1), (60, 2), (60, 3)] {
        let sc = obstacle_field(count, seed);
        let run = |few: usize| {
            let mut mission = Mission::new(sc.clone()).unwrap();
            let mut pipeline = Pipeline::new(&mission);
            pipeline.scratch.obstacles.few = few;
            for _ in 0..1500 {
                pipeline.step(&mut mission, &MaxPriority);
            }
            let at: Vec<(u64, u64)> = mission
                .world
                .robots
                .iter()
                .map(|r| (r.pos.x.to_bits(), r.pos.y.to_bits()))
                .collect();
            (crate::metrics::report(&mission), at)
        };
        let whole = run(usize::MAX);
        assert!(
            whole.0.mission.delivered > 0,
            "{count} obstacles: nothing delivered"
        );
        for few in [0, crate::grid::FEW_OBSTACLES] {
            assert!(
                run(few) == whole,
                "{count} obstacles, seed {seed}, grid beyond {few}"
            );
        }
    }
}
