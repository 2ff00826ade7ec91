//! The time series: recording it never changes the mission, and every
//! sample agrees with the report and with an independent count of the
//! world at that moment.

mod common;

use forage_core::id::{KindId, RobotId};
use forage_core::scenario::{Change, Claims, Event, Scenario, Switch, TeamKind};
use forage_core::series::Series;
use forage_core::world::PuckState;
use forage_core::{Report, Simulation};
use proptest::prelude::*;

fn with_series(mut sc: Scenario, every: f64) -> Scenario {
    sc.output.every = Some(every);
    sc
}

fn run(sc: Scenario) -> Report {
    Simulation::new(sc).expect("builds").run()
}

/// A mission with a robot failure and pucks added part-way, so the counts
/// change in every way they can.
fn eventful(seed: u64, team: TeamKind, claims: Claims) -> Scenario {
    let mut sc = common::arena_mission(20.0, 18.0, 4, &[4, 3], true, team, seed);
    sc.robots.switch = Switch::WhenExhausted;
    sc.allocation.claims = claims;
    sc.max_time = 900.0;
    sc.events.push(Event {
        at: 15.0,
        change: Change::FailRobot { robot: RobotId(1) },
    });
    sc.events.push(Event {
        at: 40.0,
        change: Change::AddPucks(common::pucks_at(1, &[(10.0, 9.0), (12.0, 9.0)])),
    });
    sc
}

/// Checks every sample against the report and the series' own rules.
fn check(series: &Series, report: &Report, every: f64, dt: f64) {
    let s = &series.samples;
    assert!(s.len() >= 2, "a sample at 0 and at the end");
    assert_eq!(s[0].t_s, 0.0);
    let last = s.last().expect("samples");
    assert_eq!(last.t_s, report.mission.end_time_s, "the last sample is the end");
    for w in s.windows(2) {
        assert!(w[1].t_s > w[0].t_s, "times increase");
    }
    for (i, x) in s.iter().enumerate() {
        // Every sample but the last falls on the first step at or after a
        // multiple of `every`.
        if i + 1 < s.len() {
            let k = (x.t_s / every).round();
            assert!(
                (x.t_s - k * every).abs() < dt + 1e-9 && x.t_s >= k * every - 1e-9,
                "sample at {} is not at a multiple of {every}",
                x.t_s
            );
        }
        let done = report
            .deliveries
            .iter()
            .filter(|d| d.time_s <= x.t_s + 1e-9)
            .count();
        assert_eq!(x.delivered, done, "the delivery curve at {}", x.t_s);
        assert_eq!(x.delivered_by_kind.iter().sum::<usize>(), x.delivered);
        for (k, name) in series.kinds.iter().enumerate() {
            let by_kind = report
                .deliveries
                .iter()
                .filter(|d| d.time_s <= x.t_s + 1e-9 && &d.kind == name)
                .count();
            assert_eq!(x.delivered_by_kind[k], by_kind, "{name} delivered at {}", x.t_s);
        }
        let robots_now = x.robots_in_state.iter().sum::<usize>() + x.failed_robots;
        assert!(robots_now <= report.mission.robots);
        assert!(x.carrying <= robots_now);
        let free: usize = x.free_by_kind.iter().sum();
        assert!(free + x.carrying + x.delivered <= report.mission.pucks);
        assert!(x.interference_s >= 0.0 && x.interference_s <= report.mission.interference_s + 1e-9);
    }
    assert_eq!(last.delivered, report.mission.delivered);
    assert_eq!(last.failed_robots, report.mission.failed_robots);
    assert_eq!(last.interference_s, report.mission.interference_s);
    assert_eq!(
        last.robots_in_state.iter().sum::<usize>() + last.failed_robots,
        report.mission.robots
    );
}

#[test]
fn recording_a_series_does_not_change_the_mission() {
    for (team, claims) in [
        (TeamKind::Homogeneous, Claims::Global),
        (TeamKind::Heterogeneous, Claims::Range(5.0)),
        (TeamKind::Homogeneous, Claims::None),
    ] {
        let sc = eventful(3, team, claims);
        let plain = run(sc.clone());
        let mut recorded = run(with_series(sc, 5.0));
        assert!(plain.series.is_none());
        let series = recorded.series.take().expect("asked for");
        assert_eq!(plain, recorded, "{team:?} {claims:?}");
        check(&series, &plain, 5.0, 0.1);
    }
}

