//! The obstacle grid (`forage_core::grid::ObstacleGrid`) against the whole
//! obstacle list on random small worlds: the contact move, wall and
//! obstacle avoidance and the occlusion test give bit-identical answers
//! through the grid and by brute force, and the grid's near list holds
//! every obstacle within reach, in id order.

use forage_core::contacts::solid_move;
use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::grid::{NearObstacles, ObstacleGrid, FEW_OBSTACLES};
use forage_core::motion::avoid_static;
use forage_core::scenario::defaults;
use proptest::prelude::*;

const W: f64 = 31.0;
const H: f64 = 30.0;

/// Circles and rectangles, small and large, some poking out of the arena.
fn obstacle() -> impl Strategy<Value = Obstacle> {
    prop_oneof![
        (-1.0f64..32.0, -1.0f64..31.0, 0.05f64..3.0).prop_map(|(x, y, r)| Obstacle::Circle {
            centre: Vec2::new(x, y),
            radius: r,
        }),
        (-1.0f64..32.0, -1.0f64..31.0, 0.05f64..6.0, 0.05f64..6.0).prop_map(|(x, y, w, h)| Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(x, y),
                max: Vec2::new(x + w, y + h),
            },
        }),
    ]
}

fn arena() -> Rect {
    Rect {
        min: Vec2::ZERO,
        max: Vec2::new(W, H),
    }
}

fn point() -> impl Strategy<Value = Vec2> {
    (-0.5f64..31.5, -0.5f64..30.5).prop_map(|(x, y)| Vec2::new(x, y))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A robot's contact move (cut short, then slid), its wall and obstacle
    /// avoidance and its sight lines come out bit for bit the same with the
    /// obstacles near it from the grid as with all of them.
    #[test]
    fn grid_answers_equal_brute_force(
        obstacles in proptest::collection::vec(obstacle(), (FEW_OBSTACLES + 1)..80),
        robots in proptest::collection::vec(
            (point(), -1.0f64..1.0, -1.0f64..1.0, 0.1f64..3.0, 0.1f64..1.0, point()),
            1..40,
        ),
    ) {
        let grid = ObstacleGrid::new(W, H, &obstacles);
        let mut near = NearObstacles::default();
        let motion = defaults::motion();
        for (from, dx, dy, speed, radius, seen) in robots {
            let step = Vec2::new(dx, dy) * speed;
            let list = grid.near(&obstacles, from, step.norm() + radius, &mut near).to_vec();
            // Every obstacle within reach of any point the move may try is listed, in id order.
            let reach = step.norm() + radius;
            let want: Vec<Obstacle> = obstacles
                .iter()
                .copied()
                .filter(|o| o.surface(from).0 <= reach)
                .collect();
            prop_assert!(want.iter().all(|o| list.contains(o)), "missing a near obstacle");
            let order: Vec<usize> = list
                .iter()
                .map(|o| obstacles.iter().position(|q| q == o).unwrap())
                .collect();
            prop_assert!(order.windows(2).all(|w| w[0] < w[1]), "not in id order: {order:?}");

            let brute = solid_move(from, step, radius, &arena(), &obstacles, &[]);
            let through = solid_move(from, step, radius, &arena(), &list, &[]);
            prop_assert_eq!(brute.pos.x.to_bits(), through.pos.x.to_bits());
            prop_assert_eq!(brute.pos.y.to_bits(), through.pos.y.to_bits());
            prop_assert_eq!(brute.blocked_by_robot, through.blocked_by_robot);

            let influence = grid.near(&obstacles, from, radius + motion.sphere_of_influence, &mut near);
            let a = avoid_static(from, radius, &arena(), &obstacles, &motion);
            let b = avoid_static(from, radius, &arena(), influence, &motion);
            prop_assert_eq!((a.x.to_bits(), a.y.to_bits()), (b.x.to_bits(), b.y.to_bits()));

            let blocked = obstacles.iter().any(|o| o.blocks_segment(from, seen));
            prop_assert_eq!(grid.blocks_segment(&obstacles, from, seen), blocked);
        }
    }
}

/// With few obstacles the grid hands back the whole list, and with many an
/// empty answer far from all of them.
#[test]
fn few_obstacles_are_used_whole_and_far_ones_are_skipped() {
    let few: Vec<Obstacle> = (0..FEW_OBSTACLES)
        .map(|k| Obstacle::Circle {
            centre: Vec2::new(1.0 + k as f64, 1.0),
            radius: 0.2,
        })
        .collect();
    let mut near = NearObstacles::default();
    let grid = ObstacleGrid::new(W, H, &few);
    assert_eq!(
        grid.near(&few, Vec2::new(25.0, 25.0), 1.0, &mut near).len(),
        FEW_OBSTACLES
    );
    let many: Vec<Obstacle> = (0..100)
        .map(|k| Obstacle::Circle {
            centre: Vec2::new(0.5 + (k % 10) as f64 * 0.3, 0.5 + (k / 10) as f64 * 0.3),
            radius: 0.1,
        })
        .collect();
    let grid = ObstacleGrid::new(W, H, &many);
    assert!(grid.near(&many, Vec2::new(25.0, 25.0), 1.0, &mut near).is_empty());
    // Near the cluster's corner obstacle at (0.5, 0.5): that one alone
    // (its neighbours' boxes start at 0.7).
    let got = grid.near(&many, Vec2::new(0.0, 0.0), 0.45, &mut near);
    assert_eq!(got, &many[..1]);
}
