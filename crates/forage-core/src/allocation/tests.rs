//! The strategies against hand-worked cases.

use super::bids::components;
use super::*;
use crate::geom::Vec2;
use crate::grid::Grid;
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::scenario::LermanRule;
use crate::scenario::{AuctionParams, LermanParams, ThresholdParams};

fn c(puck: u32, x: f64, y: f64) -> Candidate {
    Candidate {
        puck: PuckId(puck),
        pos: Vec2::new(x, y),
        kind: KindId(0),
    }
}

fn at(pos: Vec2, at_home: Option<Vec2>) -> Chooser {
    Chooser {
        id: RobotId(0),
        pos,
        at_home,
        now: 0.0,
    }
}

fn max_priority(robot: &Chooser, cands: &[Candidate]) -> Option<PuckId> {
    let mut rng = crate::rng::robot_stream(1, 0);
    MaxPriority.choose(robot, &mut Memory::default(), cands, &mut rng)
}

/// Lerman's transition function, against hand-worked values.
#[test]
fn lerman_transition_function() {
    let mut p = LermanParams::default();
    // Default: the deficit itself, never negative.
    for (d, f) in [(-0.5, 0.0), (0.0, 0.0), (0.3, 0.3), (1.0, 1.0)] {
        assert_eq!(p.switch_probability(d), f, "d = {d}");
    }
    // Linear with a floor and a gain: 0.05 + 2 d, clipped to [0, 1].
    p.epsilon = 0.05;
    p.alpha = 2.0;
    for (d, f) in [(-0.5, 0.0), (-0.01, 0.03), (0.0, 0.05), (0.2, 0.45), (0.6, 1.0)] {
        assert!((p.switch_probability(d) - f).abs() < 1e-12, "d = {d}");
    }
    // Step: epsilon without a deficit, epsilon + alpha with one.
    p.rule = LermanRule::Step;
    p.alpha = 0.5;
    for (d, f) in [(-0.5, 0.05), (0.0, 0.05), (0.01, 0.55), (0.9, 0.55)] {
        assert!((p.switch_probability(d) - f).abs() < 1e-12, "d = {d}");
    }
}

#[test]
fn rule_one_nearest_to_robot_away_from_home() {
    // Robot at (10, 10); home at (0, 0). Puck 1 is nearest the robot,
    // puck 0 nearest the home.
    let cands = [c(0, 2.0, 2.0), c(1, 11.0, 10.5), c(2, 14.0, 14.0)];
    assert_eq!(
        max_priority(&at(Vec2::new(10.0, 10.0), None), &cands),
        Some(PuckId(1))
    );
}

#[test]
fn rule_two_nearest_to_home_when_at_home() {
    // Same pucks, robot standing in the home at (0, 0) but slightly
    // off-centre towards puck 1: rule II measures from the home centre.
    let cands = [c(0, 3.0, 1.0), c(1, 0.5, 3.5), c(2, 14.0, 14.0)];
    // |(3,1)| = 3.162, |(0.5,3.5)| = 3.536 from the home centre;
    // from the robot at (0.4, 1.0): 2.6 vs 2.51 -> rule I would pick 1.
    assert_eq!(
        max_priority(&at(Vec2::new(0.4, 1.0), None), &cands),
        Some(PuckId(1))
    );
    assert_eq!(
        max_priority(&at(Vec2::new(0.4, 1.0), Some(Vec2::ZERO)), &cands),
        Some(PuckId(0))
    );
}

#[test]
fn ties_go_to_the_lower_id_and_empty_gives_none() {
    let cands = [c(5, 1.0, 0.0), c(3, -1.0, 0.0)];
    assert_eq!(max_priority(&at(Vec2::ZERO, None), &cands), Some(PuckId(3)));
    assert_eq!(max_priority(&at(Vec2::ZERO, None), &[]), None);
}

