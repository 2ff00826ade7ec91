//! Deciding one robot (phase 3): sense, fire at most one FSA transition,
//! choose a task, sum the motor schemas.

use super::scratch::{Intent, Slot, Wish};
use crate::allocation::{self, Allocator, Bid, Candidate, Chooser, Memory, Observation, Teammates};
use crate::geom::{Rect, Vec2};
use crate::grid::{Grid, NearObstacles};
use crate::id::{IdVec, RobotId};
use crate::mission::log::Event;
use crate::robot::fsa::{Behaviour, CompiledFsa};
use crate::robot::motion::{self, GoalKey, Seek};
use crate::robot::sensing::{HomeGoal, View};
use crate::scenario::{MotionParams, Observe, Scenario};
use crate::world::Robot;

/// What deciding one robot may read.
pub(super) struct Decide<'a> {
    pub view: View<'a>,
    pub fsa: &'a CompiledFsa,
    pub allocator: &'a dyn Allocator,
    /// Whether the allocator observes every step (see `Allocator::observes`).
    pub observes: bool,
    pub joint: Option<&'a dyn allocation::Joint>,
    pub team: Teammates<'a>,
    pub robot_grid: &'a Grid<RobotId>,
    pub parked: &'a IdVec<RobotId, bool>,
    pub arena: &'a Rect,
    pub sc: &'a Scenario,
}

