//! What one robot perceives this step: the pucks it may take, whether its
//! target is still valid, the home it should head for, and the truth of
//! every trigger. Reads an immutable view of the world.

use super::fsa::{fact, CompiledFsa, Facts, Lazy};
use crate::allocation::Candidate;
use crate::geom::{wrap_angle, Obstacle, Region, Vec2};
use crate::grid::{Grid, ObstacleGrid};
use crate::id::{HomeId, IdVec, KindId, PuckId, RobotId};
use crate::scenario::{Claims, NearTest, Physics, RobotBody, Switch};
use crate::world::{Home, Puck, PuckState, Robot};

/// The parts of the world a robot may look at while deciding.
pub struct View<'a> {
    pub now: f64,
    pub kinds: &'a IdVec<KindId, String>,
    pub homes: &'a IdVec<HomeId, Home>,
    /// Homes by position (they never move).
    pub home_grid: &'a Grid<HomeId>,
    /// The largest distance from a home's centre to its edge.
    pub max_home_radius: f64,
    /// Some home is a rectangle (the nearest home is then found by edge
    /// distance, not centre distance).
    pub rect_homes: bool,
    pub obstacles: &'a [Obstacle],
    /// `obstacles` by area (occlusion tests visit the few near a sight line).
    pub obstacle_grid: &'a ObstacleGrid,
    pub pucks: &'a IdVec<PuckId, Puck>,
    /// Pucks on the ground, by position.
    pub puck_grid: &'a Grid<PuckId>,
    /// The largest puck radius (how far beyond a range a puck's edge may reach).
    pub max_puck_radius: f64,
    /// Every robot's position at the start of the step, by id.
    pub positions: &'a IdVec<RobotId, Vec2>,
    pub body: &'a RobotBody,
    pub physics: &'a Physics,
    pub claims: Claims,
    pub switch: Switch,
    /// Free (unclaimed, on the ground) pucks per kind (by kind index),
    /// mission-wide.
    pub free_by_kind: &'a [usize],
    /// (kind, claimant) of every claimed puck.
    pub claimed: &'a [(KindId, RobotId)],
}

/// Where a robot heads for when it goes home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HomeGoal {
    Home(HomeId),
    /// Carrying nothing: back to the home base (the start point).
    Base,
}

/// A robot's perception for one step.
pub struct Perception {
    pub target_valid: bool,
    /// The target was taken by another robot since last step.
    pub target_lost: bool,
    pub near_object: bool,
    pub goal: Option<HomeGoal>,
    /// The goal's area: the home's region, or the base's disc.
    pub home_area: Region,
    pub near_home: bool,
    pub no_task_left: bool,
}