#[test]
fn random_choice_is_uniform_over_the_candidates() {
    let cands = [c(0, 1.0, 0.0), c(4, 2.0, 0.0), c(9, 3.0, 0.0)];
    let mut rng = crate::rng::robot_stream(3, 1);
    let mut counts = [0usize; 10];
    let n = 30_000;
    for _ in 0..n {
        let p = RandomChoice.choose(&at(Vec2::ZERO, None), &mut Memory::default(), &cands, &mut rng);
        counts[p.unwrap().index()] += 1;
    }
    // Each third within 4 standard deviations (sd = sqrt(n * 1/3 * 2/3) ~ 82).
    for p in [0, 4, 9] {
        assert!((counts[p] as f64 - n as f64 / 3.0).abs() < 330.0, "{counts:?}");
    }
    assert_eq!(
        RandomChoice.choose(&at(Vec2::ZERO, None), &mut Memory::default(), &[], &mut rng),
        None
    );
}

#[test]
fn threshold_response_is_the_quadratic_rule_and_engagement_follows_it() {
    assert_eq!(Threshold::response(0.0, 1.0), 0.0);
    assert!((Threshold::response(2.0, 2.0) - 0.5).abs() < 1e-12);
    assert!((Threshold::response(1.0, 3.0) - 0.1).abs() < 1e-12);
    // One puck in view, theta = 3 for every robot: engaged 1 time in 10.
    let t = Threshold(ThresholdParams {
        theta: 3.0,
        spread: 0.0,
        ..ThresholdParams::default()
    });
    let mut rng = crate::rng::robot_stream(5, 2);
    let n = 20_000;
    let engaged = (0..n)
        .filter(|_| {
            t.choose(
                &at(Vec2::ZERO, None),
                &mut Memory::default(),
                &[c(7, 1.0, 1.0)],
                &mut rng,
            )
            .is_some()
        })
        .count();
    // sd = sqrt(n * 0.1 * 0.9) ~ 42.
    assert!((engaged as f64 - 2000.0).abs() < 170.0, "{engaged}");
}

fn bid(robot: u32, puck: u32, benefit: f64) -> Bid {
    Bid {
        robot: RobotId(robot),
        puck: PuckId(puck),
        benefit,
    }
}

#[test]
fn bids_split_into_components_that_share_no_puck() {
    // Robots 1 and 4 share puck 7; robot 2 is alone; robot 9 shares puck 3 with 4.
    let bids = [
        bid(1, 7, 5.0),
        bid(2, 8, 1.0),
        bid(4, 3, 2.0),
        bid(4, 7, 1.0),
        bid(9, 3, 4.0),
    ];
    let groups = components(&bids);
    let robots: Vec<Vec<u32>> = groups
        .iter()
        .map(|g| g.iter().map(|b| b.robot.0).collect())
        .collect();
    assert_eq!(robots, vec![vec![1, 4, 4, 9], vec![2]]);
    // Optimal over the components: 1 takes 7, 9 takes 3, 2 takes 8 (4 idle).
    let grid = Grid::new(10.0, 10.0, 1.0);
    let positions = IdVec::from(vec![Vec2::ZERO; 10]);
    let team = Teammates {
        grid: &grid,
        positions: &positions,
        shown: &IdVec::new(),
        shown_by_kind: &[],
        sensor_range: 1.0,
        comm_range: f64::INFINITY,
    };
    let mut out = Awards::default();
    Optimal(AuctionParams::default()).assign(&bids, &team, &mut out);
    out.awards.sort();
    let award = |r, p| (RobotId(r), PuckId(p));
    assert_eq!(out.awards, vec![award(1, 7), award(2, 8), award(9, 3)]);
    let mut greedy = Awards::default();
    Auction(AuctionParams::default()).assign(&bids, &team, &mut greedy);
    greedy.awards.sort();
    assert_eq!(greedy.awards, vec![award(1, 7), award(2, 8), award(9, 3)]);
    // As a deployed protocol sends them, counted on the robot concerned:
    // one per bid (5) and one per award (3) for both; robot 4 bid twice
    // and won nothing, robot 1 bid once and won once.
    for out in [&out, &greedy] {
        let per = |r: u32| -> u64 {
            out.messages
                .iter()
                .filter(|m| m.0 == RobotId(r))
                .map(|m| m.1)
                .sum()
        };
        assert_eq!(out.messages.iter().map(|m| m.1).sum::<u64>(), 5 + 3);
        assert_eq!([per(1), per(2), per(4), per(9)], [2, 2, 2, 2]);
    }
}

