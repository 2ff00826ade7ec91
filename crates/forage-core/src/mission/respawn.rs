//! Continuous foraging: where and as what a delivered puck comes back, and
//! the step change in the mix of kinds (Lerman et al. 2006).
//!
//! A respawn is a new puck (a new id, `appeared_at` = its delivery time),
//! never a delivered one brought back, so "delivered stays delivered" and
//! the puck-conservation invariant stay as they are: pucks in the world =
//! initial + added by events + respawned, and in a continuous mission the
//! pucks in play (free, claimed or carried) stay constant between events.

use crate::geom::{Region, Vec2};
use crate::grid::Grid;
use crate::id::{IdVec, KindId, PuckId};
use crate::rng::SimRng;
use crate::world::{HomeIndex, Puck, PuckState, World};
use rand::seq::SliceRandom;

/// Samples tried in a region before a respawn gives up (as initial placement).
const TRIES: usize = 10_000;

/// Target counts per kind for `total` pucks at `fractions`: largest
/// remainder, ties to the lower kind index, so the counts sum to `total`.
pub fn targets(fractions: &[f64], total: usize) -> Vec<usize> {
    let exact: Vec<f64> = fractions.iter().map(|f| f * total as f64).collect();
    let mut out: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
    let mut left = total.saturating_sub(out.iter().sum());
    let mut order: Vec<usize> = (0..fractions.len()).collect();
    order.sort_by(|&a, &b| {
        (exact[b] - exact[b].floor())
            .total_cmp(&(exact[a] - exact[a].floor()))
            .then(a.cmp(&b))
    });
    for &k in order.iter().cycle().take(order.len() * 2) {
        if left == 0 {
            break;
        }
        out[k] += 1;
        left -= 1;
    }
    out
}

/// Pucks in play (free, claimed or carried) per kind, by kind index.
pub fn in_play(pucks: &IdVec<PuckId, Puck>, kinds: usize) -> Vec<usize> {
    let mut n = vec![0; kinds];
    for p in pucks
        .iter()
        .filter(|p| !matches!(p.state, PuckState::Delivered(_)))
    {
        n[p.kind.index()] += 1;
    }
    n
}

/// The kind a delivered puck of `kind` comes back as: its own, unless the
/// mix has targets (after a step change) and another kind is further below
/// its target (ties to the puck's own kind, then the lower index).
/// `in_play` counts the pucks in play without the delivered one, by kind index.
pub fn respawn_kind(kind: KindId, in_play: &[usize], fractions: Option<&[f64]>) -> KindId {
    let Some(f) = fractions else { return kind };
    let t = targets(f, in_play.iter().sum::<usize>() + 1);
    let deficit = |k: usize| t[k] as i64 - in_play[k] as i64;
    let mut best = kind.index();
    for k in 0..in_play.len() {
        if deficit(k) > deficit(best) {
            best = k;
        }
    }
    KindId::new(best)
}

/// Re-draws free (unclaimed) pucks towards `fractions` of the pucks in
/// play: pucks of kinds above their target, taken in a random order, turn
/// into kinds below theirs (lowest index first). Claimed and carried pucks
/// keep their kind, so a shortfall they cause is made up by respawns.
/// Shape, size and radius stay. Returns how many pucks changed kind.
pub fn redraw(world: &mut World, fractions: &[f64], rng: &mut SimRng) -> usize {
    let mut have = in_play(&world.pucks, world.kinds.len());
    let want = targets(fractions, have.iter().sum());
    let mut free: Vec<PuckId> = world
        .pucks
        .iter()
        .filter(|p| p.state == PuckState::Free)
        .map(|p| p.id)
        .collect();
    free.shuffle(rng);
    let mut changed = 0;
    for id in free {
        let k = world.pucks[id].kind.index();
        if have[k] <= want[k] {
            continue;
        }
        let Some(to) = (0..have.len()).find(|&j| have[j] < want[j]) else {
            break;
        };
        world.pucks[id].kind = KindId::new(to);
        have[k] -= 1;
        have[to] += 1;
        changed += 1;
    }
    changed
}

/// What a respawn may look at to find a clear spot.
pub struct Ground<'a> {
    /// Pucks on the ground by position, as of its last rebuild (grasped
    /// ones are filtered by state).
    pub grid: &'a Grid<PuckId>,
    /// Pucks with ids from here on are newer than the grid.
    pub fresh_from: PuckId,
    /// The largest puck radius in the mission.
    pub max_radius: f64,
    pub homes: &'a HomeIndex,
}

/// A spot in `spawn` where a puck of `radius` lies inside the arena, clear
/// of obstacles, homes and every puck on the ground, drawn uniformly from
/// the region (a fixed position's zero-radius disc: the free spot nearest
/// it). `None` when there is no room.
pub fn spot(world: &World, spawn: &Region, radius: f64, ground: &Ground, rng: &mut SimRng) -> Option<Vec2> {
    let clear = |p: Vec2| {
        if !world.arena.shrink(radius).contains(p)
            || ground.homes.covers(world, p, radius)
            || world.obstacles.iter().any(|o| o.surface(p).0 < radius)
        {
            return false;
        }
        let mut hit = false;
        ground
            .grid
            .for_each_within(p, radius + ground.max_radius, |i, q| {
                let o = &world.pucks[i];
                hit |= o.state.on_ground() && q.dist(p) < radius + o.radius;
            });
        !hit && world.pucks[ground.fresh_from..]
            .iter()
            .all(|o| !o.state.on_ground() || o.pos.dist(p) >= radius + o.radius)
    };
    if spawn.area() == 0.0 {
        return world.spot_where(spawn.centre(), radius, rng, clear);
    }
    (0..TRIES).map(|_| spawn.sample(rng)).find(|&p| clear(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_sum_to_the_total_and_follow_the_fractions() {
        assert_eq!(targets(&[0.5, 0.5], 15), vec![8, 7]);
        assert_eq!(targets(&[0.8, 0.2], 15), vec![12, 3]);
        assert_eq!(targets(&[1.0 / 3.0; 3], 10), vec![4, 3, 3]);
        assert_eq!(targets(&[0.0, 1.0], 7), vec![0, 7]);
        for n in 0..50 {
            assert_eq!(targets(&[0.3, 0.45, 0.25], n).iter().sum::<usize>(), n);
        }
    }

    #[test]
    fn respawns_fill_the_kind_furthest_below_its_share() {
        // No step change: the same kind.
        let k = KindId::new;
        assert_eq!(respawn_kind(k(1), &[5, 4], None), k(1));
        // 10 in play at 80/20 wants 8/2; 9 left (one delivered) as 4 + 5.
        assert_eq!(respawn_kind(k(1), &[4, 5], Some(&[0.8, 0.2])), k(0));
        // At target: the puck's own kind.
        assert_eq!(respawn_kind(k(1), &[8, 1], Some(&[0.8, 0.2])), k(1));
    }
}