impl View<'_> {
    /// Whether robot `r` may take pucks of `kind` now (specialisation + switch rule).
    pub fn may_take(&self, r: &Robot, kind: KindId) -> bool {
        match r.speciality {
            None => true,
            Some(s) => kind == s || (self.switch == Switch::WhenExhausted && !self.open_task(r, s)),
        }
    }

    /// Whether, as far as robot `r` can know, a puck of `kind` is still
    /// untaken: a free one, or (with range-limited claims) one claimed by a
    /// robot too far away for `r` to have heard the claim.
    pub fn open_task(&self, r: &Robot, kind: KindId) -> bool {
        self.free_by_kind[kind.index()] > 0
            || match self.claims {
                Claims::Range(range) => self
                    .claimed
                    .iter()
                    .any(|&(k, x)| k == kind && x != r.id && self.positions[x].dist(r.pos) > range),
                Claims::Global | Claims::None => false,
            }
    }

    /// Whether a claim on puck `p` hides it from robot `r`.
    fn hidden_by_claim(&self, r: &Robot, p: &Puck) -> bool {
        match p.state {
            PuckState::Claimed(x) if x != r.id => match self.claims {
                Claims::Global => true,
                Claims::Range(range) => self.positions[x].dist(r.pos) <= range,
                Claims::None => false,
            },
            _ => false,
        }
    }

    /// The pucks robot `r` senses and may take, in puck-id order.
    pub fn candidates(&self, r: &Robot, out: &mut Vec<Candidate>) {
        self.candidates_within(r, self.body.sensor_range, out);
    }

    /// The pucks MoveToObject may head for when `robots.target_range` is
    /// set: as [`View::candidates`], within the target range.
    pub fn targets(&self, r: &Robot, range: f64, out: &mut Vec<Candidate>) {
        self.candidates_within(r, range, out);
    }

    /// Whether robot `r` may take puck `p` now, wherever it lies.
    fn takeable(&self, r: &Robot, i: PuckId, p: &Puck) -> bool {
        p.state.on_ground()
            && !r.ignoring.is_some_and(|(q, until)| q == i && self.now < until)
            && p.size <= self.body.capacity
            && self.may_take(r, p.kind)
            && !self.hidden_by_claim(r, p)
    }

    /// What MissionLab's PickUp takes: the nearest puck robot `r` may take
    /// whose edge is within `range` of its centre (ties to the lower id).
    pub fn pickup(&self, r: &Robot, range: f64) -> Option<PuckId> {
        let mut best: Option<(f64, PuckId)> = None;
        self.puck_grid
            .for_each_within(r.pos, range + self.max_puck_radius, |i, pos| {
                let p = &self.pucks[i];
                let d = (pos.dist(r.pos) - p.radius).max(0.0);
                if d <= range
                    && self.takeable(r, i, p)
                    && best.is_none_or(|(bd, bi)| d < bd || (d == bd && i < bi))
                {
                    best = Some((d, i));
                }
            });
        best.map(|(_, i)| i)
    }

    /// The pucks within `range` robot `r` sees and may take, in puck-id order.
    fn candidates_within(&self, r: &Robot, range: f64, out: &mut Vec<Candidate>) {
        out.clear();
        let fov = self.body.field_of_view;
        self.puck_grid.for_each_within(r.pos, range, |i, pos| {
            let p = &self.pucks[i];
            if !self.takeable(r, i, p) || !self.in_sight(r, pos, fov) {
                return;
            }
            out.push(Candidate {
                puck: i,
                pos,
                kind: p.kind,
            });
        });
        out.sort_unstable_by_key(|c| c.puck);
    }

    /// Every puck on the ground robot `r` sees (range, field of view,
    /// occlusion), whatever its kind, size or claim, in puck-id order: what
    /// the fair observation model counts (`allocation.observe`).
    pub fn in_view(&self, r: &Robot, out: &mut Vec<Candidate>) {
        out.clear();
        let fov = self.body.field_of_view;
        self.puck_grid
            .for_each_within(r.pos, self.body.sensor_range, |i, pos| {
                let p = &self.pucks[i];
                if p.state.on_ground() && self.in_sight(r, pos, fov) {
                    out.push(Candidate {
                        puck: i,
                        pos,
                        kind: p.kind,
                    });
                }
            });
        out.sort_unstable_by_key(|c| c.puck);
    }

    /// Whether `pos`, within sensor range, is inside robot `r`'s field of
    /// view `fov` and not hidden by an obstacle.
    #[inline]
    fn in_sight(&self, r: &Robot, pos: Vec2, fov: f64) -> bool {
        let outside_fov = fov < std::f64::consts::TAU - 1e-9
            && wrap_angle((pos - r.pos).angle() - r.heading()).abs() > fov / 2.0;
        if outside_fov {
            return false;
        }
        !(self.physics.occlusion && self.obstacle_grid.blocks_segment(self.obstacles, r.pos, pos))
    }

    #[inline]
    pub fn perceive(&self, r: &Robot) -> Perception {
        let (target_valid, target_lost) = match r.target {
            None => (false, false),
            // With global claims a target is always the robot's own claim
            // (apply drops a claim that failed), and nobody else may take
            // it: no need to read the puck (a cache miss per robot at 10^5).
            Some(t) if self.claims == Claims::Global => {
                debug_assert_eq!(self.pucks[t].state, PuckState::Claimed(r.id));
                (true, false)
            }
            Some(t) => {
                let p = &self.pucks[t];
                match p.state.on_ground() {
                    false => (false, true),
                    true => (!self.hidden_by_claim(r, p), false),
                }
            }
        };
        let near_object = target_valid && self.near_puck(r, r.target_disc.0, r.target_disc.1);
        // Once a carrying robot has found a home for its puck it keeps it.
        let base = Region::Disc {
            centre: r.base,
            radius: self.physics.base_radius,
        };
        let (goal, home_area) = match (r.carrying, r.home_goal) {
            (Some(_), Some(h)) => (Some(HomeGoal::Home(h)), r.home_area),
            (Some(c), None) => {
                match self.nearest_home(self.pucks[c].kind, r.pos, self.body.home_detection_range) {
                    Some(h) => (Some(HomeGoal::Home(h)), self.homes[h].region),
                    None => (None, base),
                }
            }
            (None, _) => (Some(HomeGoal::Base), base),
        };
        let near_home = match goal {
            Some(HomeGoal::Home(_)) => self.near_home(r, &home_area),
            Some(HomeGoal::Base) => r.pos.dist(r.base) <= self.physics.base_radius,
            None => false,
        };
        let no_task_left = r.carrying.is_none()
            && !target_valid
            && !(0..self.free_by_kind.len())
                .map(KindId::new)
                .any(|k| self.may_take(r, k) && self.open_task(r, k));
        Perception {
            target_valid,
            target_lost,
            near_object,
            goal,
            home_area,
            near_home,
            no_task_left,
        }
    }

    /// The home robot `r` stands at (within a robot radius of its edge),
    /// for MaxPriority rule II: a disc home's centre, or the point of a
    /// rectangular home nearest the robot (a strip has no useful middle).
    pub fn at_home(&self, r: &Robot) -> Option<Vec2> {
        let mut at: Option<(f64, HomeId)> = None;
        self.home_grid
            .for_each_within(r.pos, self.max_home_radius + r.radius, |h, q| {
                let d = q.dist(r.pos);
                let at_it = match self.homes[h].region {
                    Region::Disc { radius, .. } => d <= radius + r.radius,
                    Region::Rect { rect } => rect.closest_point(r.pos).dist(r.pos) <= r.radius,
                };
                if at_it && at.is_none_or(|(bd, bh)| d < bd || (d == bd && h < bh)) {
                    at = Some((d, h));
                }
            });
        at.map(|(_, h)| match self.homes[h].region {
            Region::Disc { centre, .. } => centre,
            Region::Rect { rect } => rect.closest_point(r.pos),
        })
    }

    /// The nearest home accepting `kind` whose edge is within `range`:
    /// nearest by centre when every home is a disc (as the dissertation's),
    /// else by edge distance (ties to the lower id).
    fn nearest_home(&self, kind: KindId, from: Vec2, range: f64) -> Option<HomeId> {
        let search = if range.is_finite() {
            range + self.max_home_radius
        } else {
            f64::INFINITY
        };
        let accepts = |h: HomeId| self.homes[h].accepts(kind);
        let (h0, d0) = self.home_grid.nearest(from, search, accepts)?;
        if !self.rect_homes {
            return match self.homes[h0].region {
                Region::Disc { radius, .. } if d0 - radius <= range => Some(h0),
                _ => None,
            };
        }
        // The home nearest by edge has its centre within d0 + the largest
        // extent (its edge is no further than the first one's centre).
        let mut best: Option<(f64, HomeId)> = None;
        self.home_grid
            .for_each_within(from, d0 + self.max_home_radius, |h, _| {
                if accepts(h) {
                    let e = self.homes[h].region.distance(from);
                    if best.is_none_or(|(be, bh)| e < be || (e == be && h < bh)) {
                        best = Some((e, h));
                    }
                }
            });
        best.filter(|&(e, _)| e <= range).map(|(_, h)| h)
    }

    /// Whether robot `r` is near enough to grasp a puck of `radius` at `at`.
    pub fn near_puck(&self, r: &Robot, at: Vec2, radius: f64) -> bool {
        let d = r.pos.dist(at) - radius;
        match self.physics.near_test {
            NearTest::Gripper => d - r.radius <= self.physics.reach,
            NearTest::Edge => d <= self.physics.reach,
        }
    }

    /// Whether robot `r` is at the home `area`: its centre inside it
    /// (gripper test), or within `reach` of it (edge test).
    pub fn near_home(&self, r: &Robot, area: &Region) -> bool {
        match (*area, self.physics.near_test) {
            (Region::Disc { centre, radius }, NearTest::Gripper) => r.pos.dist(centre) <= radius,
            (Region::Disc { centre, radius }, NearTest::Edge) => {
                r.pos.dist(centre) <= radius + self.physics.reach
            }
            (Region::Rect { rect }, NearTest::Gripper) => rect.contains(r.pos),
            (Region::Rect { .. }, NearTest::Edge) => area.distance(r.pos) <= self.physics.reach,
        }
    }

    /// The bits of robot `r`'s perception the FSA's conditions test (see
    /// [`fact`]), gathered once per step.
    #[inline]
    pub fn facts(&self, r: &Robot, per: &Perception) -> Facts {
        let bit = |on: bool, b: Facts| if on { b } else { 0 };
        fact::ALWAYS
            | bit(per.near_object, fact::NEAR_OBJECT)
            | bit(r.carrying.is_some(), fact::HOLDING_OBJECT)
            | bit(per.goal.is_some(), fact::DETECT_HOME)
            | bit(per.near_home, fact::NEAR_HOME)
            | bit(per.no_task_left, fact::NO_TASK_LEFT)
    }

    /// The truth of a lazy trigger for robot `r`: `DetectObject` is its
    /// target (when still valid) or, carrying nothing, one of the
    /// `candidates` in view, of the kind if one is given.
    #[inline]
    pub fn lazy(&self, r: &Robot, per: &Perception, t: Lazy, candidates: &[Candidate]) -> bool {
        match t {
            Lazy::DetectObject(kind) => {
                let of_kind = |k: KindId| kind.is_none_or(|want| k == want);
                (per.target_valid && r.target.is_some_and(|p| of_kind(self.pucks[p].kind)))
                    || (r.carrying.is_none() && candidates.iter().any(|c| of_kind(c.kind)))
            }
            Lazy::Timer(s) => self.now - r.state_since >= s - 1e-9,
        }
    }

    /// The state robot `r` moves to this step: the target of the first
    /// transition out of its state whose condition holds, if any.
    #[inline]
    pub fn next_state(
        &self,
        fsa: &CompiledFsa,
        r: &Robot,
        per: &Perception,
        candidates: &[Candidate],
    ) -> Option<usize> {
        let facts = self.facts(r, per);
        fsa.out[r.state]
            .iter()
            .find(|(cond, _)| cond.holds(facts, |t| self.lazy(r, per, t, candidates)))
            .map(|&(_, next)| next)
    }
}
