//! Placing a team around its start point skips the rings already full, and
//! still picks exactly the spots trying every candidate picks.

mod common;

use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::rng;
use forage_core::scenario::{Scenario, TeamKind};
use forage_core::world::World;
use proptest::prelude::*;

/// Robots' (position, facing) placed by `add_robots` (or the exhaustive
/// reference) into `sc`'s world without its team.
fn placed(sc: &Scenario, exhaustive: bool) -> Result<Vec<(Vec2, Vec2)>, String> {
    let mut empty = sc.clone();
    empty.robots.count = 0;
    let mut w = World::new(&empty).map_err(|e| e.to_string())?;
    let mut rng = rng::stream(sc.seed, rng::STREAM_ROBOTS);
    if exhaustive {
        w.add_robots_exhaustive(sc, sc.robots.count, None, 0.0, &mut rng)?;
    } else {
        w.add_robots(sc, sc.robots.count, None, 0.0, &mut rng)?;
    }
    Ok(w.robots.iter().map(|r| (r.pos, r.facing)).collect())
}

fn crowd(robots: usize, side: f64, start: Vec2, seed: u64) -> Scenario {
    let mut sc = common::arena_mission(side, side, robots, &[3], false, TeamKind::Homogeneous, seed);
    sc.arena.start = start;
    sc
}

#[test]
fn pruned_placement_is_the_exhaustive_search() {
    // In the open, in a corner (two walls), against one wall, and around
    // a circle and a rectangle (which the pruning does not count).
    for (robots, side, start) in [
        (300, 60.0, Vec2::new(30.0, 30.0)),
        (300, 40.0, Vec2::new(2.5, 3.0)),
        (150, 16.0, Vec2::new(8.0, 1.0)),
    ] {
        let mut sc = crowd(robots, side, start, 7);
        sc.obstacles.push(Obstacle::Circle {
            centre: start + Vec2::new(4.0, 4.0),
            radius: 1.5,
        });
        sc.obstacles.push(Obstacle::Rect {
            rect: Rect {
                min: start + Vec2::new(-5.0, 5.0),
                max: start + Vec2::new(-3.0, 7.0),
            },
        });
        sc.pucks.clear();
        assert_eq!(
            placed(&sc, false),
            placed(&sc, true),
            "{robots} robots at {start:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Whatever the arena, start, obstacles, body and seed.
    #[test]
    fn pruned_placement_matches_everywhere(
        robots in 1usize..160,
        side in 12.0f64..40.0,
        start in (0.0f64..1.0, 0.0f64..1.0),
        circles in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.2f64..3.0), 0..4),
        radius in 0.2f64..1.0,
        seed in 0u64..1000,
    ) {
        let start = Vec2::new(1.0 + start.0 * (side - 2.0), 1.0 + start.1 * (side - 2.0));
        let mut sc = crowd(robots, side, start, seed);
        sc.pucks.clear();
        sc.robots.body.radius = radius;
        for (x, y, r) in circles {
            let centre = Vec2::new(x * side, y * side);
            if centre.dist(start) > r + radius + 0.1 {
                sc.obstacles.push(Obstacle::Circle { centre, radius: r });
            }
        }
        prop_assert_eq!(placed(&sc, false), placed(&sc, true));
    }
}

#[test]
fn a_world_larger_than_memory_is_an_error_not_an_abort() {
    use forage_core::scenario::Placement;
    use forage_core::BuildError;
    // More pucks than any machine can address: the reservation fails and
    // names the field, before a single puck is placed.
    let mut sc = common::mission(2, &[3], false, TeamKind::Homogeneous, 1);
    if let Placement::Random { count, .. } = &mut sc.pucks[0].placement {
        *count = usize::MAX / 4;
    } else {
        panic!("the common mission places its pucks at random");
    }
    match World::new(&sc) {
        Err(e @ BuildError::OutOfMemory { .. }) => {
            let (field, detail) = e.field_and_detail();
            assert_eq!(field, "pucks");
            assert!(
                detail.contains("not enough memory to build the world"),
                "{detail}"
            );
        }
        other => panic!("expected OutOfMemory, got {:?}", other.map(|_| ())),
    }
    let mut sc = common::mission(2, &[3], false, TeamKind::Homogeneous, 1);
    sc.robots.count = usize::MAX / 4;
    match World::new(&sc) {
        Err(BuildError::OutOfMemory { field, .. }) => assert_eq!(field, "robots.count"),
        other => panic!("expected OutOfMemory, got {:?}", other.map(|_| ())),
    }
}