#[test]
fn window_keeps_the_last_h_observations() {
    let mut w = Window::default();
    for k in [0, 0, 1, 1, 1] {
        w.push(KindId(k), 4);
    }
    // Holds 0, 1, 1, 1.
    assert_eq!(w.len(), 4);
    assert!((w.fraction(KindId(1)) - 0.75).abs() < 1e-12);
    w.push(KindId(2), 4);
    w.push(KindId(2), 4);
    // Holds 1, 1, 2, 2.
    assert!((w.fraction(KindId(2)) - 0.5).abs() < 1e-12);
    assert_eq!(w.fraction(KindId(0)), 0.0);
}

/// Counts (pucks, teammates) of a robot driving from (0, 0) to (40, 0) at
/// 1 m/s past a cluster of five pucks at x = 20 and two teammates, seeing
/// 8 m, under `observe`; also returns the kinds counted.
fn pass_cluster(observe: crate::scenario::Observe, looking: bool) -> ((u64, u64), Vec<KindId>) {
    use super::observe::sightings;
    let pucks: Vec<Candidate> = [
        (20.0, 3.0, 0),
        (20.5, 3.2, 0),
        (19.6, 2.7, 1),
        (20.2, 3.6, 0),
        (19.9, 3.3, 1),
    ]
    .iter()
    .enumerate()
    .map(|(i, &(x, y, k))| Candidate {
        puck: PuckId(i as u32),
        pos: Vec2::new(x, y),
        kind: KindId(k),
    })
    .collect();
    let positions = IdVec::from(vec![Vec2::ZERO, Vec2::new(21.0, -2.0), Vec2::new(22.0, -2.5)]);
    let shown = IdVec::from(vec![KindId(0), KindId(0), KindId(1)]);
    let mut grid = Grid::new(50.0, 50.0, 4.0);
    let mut memory = Memory::default();
    let mut rng = crate::rng::robot_stream(1, 0);
    let mut kinds = Vec::new();
    for step in 0..=400 {
        let now = step as f64 * 0.1;
        let pos = Vec2::new(now, 0.0);
        let mut at = positions.clone();
        at[RobotId(0)] = pos;
        grid.rebuild(at.iter().enumerate().map(|(i, &p)| (RobotId(i as u32), p)));
        let team = Teammates {
            grid: &grid,
            positions: &at,
            shown: &shown,
            shown_by_kind: &[2, 1],
            sensor_range: 8.0,
            comm_range: 0.0,
        };
        let in_view: Vec<Candidate> = pucks.iter().filter(|c| c.pos.dist(pos) <= 8.0).copied().collect();
        let obs = Observation {
            robot: RobotId(0),
            pos,
            now,
            dt: 0.1,
            kinds: 2,
            candidates: if looking { &in_view } else { &[] },
            observe,
            forget_s: 30.0,
            expiry: crate::scenario::defaults::EXPIRY,
            in_view: match observe {
                crate::scenario::Observe::Fair => &in_view,
                crate::scenario::Observe::Nearest => &[],
            },
            working_on: None,
            delivered: 0,
            may_take: &|_| true,
            team: &team,
        };
        kinds.extend(sightings(&mut memory, &obs, 1.0, &mut rng).pucks);
    }
    (memory.sightings, kinds)
}

/// The fair model counts each of the five pucks once and each teammate
/// once on one pass, searching or not; the nearest-only model counts one
/// puck over and over (the nearest, again every `observe_s` = 1 s) and
/// nothing at all while the robot is not looking for a puck.
#[test]
fn a_pass_by_a_cluster_counts_each_puck_once() {
    use crate::scenario::Observe;
    for looking in [true, false] {
        let ((p, r), mut kinds) = pass_cluster(Observe::Fair, looking);
        assert_eq!((p, r), (5, 2), "looking = {looking}");
        kinds.sort();
        assert_eq!(kinds, vec![KindId(0), KindId(0), KindId(0), KindId(1), KindId(1)]);
    }
    // The old model, by hand: the cluster is within 8 m of the robot for
    // about 15 s (|x - 20| <= sqrt(8^2 - 3^2) = 7.4); the nearest puck is
    // counted on every whole second in view and whenever another becomes
    // the nearest (17 times here).
    let ((p, r), _) = pass_cluster(Observe::Nearest, true);
    assert!((15..=20).contains(&p), "nearest-only counted {p} pucks");
    assert!(r > 2, "nearest-only re-counts teammates: {r}");
    let ((p, _), _) = pass_cluster(Observe::Nearest, false);
    assert_eq!(p, 0, "nearest-only counts no puck while not looking");
}