/// One robot's sense -> FSA -> behaviour step: what it asks `apply` for
/// goes to `intent`, what its own move needs is returned; `candidates`,
/// `in_view` and `near` are scratch space; what the event log tells of
/// goes to `events`.
pub(super) fn decide_robot(
    ctx: &Decide,
    r: &mut Robot,
    memory: &mut Memory,
    intent: &mut Intent,
    candidates: &mut Vec<Candidate>,
    in_view: &mut Vec<Candidate>,
    bids: &mut Vec<Bid>,
    events: &mut Vec<Event>,
    near: &mut NearObstacles,
) -> Wish {
    let mut wish = Wish::STILL;
    let (view, fsa, sc) = (&ctx.view, ctx.fsa, ctx.sc);
    let mp = &sc.motion;
    let now = view.now;
    let max_step = sc.robots.body.max_speed * sc.dt;
    let per = view.perceive(r);
    if per.target_lost {
        r.metrics.conflicts += 1;
        if let Some(t) = r.target {
            events.push(Event::Conflict { robot: r.id, puck: t });
        }
    }
    if !per.target_valid {
        r.target = None;
    }
    r.home_goal = match (r.carrying, per.goal) {
        (Some(_), Some(HomeGoal::Home(h))) => {
            if r.home_goal != Some(h) {
                r.home_area = per.home_area;
            }
            Some(h)
        }
        _ => None,
    };
    candidates.clear();
    if r.carrying.is_none() && r.target.is_none() && fsa.looks_for_pucks[r.state] {
        view.candidates(r, candidates);
    }
    if ctx.observes {
        let observe = sc.allocation.observe;
        in_view.clear();
        if observe == Observe::Fair {
            view.in_view(r, in_view);
        }
        let pucks = view.pucks;
        let obs = Observation {
            robot: r.id,
            pos: r.pos,
            now,
            dt: sc.dt,
            kinds: view.kinds.len(),
            candidates,
            observe,
            forget_s: sc.allocation.forget_s,
            expiry: sc.allocation.expiry,
            in_view,
            working_on: r.carrying.or(r.target).map(|p| pucks[p].kind),
            delivered: r.metrics.delivered,
            may_take: &|k| view.may_take(r, k),
            team: &ctx.team,
        };
        // The robot is borrowed by `may_take`: draw from a copy of its RNG.
        let mut rng = r.rng.clone();
        let sent = ctx.allocator.observe(memory, &obs, &mut rng);
        r.rng = rng;
        r.metrics.messages += sent;
    }
    // One transition per step, the first whose condition holds.
    if let Some(next) = view.next_state(fsa, r, &per, candidates) {
        enter(r, next, fsa.behaviours[next], now);
    }
    let behaviour = fsa.behaviours[r.state];
    if r.target.is_some() && !matches!(behaviour, Behaviour::MoveToObject | Behaviour::PickUp) {
        intent.release = r.target.take().into();
    }
    let mut v = Vec2::ZERO;
    r.free_velocity = Vec2::ZERO;
    match behaviour {
        Behaviour::Start => {}
        // A parked robot stays put but makes way for others, so a crowd of
        // finished robots never walls anyone in.
        // (Unless avoidance ignores robots: then nobody needs the way.)
        Behaviour::Stop if mp.avoid_robots => {
            let (way, seen) = motion::make_way(r.id, r.pos, r.radius, ctx.robot_grid, ctx.parked, mp);
            v = way;
            wish.nearest_sq = seen.nearest_sq;
        }
        Behaviour::Stop => {}
        Behaviour::WanderForObject | Behaviour::WanderForHome => {
            v = motion::wander(&mut r.wander, &mut r.wander_left, &mut r.rng, mp);
        }
        Behaviour::MoveToObject => {
            if r.target.is_none() {
                // MoveTo may head for pucks beyond Detect's range.
                if let Some(range) = sc.robots.body.target_range {
                    view.targets(r, range, candidates);
                }
                let chooser = Chooser {
                    id: r.id,
                    pos: r.pos,
                    at_home: view.at_home(r),
                    now,
                };
                if let Some(joint) = ctx.joint {
                    // Bid now; the joint decision after this pass awards.
                    let from = chooser.reference();
                    bids.extend(candidates.iter().filter_map(|c| {
                        let benefit = joint.benefit(c.pos.dist(from));
                        (benefit > 0.0).then_some(Bid {
                            robot: r.id,
                            puck: c.puck,
                            benefit,
                        })
                    }));
                } else if let Some(p) = ctx.allocator.choose(&chooser, memory, candidates, &mut r.rng) {
                    r.target = Some(p);
                    r.target_disc = (view.pucks[p].pos, view.pucks[p].radius);
                    intent.claim = Some(p).into();
                }
            }
            match r.target {
                Some(t) => {
                    let (at, radius) = r.target_disc;
                    let gap = (at.dist(r.pos) - radius - r.radius).max(0.0);
                    match r.progress.update(GoalKey::Puck(t), gap, now) {
                        Seek::Goal => {
                            v = motion::move_to(r.pos, at, mp.goal_gain, 0.0)
                                .clamp_len(gap.max(0.5 * sc.physics.reach) / sc.dt)
                        }
                        Seek::Escape => v = escape(r, mp),
                        Seek::GiveUp => {
                            r.ignoring = Some((t, now + motion::IGNORE_S));
                            r.metrics.abandoned += 1;
                            events.push(Event::Abandoned { robot: r.id, puck: t });
                            intent.release = r.target.take().into();
                            intent.claim = Slot::NONE;
                            v = escape(r, mp);
                        }
                    }
                }
                None => v = motion::wander(&mut r.wander, &mut r.wander_left, &mut r.rng, mp),
            }
        }
        Behaviour::PickUp => match sc.robots.body.pickup_range {
            None => {
                if per.near_object {
                    intent.grasp = r.target.into();
                }
            }
            // MissionLab's PickUp: whatever is closest within range; a
            // target it does not take goes back to the pool.
            Some(range) => {
                let grasp = view.pickup(r, range);
                intent.grasp = grasp.into();
                if grasp.is_some() && grasp != r.target {
                    intent.release = r.target.take().into();
                }
            }
        },
        Behaviour::MoveToHome => {
            let goal = match per.goal {
                Some(HomeGoal::Home(h)) => Some((GoalKey::Home(h), per.home_area.goal_from(r.pos, r.radius))),
                Some(HomeGoal::Base) => Some((GoalKey::Base, r.base)),
                None => None,
            };
            v = match goal {
                Some((key, g)) => match r.progress.update(key, r.pos.dist(g), now) {
                    Seek::Goal => motion::move_to(r.pos, g, mp.goal_gain, max_step),
                    // A home is never given up: keep trying to get round.
                    Seek::Escape | Seek::GiveUp => escape(r, mp),
                },
                None => motion::wander(&mut r.wander, &mut r.wander_left, &mut r.rng, mp),
            };
        }
        Behaviour::PutIn => {
            if let (Some(HomeGoal::Home(h)), true, Some(_)) = (per.goal, per.near_home, r.carrying) {
                intent.deliver = Some(h).into();
            }
        }
    }
    if !matches!(
        behaviour,
        Behaviour::Start | Behaviour::Stop | Behaviour::PickUp | Behaviour::PutIn
    ) {
        // Robots near are found even when avoidance ignores them: the
        // proximity and interference measures and the contact move use it.
        let (avoid_r, seen) = motion::avoid_robots(r.id, r.pos, r.radius, ctx.robot_grid, mp);
        // Only obstacles within the sphere of influence repel.
        let obstacles =
            view.obstacle_grid
                .near(view.obstacles, r.pos, r.radius + mp.sphere_of_influence, near);
        let avoid_s = motion::avoid_static(r.pos, r.radius, ctx.arena, obstacles, mp);
        r.free_velocity = (v + avoid_s * mp.avoid_gain).clamp_len(sc.robots.body.max_speed);
        let avoid = if mp.avoid_robots {
            avoid_r + avoid_s
        } else {
            avoid_s
        };
        v += avoid * mp.avoid_gain;
        wish.near_robot = seen.near;
        wish.nearest_sq = seen.nearest_sq;
    }
    wish.velocity = v.clamp_len(sc.robots.body.max_speed);
    wish
}

/// Wander with a fresh direction on entering an escape, so a robot stuck
/// behind an obstacle leaves the local minimum.
fn escape(r: &mut Robot, mp: &MotionParams) -> Vec2 {
    if r.progress.take_fresh() {
        r.wander_left = 0;
    }
    motion::wander(&mut r.wander, &mut r.wander_left, &mut r.rng, mp)
}

/// Moves a robot into FSA state `next`, keeping the Stop bookkeeping.
fn enter(r: &mut Robot, next: usize, behaviour: Behaviour, now: f64) {
    r.close_state(now);
    r.state = next;
    r.progress.reset();
    r.metrics.stopped_at = (behaviour == Behaviour::Stop).then_some(now);
}