#[test]
fn samples_count_the_world_as_it_is() {
    // Step by hand and count the world at each sampling time independently.
    let sc = with_series(eventful(5, TeamKind::Heterogeneous, Claims::Global), 2.0);
    let mut sim = Simulation::new(sc).expect("builds");
    let mut counted = Vec::new();
    while sim.ended().is_none() {
        sim.step();
        let t = sim.time();
        if (t / 2.0 - (t / 2.0).round()).abs() < 1e-6 || sim.ended().is_some() {
            let w = sim.world();
            let free: Vec<usize> = w
                .kinds
                .ids()
                .map(|k: KindId| {
                    w.pucks
                        .iter()
                        .filter(|p| p.kind == k && p.state == PuckState::Free)
                        .count()
                })
                .collect();
            let mut in_state = vec![0; w.fsa.state_names.len()];
            for r in w.robots.iter().filter(|r| r.alive) {
                in_state[r.state] += 1;
            }
            let carrying = w.robots.iter().filter(|r| r.carrying.is_some()).count();
            // Robots with a kind: fetching or carrying one (MaxPriority
            // holds no kind of its own).
            let with_kind = w
                .robots
                .iter()
                .filter(|r| r.alive && (r.carrying.is_some() || r.target.is_some()))
                .count();
            counted.push((t, free, in_state, carrying, with_kind));
        }
    }
    let report = sim.report();
    let series = report.series.clone().expect("asked for");
    check(&series, &report, 2.0, 0.1);
    assert_eq!(series.samples.len(), counted.len() + 1, "plus the one at t = 0");
    for (x, (t, free, in_state, carrying, with_kind)) in series.samples[1..].iter().zip(&counted) {
        assert_eq!(x.t_s, *t);
        assert_eq!(
            x.engaged_by_kind.iter().sum::<usize>(),
            *with_kind,
            "engaged at {t}"
        );
        assert_eq!(&x.free_by_kind, free, "free pucks at {t}");
        assert_eq!(&x.robots_in_state, in_state, "robots per state at {t}");
        assert_eq!(x.carrying, *carrying, "carrying at {t}");
    }
    // The pucks the event added show up in the counts.
    // (events at t fire at the start of the next step, after the sample at t).
    let at = |t: f64| {
        series
            .samples
            .iter()
            .find(|x| (x.t_s - t).abs() < 1e-6)
            .expect("a sample")
    };
    let (before, after) = (at(40.0), at(42.0));
    let total =
        |x: &forage_core::series::Sample| x.free_by_kind.iter().sum::<usize>() + x.carrying + x.delivered;
    assert!(total(after) > total(before), "added pucks counted");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn series_agree_with_the_report(
        seed in 1u64..1000,
        het in any::<bool>(),
        every in prop::sample::select(vec![0.1, 0.7, 3.0, 25.0, 5000.0]),
    ) {
        let team = if het { TeamKind::Heterogeneous } else { TeamKind::Homogeneous };
        let mut sc = eventful(seed, team, Claims::Global);
        sc.max_time = 300.0;
        let report = run(with_series(sc, every));
        let series = report.series.clone().expect("asked for");
        check(&series, &report, every, 0.1);
    }
}

/// Under `lerman` every working robot forages a kind from its first step,
/// so the robots engaged in each kind sum to the working robots at every
/// sample after t = 0 (and each kind's count is its robots' colours).
#[test]
fn engaged_robots_are_the_robots_with_a_kind() {
    let mut sc = with_series(eventful(2, TeamKind::Homogeneous, Claims::None), 1.0);
    sc.allocation.strategy = forage_core::scenario::Strategy::Lerman;
    sc.max_time = 60.0;
    let mut sim = Simulation::new(sc).expect("builds");
    let mut checked = 0;
    while sim.ended().is_none() {
        sim.step();
        let t = sim.time();
        if (t - t.round()).abs() < 1e-6 {
            let w = sim.world();
            let mut colours = vec![0; w.kinds.len()];
            for (r, m) in w.robots.iter().zip(sim.memories()) {
                if r.alive {
                    colours[m.kind.expect("a lerman robot has a kind").index()] += 1;
                }
            }
            let report = sim.report();
            let x = report
                .series
                .as_ref()
                .expect("asked for")
                .samples
                .last()
                .cloned()
                .expect("a sample");
            assert_eq!(x.t_s, t);
            let working = w.robots.iter().filter(|r| r.alive).count();
            assert_eq!(x.engaged_by_kind.iter().sum::<usize>(), working, "at {t}");
            assert_eq!(x.engaged_by_kind, colours, "at {t}");
            checked += 1;
        }
    }
    assert!(checked >= 59, "{checked} samples checked");
}