/// Counts of five pucks in view of a robot parked by them for `secs`,
/// under `expiry`: (step, puck ids counted) for each step that counted any.
fn parked_counts(expiry: crate::scenario::Expiry, secs: f64) -> Vec<(usize, Vec<PuckId>)> {
    use super::observe::sightings;
    use crate::scenario::Observe;
    let pucks: Vec<Candidate> = (0..5).map(|i| c(i, 1.0 + i as f64, 0.0)).collect();
    let grid = Grid::new(10.0, 10.0, 1.0);
    let positions = IdVec::from(vec![Vec2::ZERO]);
    let shown = IdVec::from(vec![KindId(0)]);
    let team = Teammates {
        grid: &grid,
        positions: &positions,
        shown: &shown,
        shown_by_kind: &[1],
        sensor_range: 8.0,
        comm_range: 0.0,
    };
    let mut memory = Memory::default();
    let mut rng = crate::rng::robot_stream(1, 0);
    let mut when = Vec::new();
    for step in 0..=(secs * 10.0).round() as usize {
        let now = step as f64 * 0.1;
        let obs = Observation {
            robot: RobotId(0),
            pos: Vec2::ZERO,
            now,
            dt: 0.1,
            kinds: 1,
            candidates: &[],
            observe: Observe::Fair,
            forget_s: 30.0,
            expiry,
            in_view: &pucks,
            working_on: None,
            delivered: 0,
            may_take: &|_| true,
            team: &team,
        };
        if !sightings(&mut memory, &obs, 1.0, &mut rng).pucks.is_empty() {
            // Counted this step: remembered from now.
            let counted = memory.counted_pucks.iter().filter(|e| e.1 == now).map(|e| e.0);
            when.push((step, counted.collect()));
        }
    }
    when
}

/// With `expiry = "fixed"` a puck that stays in view is counted again
/// exactly after `forget_s`: a robot parked by five pucks for 65 s counts
/// them at 0, 30 and 60 s, all five together.
#[test]
fn fair_counts_again_after_forget_s() {
    let when: Vec<(usize, usize)> = parked_counts(crate::scenario::Expiry::Fixed, 65.0)
        .into_iter()
        .map(|(s, ids)| (s, ids.len()))
        .collect();
    assert_eq!(when, vec![(0, 5), (300, 5), (600, 5)]);
}

/// With `expiry = "staggered"` (the default) each puck is counted again
/// no sooner than `forget_s` = 30 s after its last count and then at the
/// rate 1 / 30 s, each on its own clock: over 3 000 s the gaps between one
/// puck's counts are all >= 30 s and average 60 s (30 + an exponential of
/// mean 30; 5 x ~50 gaps, so the mean is within +-8 s at 3.5 SD), and the
/// five are no longer counted in the same step after the first.
#[test]
fn staggered_expiry_recounts_each_puck_on_its_own_clock() {
    let when = parked_counts(crate::scenario::Expiry::Staggered, 3000.0);
    assert_eq!(when[0], (0, (0..5).map(PuckId).collect::<Vec<_>>()));
    let mut gaps = Vec::new();
    for p in 0..5 {
        let steps: Vec<usize> = when
            .iter()
            .filter(|(_, ids)| ids.contains(&PuckId(p)))
            .map(|(s, _)| *s)
            .collect();
        gaps.extend(steps.windows(2).map(|w| (w[1] - w[0]) as f64 / 10.0));
    }
    assert!(gaps.iter().all(|&g| g >= 30.0 - 1e-9), "{gaps:?}");
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    assert!(
        (mean - 60.0).abs() < 8.0,
        "mean gap {mean} s over {} gaps",
        gaps.len()
    );
    let together = when.iter().skip(1).filter(|(_, ids)| ids.len() == 5).count();
    assert_eq!(together, 0, "{when:?}");
}
