//! Timed events: pucks, obstacles and robots dropped into a running mission.

mod common;

use common::{pucks_at, run_checked, world_errors, Checker};
use forage_core::fsa::Behaviour;
use forage_core::geom::{Obstacle, Rect, Region, Vec2};
use forage_core::id::{PuckId, RobotId};
use forage_core::metrics::EndReason;
use forage_core::scenario::{Change, Event, Placement, Scenario, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

fn small(robots: usize, pucks: &[usize], seed: u64) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, robots, pucks, false, TeamKind::Homogeneous, seed);
    sc.max_time = 2500.0;
    sc
}

/// Steps until the simulation's clock reaches `at`.
fn step_to(sim: &mut Simulation, at: f64) {
    while sim.time() < at - 1e-9 {
        sim.step();
        assert!(sim.ended().is_none(), "ended before t = {at}");
    }
}

#[test]
fn added_pucks_appear_on_time_and_are_delivered() {
    for seed in 1..4 {
        // Two pucks at first; long after they are home and the team has
        // parked, three more at fixed spots and two at random.
        let t = 400.0;
        let mut sc = small(3, &[2], seed);
        sc.events = vec![
            Event {
                at: t,
                change: Change::AddPucks(pucks_at(0, &[(8.0, 8.0), (12.0, 10.0), (6.0, 11.0)])),
            },
            Event {
                at: t,
                change: Change::AddPucks(forage_core::scenario::PuckGroup {
                    placement: Placement::Random {
                        count: 2,
                        region: Region::Rect {
                            rect: Rect {
                                min: Vec2::new(5.0, 5.0),
                                max: Vec2::new(13.0, 11.0),
                            },
                        },
                    },
                    ..pucks_at(0, &[])
                }),
            },
        ];
        let mut sim = Simulation::new(sc).unwrap();
        let mut c = Checker::new(&sim);
        while sim.time() < t - 1e-9 {
            sim.step();
            assert!(c.check(&sim).is_empty());
            assert_eq!(sim.world().pucks.len(), 2, "seed {seed}: pucks before their time");
        }
        // A pending event keeps the mission open though everything is home
        // and the whole team has parked.
        assert!(sim.ended().is_none());
        let w = sim.world();
        assert_eq!(w.puck_counts().3, 2, "seed {seed}: the first two are home");
        assert!(
            w.robots
                .iter()
                .all(|r| w.fsa.behaviours[r.state] == Behaviour::Stop),
            "seed {seed}"
        );
        sim.step();
        assert!(c.check(&sim).is_empty());
        let w = sim.world();
        assert_eq!(w.pucks.len(), 7);
        assert_eq!(w.pucks[PuckId(2)].pos, Vec2::new(8.0, 8.0));
        assert!(w.pucks[PuckId(2)..]
            .iter()
            .all(|p| p.appeared_at == t && p.state.on_ground()));
        assert!(sim.warnings().is_empty());
        while sim.ended().is_none() {
            sim.step();
            assert!(c.check(&sim).is_empty());
        }
        let rep = sim.report();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.mission.pucks, 7);
        assert_eq!(rep.mission.delivered, 7);
        let late: Vec<_> = rep.deliveries.iter().filter(|d| d.puck >= 2).collect();
        assert_eq!(late.len(), 5);
        assert!(late.iter().all(|d| d.time_s > t));
        // The parked robots went back to work, and stopped again later.
        assert!(rep.robots.iter().all(|r| r.foraging_time_s > t), "seed {seed}");
        assert!(rep.mission.finished && rep.mission.completion_time_s.is_some_and(|c| c > t));
    }
}

