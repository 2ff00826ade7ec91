//! Property tests: random small missions keep every invariant at every step.
//!
//! After the build and after each step: robots and pucks agree
//! (`consistency_errors`), no puck is lost or duplicated, the carried count
//! equals the number of robots holding something, delivered pucks stay
//! delivered, lying pucks do not move, failed robots hold nothing; with
//! solid contacts no two bodies overlap and no body crosses a wall or enters
//! an obstacle; without contacts robot centres stay inside the arena.

mod common;

use common::{arena_mission, clear_of, Checker};
use forage_core::fsa::Behaviour;
use forage_core::geom::{Obstacle, Rect, Region, Vec2};
use forage_core::id::KindId;
use forage_core::id::RobotId;
use forage_core::metrics::EndReason;
use forage_core::scenario::{
    defaults, Change, Claims, Contacts, Event, Kinematics, MissionMode, Placement, PuckGroup, Scenario,
    Shape, Switch, TeamKind,
};
use forage_core::Simulation;
use proptest::prelude::*;

const MAX_STEPS: usize = 3000;

/// Cases per property: `FORAGE_PROPTEST_CASES` overrides the default (for
/// long local soak runs); the default keeps the suite fast.
fn cases(default: u32) -> u32 {
    std::env::var("FORAGE_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[derive(Clone, Debug)]
enum ObsSpec {
    Circle { x: f64, y: f64, r: f64 },
    Rect { x: f64, y: f64, w: f64, h: f64 },
}

#[derive(Clone, Debug)]
struct Params {
    seed: u64,
    width: f64,
    height: f64,
    robots: usize,
    pucks: Vec<usize>,
    per_kind_homes: bool,
    team: TeamKind,
    switch: Switch,
    claims: Claims,
    /// 0 = forage physics, 1 = forage physics without contacts, 2 = MissionLab.
    physics: u8,
    unicycle: bool,
    obstacles: Vec<ObsSpec>,
    /// (time, robot index modulo the team size)
    fail: Option<(f64, usize)>,
    /// (time, count) of extra pucks of kind 0.
    add_pucks: Option<(f64, usize)>,
    /// An obstacle dropped into the running mission, anywhere (even on the team).
    add_obstacle: Option<(f64, ObsSpec)>,
    /// Homes as 3 x 2 m rectangles instead of discs.
    rect_homes: bool,
    /// Random pucks in a disc in the middle instead of a rectangle.
    disc_region: bool,
    /// A continuous mission (delivered pucks respawn).
    continuous: bool,
    /// (time, fraction of kind 0, redraw free pucks): a step change in the mix.
    kind_step: Option<(f64, f64, bool)>,
}

fn obstacle() -> impl Strategy<Value = ObsSpec> {
    // Positions as fractions of the arena, so they fit any size.
    prop_oneof![
        (0.0..1.0f64, 0.0..1.0f64, 0.4..1.8f64).prop_map(|(x, y, r)| ObsSpec::Circle { x, y, r }),
        (0.0..1.0f64, 0.0..1.0f64, 0.3..3.0f64, 0.3..3.0f64).prop_map(|(x, y, w, h)| ObsSpec::Rect {
            x,
            y,
            w,
            h
        }),
    ]
}

fn params() -> impl Strategy<Value = Params> {
    (
        (
            any::<u64>(),
            14.0..31.0f64,
            14.0..30.0f64,
            1usize..=8,
            prop::collection::vec(0usize..=5, 1..=3),
            any::<bool>(),
            prop_oneof![Just(TeamKind::Homogeneous), Just(TeamKind::Heterogeneous)],
            prop_oneof![Just(Switch::Never), Just(Switch::WhenExhausted)],
        ),
        (
            prop_oneof![
                Just(Claims::Global),
                (1.0..10.0f64).prop_map(Claims::Range),
                Just(Claims::None)
            ],
            0u8..3,
            any::<bool>(),
            prop::collection::vec(obstacle(), 0..=4),
            prop::option::weighted(0.3, (0.0..200.0f64, 0usize..8)),
            prop::option::weighted(0.3, (0.0..200.0f64, 1usize..=4)),
            prop::option::weighted(0.3, (0.0..100.0f64, obstacle())),
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            prop::option::weighted(0.3, (0.0..200.0f64, 0.0..=1.0f64, any::<bool>())),
        ),
    )
        .prop_map(
            |(
                (seed, width, height, robots, pucks, per_kind_homes, team, switch),
                (
                    claims,
                    physics,
                    unicycle,
                    obstacles,
                    fail,
                    add_pucks,
                    add_obstacle,
                    rect_homes,
                    disc_region,
                    continuous,
                    kind_step,
                ),
            )| Params {
                seed,
                width: width.round(),
                height: height.round(),
                robots,
                pucks,
                per_kind_homes,
                team,
                switch,
                claims,
                physics,
                unicycle,
                obstacles,
                fail,
                add_pucks,
                add_obstacle,
                rect_homes,
                disc_region,
                continuous,
                kind_step,
            },
        )
}

fn build(p: &Params) -> Scenario {
    let mut sc = arena_mission(
        p.width,
        p.height,
        p.robots,
        &p.pucks,
        p.per_kind_homes,
        p.team,
        p.seed,
    );
    sc.robots.switch = p.switch;
    sc.allocation.claims = p.claims;
    match p.physics {
        0 => {}
        1 => sc.physics.contacts = Contacts::None,
        _ => {
            sc.physics = defaults::physics_missionlab();
            sc.robots.body.sensor_range = defaults::MISSIONLAB_SENSOR_RANGE;
        }
    }
    if p.unicycle {
        sc.motion.kinematics = Kinematics::Unicycle { max_turn_rate: 2.0 };
    }
    let (w, h) = (p.width, p.height);
    if p.rect_homes {
        for home in &mut sc.homes {
            let c = home.position();
            home.region = Region::Rect {
                rect: Rect {
                    min: c - Vec2::new(1.5, 1.0),
                    max: c + Vec2::new(1.5, 1.0),
                },
            };
        }
    }
    if p.disc_region {
        for g in &mut sc.pucks {
            if let Placement::Random { region, .. } = &mut g.placement {
                *region = Region::Disc {
                    centre: Vec2::new(w / 2.0, h / 2.0),
                    radius: w.min(h) / 2.0 - 4.0,
                };
            }
        }
    }
    let start = sc.arena.start;
    let homes: Vec<(Vec2, f64)> = sc
        .homes
        .iter()
        .map(|h| (h.position(), h.region.extent()))
        .collect();
    let to_obstacle = |o: &ObsSpec| match *o {
        ObsSpec::Circle { x, y, r } => Obstacle::Circle {
            centre: Vec2::new(x * w, y * h),
            radius: r,
        },
        ObsSpec::Rect { x, y, w: ow, h: oh } => {
            let min = Vec2::new(x * w, y * h);
            Obstacle::Rect {
                rect: Rect {
                    min,
                    max: min + Vec2::new(ow, oh),
                },
            }
        }
    };
    sc.obstacles = p
        .obstacles
        .iter()
        .map(to_obstacle)
        // Keep the start point (where the team is placed) and the homes clear.
        .filter(|o| clear_of(o, start, 2.5) && homes.iter().all(|&(c, r)| clear_of(o, c, r + 1.0)))
        .collect();
    if p.continuous {
        sc.mission = MissionMode::Continuous;
    }
    if let Some((at, f0, redraw)) = p.kind_step {
        // Kind 0 gets f0, the rest share what is left evenly.
        let k = p.pucks.len();
        let rest = if k > 1 { (1.0 - f0) / (k - 1) as f64 } else { 0.0 };
        let mut fractions: Vec<f64> = (0..k).map(|i| if i == 0 { f0 } else { rest }).collect();
        if k == 1 {
            fractions[0] = 1.0;
        }
        sc.events.push(Event {
            at,
            change: Change::SetKindFractions { fractions, redraw },
        });
    }
    if let Some((at, robot)) = p.fail {
        sc.events.push(Event {
            at: (at * 10.0).round() / 10.0,
            change: Change::FailRobot {
                robot: RobotId::new(robot % p.robots),
            },
        });
    }
    if let Some((at, o)) = &p.add_obstacle {
        sc.events.push(Event {
            at: *at,
            change: Change::AddObstacle(to_obstacle(o)),
        });
    }
    if let Some((at, count)) = p.add_pucks {
        sc.events.push(Event {
            at,
            change: Change::AddPucks(PuckGroup {
                kind: KindId(0),
                shape: Shape::Square,
                size: 1.0,
                radius: 0.3,
                placement: Placement::Random {
                    count,
                    region: Region::Rect {
                        rect: Rect {
                            min: Vec2::new(4.0, 4.0),
                            max: Vec2::new(w - 4.0, h - 4.0),
                        },
                    },
                },
            }),
        });
    }
    sc
}

/// Runs the scenario for at most `MAX_STEPS`, checking after every step.
fn check_run(p: &Params) -> Result<(), TestCaseError> {
    let sc = build(p);
    let sim = Simulation::new(sc.clone());
    // A random layout may leave no room for the pucks: not what is tested here.
    prop_assume!(sim.is_ok(), "build failed: {:?}", sim.err());
    let mut sim = sim.unwrap();
    let total0 = sim.world().pucks.len();
    prop_assert_eq!(total0, p.pucks.iter().sum::<usize>());
    prop_assert_eq!(sim.world().robots.len(), p.robots);
    let mut c = Checker::new(&sim);
    let errs = c.check(&sim);
    prop_assert!(errs.is_empty(), "after build: {:#?}", errs);
    for _ in 0..MAX_STEPS {
        if sim.ended().is_some() {
            break;
        }
        sim.step();
        let errs = c.check(&sim);
        prop_assert!(errs.is_empty(), "step {}: {:#?}", sim.steps(), errs);
        let w = sim.world();
        // Events fire at the start of a step.
        let step_start = (sim.steps() - 1) as f64 * sc.dt;
        let expected = total0
            + p.add_pucks
                .filter(|&(at, _)| at <= step_start + 1e-9)
                .map_or(0, |(_, n)| n);
        // Respawns are counted: the world holds the initial, added and respawned pucks.
        prop_assert_eq!(
            w.pucks.len(),
            expected + sim.respawned(),
            "puck total at t = {}",
            sim.time()
        );
        let (free, claimed, carried, delivered) = w.puck_counts();
        if p.continuous {
            // Every delivery respawns (or says why not): the pucks in play stay.
            let failed = sim
                .warnings()
                .iter()
                .filter(|m| m.contains("not respawned"))
                .count();
            prop_assert_eq!(sim.respawned() + failed, delivered);
            prop_assert_eq!(
                free + claimed + carried + failed,
                expected,
                "in play at t = {}",
                sim.time()
            );
        } else {
            prop_assert_eq!(sim.respawned(), 0);
        }
    }
    if std::env::var("FORAGE_TEST_VERBOSE").is_ok() {
        eprintln!(
            "{} steps, end {:?}, {} obstacles, delivered {}/{}",
            sim.steps(),
            sim.ended(),
            sim.world().obstacles.len(),
            sim.world().puck_counts().3,
            sim.world().pucks.len()
        );
    }
    // The report agrees with the world it was made from.
    let rep = sim.report();
    let w = sim.world();
    prop_assert_eq!(rep.mission.pucks, w.pucks.len());
    prop_assert_eq!(rep.mission.delivered, w.puck_counts().3);
    prop_assert_eq!(rep.deliveries.len(), rep.mission.delivered);
    prop_assert_eq!(
        rep.robots.iter().map(|r| r.delivered).sum::<usize>(),
        rep.mission.delivered
    );
    prop_assert_eq!(rep.mission.wrong_home_deliveries, 0);
    prop_assert_eq!(rep.mission.respawned, sim.respawned());
    let by_kind: usize = rep.mission.throughput_by_kind.iter().map(|k| k.delivered).sum();
    prop_assert_eq!(by_kind, rep.mission.delivered);
    if rep.mission.end_time_s > 0.0 {
        let want = rep.mission.delivered as f64 * 60.0 / rep.mission.end_time_s;
        prop_assert!((rep.mission.throughput_per_min - want).abs() < 1e-9);
    }
    if let Some(reason) = sim.ended() {
        prop_assert_eq!(rep.mission.end_reason, reason);
        let stopped = |r: &forage_core::world::Robot| w.fsa.behaviours[r.state] == Behaviour::Stop;
        let working: Vec<_> = w.robots.iter().filter(|r| r.alive).collect();
        match reason {
            EndReason::AllDelivered => {
                // Unless it had no puck at all.
                prop_assert!(
                    !p.continuous || w.pucks.is_empty(),
                    "a continuous mission never delivers everything"
                );
                prop_assert_eq!(rep.mission.undelivered, 0);
                prop_assert!(working.iter().all(|r| stopped(r)));
            }
            EndReason::Stalled => {
                prop_assert!(rep.mission.undelivered > 0);
                prop_assert!(!working.is_empty() && working.iter().all(|r| stopped(r)));
            }
            EndReason::NoRobotLeft => prop_assert!(working.is_empty()),
            EndReason::MaxTime => prop_assert!(false, "max_time is far beyond {} steps", MAX_STEPS),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(32)))]

    #[test]
    fn random_missions_keep_every_invariant(p in params()) {
        check_run(&p)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(16)))]

    /// Many robots in a small arena pushing for the same pucks is where
    /// contacts and claims are most likely to go wrong.
    #[test]
    fn crowded_missions_keep_every_invariant(
        seed in any::<u64>(),
        robots in 4usize..=8,
        claims in prop_oneof![Just(Claims::Global), Just(Claims::Range(3.0)), Just(Claims::None)],
    ) {
        let mut sim = Simulation::new(common::crowded(robots, claims, seed)).unwrap();
        let mut c = Checker::new(&sim);
        prop_assert!(c.check(&sim).is_empty());
        for _ in 0..MAX_STEPS {
            if sim.ended().is_some() {
                break;
            }
            sim.step();
            let errs = c.check(&sim);
            prop_assert!(errs.is_empty(), "{:#?}", errs);
        }
    }
}
