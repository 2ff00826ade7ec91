//! Rectangular homes and disc puck regions in running missions.

mod common;

use common::{pucks_at, run_checked};
use forage_core::geom::{Rect, Region, Vec2};
use forage_core::metrics::EndReason;
use forage_core::scenario::{defaults, HomeSpec, Placement, TeamKind};
use forage_core::world::World;
use forage_core::Simulation;
use proptest::prelude::*;

fn strip(min: (f64, f64), max: (f64, f64)) -> Region {
    Region::Rect {
        rect: Rect {
            min: Vec2::new(min.0, min.1),
            max: Vec2::new(max.0, max.1),
        },
    }
}

/// Every puck reaches a strip home along the west wall, whichever way the
/// robots test "near home" (centre inside, or within reach of the edge).
#[test]
fn a_strip_home_receives_every_puck() {
    for near_test in [
        defaults::physics().near_test,
        defaults::physics_missionlab().near_test,
    ] {
        for seed in 1..=3 {
            let mut sc = common::arena_mission(16.0, 14.0, 3, &[6, 4], false, TeamKind::Homogeneous, seed);
            sc.homes = vec![HomeSpec {
                region: strip((0.0, 0.0), (1.5, 14.0)),
                ..HomeSpec::disc("nest", Vec2::ZERO, 1.0)
            }];
            sc.arena.start = Vec2::new(8.0, 2.0);
            sc.physics.near_test = near_test;
            let mut sim = Simulation::new(sc).unwrap();
            run_checked(&mut sim, 40_000);
            let rep = sim.report();
            assert_eq!(
                rep.mission.end_reason,
                EndReason::AllDelivered,
                "seed {seed}, {near_test:?}"
            );
            assert_eq!(rep.mission.delivered, 10);
            assert!(rep.deliveries.iter().all(|d| d.home == "nest"));
            // Put down within reach of the strip (the gripper is just ahead).
            for p in &sim.world().pucks {
                assert!(
                    p.pos.x <= 1.5 + 2.0,
                    "seed {seed}: puck {} put down at {:?}",
                    p.id,
                    p.pos
                );
            }
        }
    }
}

/// A carrying robot heads for the home whose edge is nearest, not the one
/// whose centre is: beside a long strip, a disc home's centre can be
/// nearer than the strip's middle.
#[test]
fn the_nearest_home_is_nearest_by_its_edge() {
    for seed in 1..=3 {
        let mut sc = common::arena_mission(20.0, 30.0, 1, &[0], false, TeamKind::Homogeneous, seed);
        sc.homes = vec![
            HomeSpec {
                region: strip((0.0, 0.0), (2.0, 30.0)),
                ..HomeSpec::disc("strip", Vec2::ZERO, 1.0)
            },
            HomeSpec::disc("disc", Vec2::new(8.0, 25.0), 1.5),
        ];
        sc.arena.start = Vec2::new(3.0, 25.0);
        sc.pucks = vec![pucks_at(0, &[(4.0, 28.0)])];
        // From the puck, the strip's middle is 13.3 m away and the disc's centre
        // 5 m; their edges 2 m and 3.5 m.
        let mut sim = Simulation::new(sc).unwrap();
        run_checked(&mut sim, 20_000);
        let rep = sim.report();
        assert_eq!(rep.mission.end_reason, EndReason::AllDelivered, "seed {seed}");
        assert_eq!(rep.deliveries[0].home, "strip", "seed {seed}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random pucks drawn in a disc land inside it, inside the arena, off
    /// every home and apart from each other; and they spread over the disc
    /// (not only its middle): some lie in its outer ring.
    #[test]
    fn disc_regions_hold_their_pucks(
        seed in any::<u64>(),
        cx in 6.0..25.0f64,
        cy in 6.0..24.0f64,
        radius in 2.0..5.0f64,
        count in 10usize..30,
    ) {
        let mut sc = common::mission(2, &[0], false, TeamKind::Homogeneous, seed);
        let disc = Region::Disc { centre: Vec2::new(cx, cy), radius };
        if let Placement::Random { region, count: n } = &mut sc.pucks[0].placement {
            *region = disc;
            *n = count;
        }
        let w = World::new(&sc).unwrap();
        prop_assert_eq!(w.pucks.len(), count);
        let mut outer = 0;
        for p in &w.pucks {
            prop_assert!(disc.contains(p.pos), "{:?} outside {:?}", p.pos, disc);
            prop_assert!(w.homes.iter().all(|h| !h.region.overlaps_disc(p.pos, p.radius)));
            for q in &w.pucks.as_slice()[p.id.index() + 1..] {
                prop_assert!(p.pos.dist(q.pos) >= p.radius + q.radius);
            }
            // The outer ring r > 0.71 R holds half the area.
            if p.pos.dist(disc.centre()) > 0.71 * radius {
                outer += 1;
            }
        }
        prop_assert!(outer > 0, "no puck in the outer half of the disc");
    }
}