/// An obstacle dropped where the team stands, over two lying pucks, pushes
/// them all clear at once; the mission still completes.
#[test]
fn an_obstacle_dropped_on_robots_and_pucks_pushes_them_out() {
    for seed in 1..4 {
        let mut sc = small(4, &[3], seed);
        let start = sc.arena.start;
        sc.pucks.push(pucks_at(
            0,
            &[(start.x + 1.2, start.y + 0.5), (start.x - 0.3, start.y + 1.5)],
        ));
        let block = Obstacle::Circle {
            centre: start,
            radius: 2.0,
        };
        sc.events.push(Event {
            at: 0.0,
            change: Change::AddObstacle(block),
        });
        let mut sim = Simulation::new(sc).unwrap();
        let covered = sim
            .world()
            .robots
            .iter()
            .filter(|r| block.surface(r.pos).0 < r.radius)
            .count();
        assert!(
            covered >= 3,
            "seed {seed}: the obstacle should cover the team, covers {covered}"
        );
        let before: Vec<Vec2> = sim.world().pucks.iter().map(|p| p.pos).collect();
        sim.step();
        let w = sim.world();
        assert_eq!(w.obstacles.len(), 1);
        let errs = world_errors(w, forage_core::scenario::Contacts::Solid, 0.0);
        assert!(errs.is_empty(), "seed {seed}: {errs:#?}");
        for r in &w.robots {
            assert!(
                block.surface(r.pos).0 >= r.radius - 1e-6,
                "seed {seed}: robot {} inside",
                r.id
            );
        }
        for p in w.pucks.iter().filter(|p| p.state.on_ground()) {
            assert!(
                block.surface(p.pos).0 >= p.radius,
                "seed {seed}: puck {} inside",
                p.id
            );
        }
        // The covered pucks moved, the others did not.
        for (p, &b) in w.pucks.iter().zip(&before) {
            let was_inside = block.surface(b).0 < p.radius;
            assert_eq!(p.pos != b, was_inside, "seed {seed}: puck {}", p.id);
        }
        assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());
        run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        assert_eq!(
            rep.mission.end_reason,
            EndReason::AllDelivered,
            "seed {seed}: {:?}",
            rep.mission
        );
        assert_eq!(rep.mission.delivered, 5);
    }
}

/// Mid-mission: an obstacle appears right on a moving robot and another on a
/// lying puck.
#[test]
fn an_obstacle_dropped_mid_mission_pushes_out_what_it_covers() {
    for seed in 1..4 {
        let sc = small(3, &[8], seed);
        let t = 20.0;
        let mut probe = Simulation::new(sc.clone()).unwrap();
        step_to(&mut probe, t);
        let w = probe.world();
        let robot = w
            .robots
            .iter()
            .find(|r| r.carrying.is_none())
            .unwrap_or(&w.robots[RobotId(0)]);
        // Preferably one nobody is heading for; a claimed one will do.
        let puck = (w.pucks.iter().find(|p| p.state == PuckState::Free))
            .or_else(|| w.pucks.iter().find(|p| p.state.on_ground()))
            .expect("a puck on the ground at t");
        let on_robot = Obstacle::Circle {
            centre: robot.pos,
            radius: 0.8,
        };
        let on_puck = Obstacle::Rect {
            rect: Rect {
                min: puck.pos - Vec2::new(0.5, 0.4),
                max: puck.pos + Vec2::new(0.6, 0.5),
            },
        };
        let (robot, puck) = (robot.id, puck.id);
        let mut sc = sc;
        for o in [on_robot, on_puck] {
            sc.events.push(Event {
                at: t,
                change: Change::AddObstacle(o),
            });
        }
        let mut sim = Simulation::new(sc).unwrap();
        step_to(&mut sim, t);
        assert_eq!(sim.world().robots[robot].pos, probe.world().robots[robot].pos);
        sim.step();
        let w = sim.world();
        assert_eq!(w.obstacles.len(), 2);
        let errs = world_errors(w, forage_core::scenario::Contacts::Solid, 0.0);
        assert!(errs.is_empty(), "seed {seed}: {errs:#?}");
        assert!(on_robot.surface(w.robots[robot].pos).0 >= w.robots[robot].radius - 1e-6);
        assert!(on_puck.surface(w.pucks[puck].pos).0 >= w.pucks[puck].radius);
        run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        assert_eq!(
            rep.mission.end_reason,
            EndReason::AllDelivered,
            "seed {seed}: {:?}",
            rep.mission
        );
    }
}

