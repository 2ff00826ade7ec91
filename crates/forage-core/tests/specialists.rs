//! Heterogeneous teams: a specialist takes only its own kind, unless the
//! switch rule lets it move on once its kind is exhausted; a kind nobody may
//! take stalls the mission instead of running it to `max_time`.

mod common;

use common::run_checked;
use forage_core::id::{KindId, RobotId};
use forage_core::metrics::EndReason;
use forage_core::scenario::{Change, Event, Scenario, Switch, TeamKind};
use forage_core::world::PuckState;
use forage_core::{Report, Simulation};

/// Two kinds, one home each, in a small arena: kind 0 ("red") has `a`
/// pucks, kind 1 ("green") has `b`. Robot i specialises in kind i % 2.
fn two_kinds(robots: usize, a: usize, b: usize, switch: Switch, seed: u64) -> Scenario {
    let mut sc = common::arena_mission(18.0, 16.0, robots, &[a, b], true, TeamKind::Heterogeneous, seed);
    sc.robots.switch = switch;
    sc.max_time = 2000.0;
    sc
}

fn kind_of(rep: &Report, robot: usize) -> &str {
    &rep.robots[robot].speciality
}

#[test]
fn with_never_a_specialist_touches_only_its_kind() {
    for seed in 1..4 {
        let mut sim = Simulation::new(two_kinds(4, 3, 6, Switch::Never, seed)).unwrap();
        let mut c = common::Checker::new(&sim);
        while sim.ended().is_none() {
            sim.step();
            assert!(c.check(&sim).is_empty());
            let w = sim.world();
            for r in &w.robots {
                let s = r.speciality.expect("heterogeneous robots specialise");
                assert_eq!(s.index(), r.id.index() % 2);
                for p in r.target.iter().chain(&r.carrying) {
                    assert_eq!(
                        w.pucks[*p].kind,
                        s,
                        "t = {}: robot {} (kind {s}) holds or targets puck {p}",
                        sim.time(),
                        r.id
                    );
                }
            }
        }
        let rep = sim.report();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.deliveries.len(), 9);
        for d in &rep.deliveries {
            assert_eq!(d.kind, kind_of(&rep, d.robot), "seed {seed}: {d:?}");
        }
    }
}

/// Kind A (red, 2 pucks) has one specialist, robot 0; kind B (green, 10
/// pucks) has robot 1. With `WhenExhausted` robot 0 goes on to green once no
/// red puck is free, and only then.
#[test]
fn when_exhausted_a_specialist_moves_on_after_its_kind_is_gone() {
    let mut switched = 0;
    for seed in 1..4 {
        let mut sim = Simulation::new(two_kinds(2, 2, 10, Switch::WhenExhausted, seed)).unwrap();
        let mut c = common::Checker::new(&sim);
        // First time no red puck is free any more: "the last red puck was taken".
        let mut red_gone_at: Option<f64> = None;
        while sim.ended().is_none() {
            let free_red = sim
                .world()
                .pucks
                .iter()
                .filter(|p| p.kind == KindId(0) && p.state == PuckState::Free)
                .count();
            let before = sim.world().robots[RobotId(0)].target;
            let now = sim.time();
            sim.step();
            assert!(c.check(&sim).is_empty());
            if red_gone_at.is_none() && free_red == 0 {
                red_gone_at = Some(now);
            }
            let w = sim.world();
            // Robot 0 only ever picks a green target in a step that began
            // with no free red puck.
            if let Some(t) = w.robots[RobotId(0)].target.filter(|_| before.is_none()) {
                if w.pucks[t].kind == KindId(1) {
                    assert_eq!(
                        free_red, 0,
                        "seed {seed}, t = {now}: robot 0 chose green with red free"
                    );
                }
            }
        }
        let rep = sim.report();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        let gone = red_gone_at.expect("red pucks were all taken");
        let last_red = rep
            .deliveries
            .iter()
            .filter(|d| d.kind == "red")
            .map(|d| d.time_s)
            .fold(0.0, f64::max);
        assert!(gone <= last_red);
        let greens_by_0: Vec<f64> = rep
            .deliveries
            .iter()
            .filter(|d| d.robot == 0 && d.kind == "green")
            .map(|d| d.time_s)
            .collect();
        for &t in &greens_by_0 {
            assert!(
                t > gone,
                "seed {seed}: robot 0 delivered green at {t}, before red ran out at {gone}"
            );
        }
        // Robot 1 never had a reason to switch: red was never exhausted... for it,
        // red is another kind, and green outlasts red, so it never takes red.
        assert!(rep
            .deliveries
            .iter()
            .filter(|d| d.robot == 1)
            .all(|d| d.kind == "green"));
        switched += greens_by_0.len();
    }
    assert!(
        switched > 0,
        "robot 0 never delivered a green puck after the reds ran out"
    );
}

/// The same mission with `Never`: robot 0 idles after its two reds, robot 1
/// delivers every green, and the switch rule is what makes the difference.
#[test]
fn never_leaves_the_other_kind_to_its_specialist() {
    for seed in 1..4 {
        let rep = Simulation::new(two_kinds(2, 2, 10, Switch::Never, seed))
            .unwrap()
            .run();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.robots[0].delivered, 2, "seed {seed}");
        assert_eq!(rep.robots[1].delivered, 10, "seed {seed}");
        // Robot 0 stopped long before the mission ended.
        assert!(
            rep.robots[0].foraging_time_s < rep.robots[1].foraging_time_s,
            "seed {seed}"
        );
    }
}

/// With `Never` and the only green specialist failed at t = 0, nobody may
/// take green: the mission ends `Stalled` as soon as the reds are home and
/// the red robots have parked, rather than running to `max_time`.
#[test]
fn a_kind_nobody_may_take_stalls_the_mission() {
    for seed in 1..4 {
        let mut sc = two_kinds(3, 3, 4, Switch::Never, seed);
        sc.max_time = 3000.0;
        sc.events.push(Event {
            at: 0.0,
            change: Change::FailRobot { robot: RobotId(1) },
        });
        let mut sim = Simulation::new(sc).unwrap();
        run_checked(&mut sim, usize::MAX);
        let rep = sim.report();
        let m = &rep.mission;
        assert_eq!(m.end_reason, EndReason::Stalled, "seed {seed}");
        assert!(
            m.end_time_s < 1000.0,
            "seed {seed}: stalled only at {}",
            m.end_time_s
        );
        assert_eq!(m.delivered, 3, "seed {seed}: every red delivered");
        assert_eq!(m.undelivered, 4);
        assert!(rep.deliveries.iter().all(|d| d.kind == "red"));
        assert!(rep.robots[1].failed && rep.robots[1].delivered == 0);
        assert_eq!(m.failed_robots, 1);
        // The greens lie untouched where they started.
        let w = sim.world();
        assert!(w
            .pucks
            .iter()
            .filter(|p| p.kind == KindId(1))
            .all(|p| p.state == PuckState::Free));
        // The same mission with `WhenExhausted` delivers everything.
        let mut sc = sim.scenario().clone();
        sc.robots.switch = Switch::WhenExhausted;
        let rep = Simulation::new(sc).unwrap().run();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.mission.delivered, 7);
    }
}
