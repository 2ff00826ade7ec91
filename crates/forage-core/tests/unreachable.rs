//! A task a robot cannot finish goes back to the pool:
//! a robot that makes no progress towards its puck escapes, then gives the
//! puck up and leaves it alone for a while.

mod common;

use common::{pucks_at, Checker};
use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::id::{PuckId, RobotId};
use forage_core::metrics::EndReason;
use forage_core::motion;
use forage_core::scenario::{Scenario, TeamKind};
use forage_core::world::PuckState;
use forage_core::Simulation;

/// Puck 0 sits in a closed box at (9, 8) no robot can enter; occlusion is
/// off so robots see it through the walls. Pucks 1 and 2 are in the open.
fn boxed(robots: usize, seed: u64) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, robots, &[0], false, TeamKind::Homogeneous, seed);
    sc.physics.occlusion = false;
    sc.max_time = 400.0;
    let c = Vec2::new(9.0, 8.0);
    let wall = |x0: f64, y0: f64, x1: f64, y1: f64| Obstacle::Rect {
        rect: Rect {
            min: c + Vec2::new(x0, y0),
            max: c + Vec2::new(x1, y1),
        },
    };
    sc.obstacles = vec![
        wall(-0.7, -0.7, 0.7, -0.5),
        wall(-0.7, 0.5, 0.7, 0.7),
        wall(-0.7, -0.7, -0.5, 0.7),
        wall(0.5, -0.7, 0.7, 0.7),
    ];
    sc.pucks = vec![pucks_at(0, &[(9.0, 8.0), (5.0, 12.0), (14.0, 5.0)])];
    sc
}

#[test]
fn an_unreachable_puck_is_given_up_and_the_rest_delivered() {
    for seed in 1..4 {
        let mut sim = Simulation::new(boxed(2, seed)).unwrap();
        let mut c = Checker::new(&sim);
        let mut claimed_since: Option<(RobotId, f64)> = None;
        let mut longest: f64 = 0.0;
        while sim.ended().is_none() {
            sim.step();
            assert!(c.check(&sim).is_empty());
            match (sim.world().pucks[PuckId(0)].state, claimed_since) {
                (PuckState::Claimed(r), Some((q, t))) if r == q => longest = longest.max(sim.time() - t),
                (PuckState::Claimed(r), _) => claimed_since = Some((r, sim.time())),
                _ => claimed_since = None,
            }
        }
        let rep = sim.report();
        // Stuck after 5 s without progress, three 8 s escapes, then give up:
        // well under two minutes on one claim.
        assert!(
            longest < 120.0,
            "seed {seed}: one robot held the boxed puck for {longest:.1} s"
        );
        assert!(
            rep.robots.iter().map(|r| r.abandoned).sum::<usize>() > 0,
            "seed {seed}"
        );
        assert_eq!(rep.mission.end_reason, EndReason::MaxTime, "seed {seed}");
        assert_eq!(rep.mission.delivered, 2, "seed {seed}: the reachable pucks");
        assert!(rep.deliveries.iter().all(|d| d.puck != 0));
    }
}

/// Having given a puck up, the robot leaves it alone for `IGNORE_S`, rather
/// than claiming the same (nearest) puck again on the next step.
/// `Robot::ignoring` is set in sim.rs when the robot gives up, but nothing
/// reads it: `View::candidates` (sensing.rs) does not filter the ignored
/// puck, so MaxPriority picks it again at once.
#[test]
fn a_given_up_puck_is_left_alone_for_a_while() {
    for seed in 1..4 {
        let mut sim = Simulation::new(boxed(1, seed)).unwrap();
        let mut gave_up: Option<(PuckId, f64)> = None;
        let mut checked = false;
        while sim.ended().is_none() {
            let before = sim.world().robots[RobotId(0)].target;
            let abandoned = sim.world().robots[RobotId(0)].metrics.abandoned;
            sim.step();
            let r = &sim.world().robots[RobotId(0)];
            if r.metrics.abandoned > abandoned {
                gave_up = Some((before.expect("it gave up a target"), sim.time()));
            }
            if let Some((p, t)) = gave_up {
                if sim.time() < t + motion::IGNORE_S - 1.0 {
                    assert_ne!(
                        r.target,
                        Some(p),
                        "seed {seed}: re-targeted puck {p} {:.1} s after giving it up",
                        sim.time() - t
                    );
                    checked = true;
                }
            }
        }
        assert!(checked, "seed {seed}: the robot never gave up");
    }
}
