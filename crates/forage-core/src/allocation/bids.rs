//! The joint strategies' bids as assignment problems, split into groups that hear each other or share no puck.

use super::choice::{Awards, Bid, Teammates};
use crate::id::{PuckId, RobotId};

use super::assignment::{Arc, Problem};

/// The bids as an assignment problem: persons are the bidding robots in
/// order, objects the pucks they bid on, in order of first appearance.
pub(super) fn problem(bids: &[Bid], persons: &mut Vec<RobotId>, objects: &mut Vec<PuckId>) -> Problem {
    persons.clear();
    objects.clear();
    let mut arcs = Vec::with_capacity(bids.len());
    let mut sorted: Vec<PuckId> = bids.iter().map(|b| b.puck).collect();
    sorted.sort_unstable();
    sorted.dedup();
    for b in bids {
        if persons.last() != Some(&b.robot) {
            persons.push(b.robot);
        }
        let object = sorted.binary_search(&b.puck).unwrap_or(0);
        arcs.push(Arc {
            person: persons.len() - 1,
            object,
            benefit: b.benefit,
        });
    }
    *objects = sorted;
    Problem {
        persons: persons.len(),
        objects: objects.len(),
        arcs,
    }
}

/// Splits bids (robot-id order) into groups of robots connected by
/// messages: within `team.comm_range` of each other, transitively.
pub(super) fn groups(bids: &[Bid], team: &Teammates) -> Vec<Vec<Bid>> {
    let mut robots: Vec<RobotId> = bids.iter().map(|b| b.robot).collect();
    robots.dedup();
    if robots.is_empty() {
        return Vec::new();
    }
    let r = team.comm_range;
    let mut parent: Vec<usize> = (0..robots.len()).collect();
    if r.is_infinite() {
        parent.iter_mut().for_each(|p| *p = 0);
    } else if r > 0.0 {
        for (a, &ra) in robots.iter().enumerate() {
            team.grid.for_each_within(team.positions[ra], r, |j, _| {
                if let Ok(b) = robots.binary_search(&j) {
                    let (x, y) = (find(&mut parent, a), find(&mut parent, b));
                    if x != y {
                        parent[x.max(y)] = x.min(y);
                    }
                }
            });
        }
    }
    collect_groups(bids, &robots, &mut parent)
}

/// Splits bids (robot-id order) into the components of the bid graph:
/// robots linked by bidding on a common puck. Components share no robot
/// and no puck, so solving each alone gives the same optimum (and the same
/// greedy outcome) as solving them together, at a fraction of the cost.
pub(super) fn components(bids: &[Bid]) -> Vec<Vec<Bid>> {
    let mut robots: Vec<RobotId> = bids.iter().map(|b| b.robot).collect();
    robots.dedup();
    let mut parent: Vec<usize> = (0..robots.len()).collect();
    let mut by_puck: Vec<(PuckId, usize)> = Vec::with_capacity(bids.len());
    let mut person = 0;
    for b in bids {
        if robots[person] != b.robot {
            person += 1;
        }
        by_puck.push((b.puck, person));
    }
    by_puck.sort_unstable();
    for w in by_puck.windows(2) {
        if w[0].0 == w[1].0 {
            let (x, y) = (find(&mut parent, w[0].1), find(&mut parent, w[1].1));
            if x != y {
                parent[x.max(y)] = x.min(y);
            }
        }
    }
    collect_groups(bids, &robots, &mut parent)
}

pub(super) fn find(p: &mut [usize], mut i: usize) -> usize {
    while p[i] != i {
        p[i] = p[p[i]];
        i = p[i];
    }
    i
}

/// The bids of each union-find root, groups in order of their first robot.
pub(super) fn collect_groups(bids: &[Bid], robots: &[RobotId], parent: &mut [usize]) -> Vec<Vec<Bid>> {
    let mut out: Vec<Vec<Bid>> = Vec::new();
    let mut slot = vec![usize::MAX; robots.len()];
    let mut person = 0;
    for b in bids {
        if robots[person] != b.robot {
            person += 1;
        }
        let root = find(parent, person);
        if slot[root] == usize::MAX {
            slot[root] = out.len();
            out.push(Vec::new());
        }
        out[slot[root]].push(*b);
    }
    out
}

pub(super) fn award(solution: &[Option<usize>], persons: &[RobotId], objects: &[PuckId], out: &mut Awards) {
    for (i, o) in solution.iter().enumerate() {
        if let Some(j) = o {
            out.awards.push((persons[i], objects[*j]));
        }
    }
}

/// One message per bid, counted on its bidder (bids in robot-id order).
pub(super) fn bid_messages(bids: &[Bid], out: &mut Awards) {
    let mut i = 0;
    while i < bids.len() {
        let r = bids[i].robot;
        let n = bids[i..].iter().take_while(|b| b.robot == r).count();
        out.messages.push((r, n as u64));
        i += n;
    }
}

/// One message per award from `first` on, counted on the robot it goes to.
pub(super) fn award_messages(first: usize, out: &mut Awards) {
    for i in first..out.awards.len() {
        let robot = out.awards[i].0;
        out.messages.push((robot, 1));
    }
}