/// An obstacle that just grazes one robot should nudge it clear, not make it
/// jump. `displace_from_obstacle` (events.rs) asks `free_spot_near` for a
/// spot, whose `body_fits(p, radius, None)` does not exclude the robot being
/// moved: every spot within 1.4 m of where it stands overlaps its own old
/// body, so the 0.5 m and 1.0 m rings are rejected and it jumps >= 1.4 m.
#[test]
fn an_obstacle_grazing_a_robot_nudges_it_only_a_little() {
    let mut sc = small(1, &[1], 1);
    let start = sc.arena.start;
    // Covers 0.1 m of the robot standing at the start point.
    let graze = Obstacle::Circle {
        centre: start + Vec2::new(1.6, 0.0),
        radius: 1.0,
    };
    sc.events.push(Event {
        at: 0.0,
        change: Change::AddObstacle(graze),
    });
    let mut sim = Simulation::new(sc).unwrap();
    assert_eq!(sim.world().robots[RobotId(0)].pos, start);
    sim.step();
    let moved = sim.world().robots[RobotId(0)].pos.dist(start);
    // One step of motion is at most 0.1 m; the nearest free ring is 0.5 m.
    assert!(
        moved <= 0.5 + 0.1 + 1e-9,
        "robot jumped {moved:.2} m to clear a 0.1 m overlap"
    );
}

#[test]
fn added_robots_join_and_deliver() {
    for seed in 1..4 {
        let t = 15.0;
        let mut sc = small(1, &[10], seed);
        let near = Vec2::new(9.0, 8.0);
        sc.events.push(Event {
            at: t,
            change: Change::AddRobots { count: 2, near },
        });
        let mut sim = Simulation::new(sc).unwrap();
        let mut c = Checker::new(&sim);
        while sim.time() < t - 1e-9 {
            sim.step();
            assert!(c.check(&sim).is_empty());
            assert_eq!(sim.world().robots.len(), 1);
        }
        sim.step();
        let w = sim.world();
        assert!(c.check(&sim).is_empty(), "new robots overlap something");
        assert_eq!(w.robots.len(), 3);
        for r in &w.robots[RobotId(1)..] {
            assert!(
                r.pos.dist(near) < 3.0,
                "seed {seed}: robot {} placed at {:?}",
                r.id,
                r.pos
            );
            assert!(r.alive && r.carrying.is_none());
            assert_eq!(r.metrics.joined_at, t);
        }
        while sim.ended().is_none() {
            sim.step();
            assert!(c.check(&sim).is_empty());
        }
        let rep = sim.report();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.mission.robots, 3);
        let new: usize = rep.robots[1..].iter().map(|r| r.delivered).sum();
        assert!(new > 0, "seed {seed}: the added robots delivered nothing");
        assert!(rep
            .deliveries
            .iter()
            .filter(|d| d.robot > 0)
            .all(|d| d.time_s > t));
        for r in &rep.robots[1..] {
            assert!(r.foraging_time_s <= rep.mission.end_time_s - t + 1e-9);
        }
    }
}

/// Robots added to a heterogeneous team specialise by their id, like the rest.
#[test]
fn added_robots_specialise_by_id() {
    let mut sc = common::arena_mission(18.0, 16.0, 2, &[3, 3, 3], true, TeamKind::Heterogeneous, 5);
    sc.robots.switch = forage_core::scenario::Switch::Never;
    sc.events.push(Event {
        at: 5.0,
        change: Change::AddRobots {
            count: 2,
            near: Vec2::new(9.0, 8.0),
        },
    });
    let mut sim = Simulation::new(sc).unwrap();
    run_checked(&mut sim, usize::MAX);
    let w = sim.world();
    let kinds: Vec<Option<u32>> = w.robots.iter().map(|r| r.speciality.map(|k| k.0)).collect();
    assert_eq!(kinds, [Some(0), Some(1), Some(2), Some(0)]);
    let rep = sim.report();
    assert_eq!(rep.mission.end_reason, EndReason::AllDelivered);
    // Robot 2 is the only blue specialist, and it arrived late.
    assert!(rep
        .deliveries
        .iter()
        .filter(|d| d.kind == "blue")
        .all(|d| d.robot == 2 && d.time_s > 5.0));
}
