//! The world: arena, obstacles, homes, pucks and robots, each a set indexed
//! by id. Building a world from a scenario places the random pucks and the
//! robots; nothing here steps time (see `sim`).

use crate::fsa::CompiledFsa;
use crate::geom::{Obstacle, Rect, Vec2};
use crate::metrics::RobotMetrics;
use crate::rng::{self, SimRng};
use crate::scenario::{KindId, Placement, PuckGroup, Scenario, Shape, TeamKind};
use rand::RngExt;
use std::fmt;

pub type RobotId = usize;
pub type PuckId = usize;
pub type HomeId = usize;

/// Where a puck is in its life. Exactly one at any time: the invariant
/// "no puck lost or duplicated" is this enum plus the robots agreeing with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PuckState {
    Free,
    Claimed(RobotId),
    Carried(RobotId),
    Delivered(HomeId),
}

impl PuckState {
    /// Lying in the arena (free or claimed), so it can be seen and grasped.
    pub fn on_ground(self) -> bool {
        matches!(self, PuckState::Free | PuckState::Claimed(_))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Puck {
    pub id: PuckId,
    pub kind: KindId,
    pub shape: Shape,
    pub size: f64,
    pub radius: f64,
    pub pos: Vec2,
    pub state: PuckState,
    /// When the puck entered the mission (0 or its event's time).
    pub appeared_at: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Home {
    pub id: HomeId,
    pub name: String,
    pub pos: Vec2,
    pub radius: f64,
    pub accepts: Option<Vec<KindId>>,
}

impl Home {
    pub fn accepts(&self, kind: KindId) -> bool {
        self.accepts.as_ref().is_none_or(|k| k.contains(&kind))
    }
}

#[derive(Clone, Debug)]
pub struct Robot {
    pub id: RobotId,
    pub pos: Vec2,
    pub heading: f64,
    pub radius: f64,
    /// The kind it specialises in; `None` = homogeneous (any kind).
    pub speciality: Option<KindId>,
    pub alive: bool,
    /// Current FSA state index and the time it was entered.
    pub state: usize,
    pub state_since: f64,
    pub target: Option<PuckId>,
    pub carrying: Option<PuckId>,
    pub wander: Vec2,
    pub wander_left: u32,
    /// Whether its goal-seeking is getting anywhere.
    pub progress: crate::motion::Progress,
    /// A puck it gave up on as unreachable, and until when it ignores it.
    pub ignoring: Option<(PuckId, f64)>,
    pub rng: SimRng,
    pub metrics: RobotMetrics,
}

/// Everything that exists in the mission at one instant.
#[derive(Clone, Debug)]
pub struct World {
    pub arena: Rect,
    /// The home base: robots start and park around it.
    pub start: Vec2,
    pub kinds: Vec<String>,
    pub homes: Vec<Home>,
    pub obstacles: Vec<Obstacle>,
    pub pucks: Vec<Puck>,
    pub robots: Vec<Robot>,
    pub fsa: CompiledFsa,
}

/// The scenario describes a world that cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    Fsa(String),
    NoRoom { what: String, detail: String },
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Fsa(m) => write!(f, "robots.fsa: {m}"),
            BuildError::NoRoom { what, detail } => write!(f, "{what}: {detail}"),
        }
    }
}

impl std::error::Error for BuildError {}

/// Tolerance for "bodies do not overlap" in metres.
pub const OVERLAP_TOLERANCE: f64 = 1e-6;

impl World {
    /// Builds the initial world: homes, obstacles, pucks (random ones drawn
    /// from the scenario seed's puck stream) and the team around the start.
    pub fn new(sc: &Scenario) -> Result<World, BuildError> {
        let fsa =
            sc.robots.fsa.compile().map_err(|e| {
                BuildError::Fsa(e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))
            })?;
        let mut w = World {
            arena: sc.arena.rect(),
            start: sc.arena.start,
            kinds: sc.kinds.iter().map(|k| k.name.clone()).collect(),
            homes: sc
                .homes
                .iter()
                .enumerate()
                .map(|(id, h)| Home {
                    id,
                    name: h.name.clone(),
                    pos: h.position,
                    radius: h.radius,
                    accepts: h.accepts.clone(),
                })
                .collect(),
            obstacles: sc.obstacles.clone(),
            pucks: Vec::new(),
            robots: Vec::new(),
            fsa,
        };
        let mut puck_rng = rng::stream(sc.seed, rng::STREAM_PUCKS);
        for (g, group) in sc.pucks.iter().enumerate() {
            w.add_pucks(group, 0.0, &mut puck_rng)
                .map_err(|detail| BuildError::NoRoom {
                    what: format!("pucks[{g}]"),
                    detail,
                })?;
        }
        let mut robot_rng = rng::stream(sc.seed, rng::STREAM_ROBOTS);
        w.add_robots(sc, sc.robots.count, sc.arena.start, 0.0, &mut robot_rng)
            .map_err(|detail| BuildError::NoRoom {
                what: "robots".into(),
                detail,
            })?;
        Ok(w)
    }

    /// Adds a group of pucks at time `now`.
    pub fn add_pucks(&mut self, g: &PuckGroup, now: f64, rng: &mut SimRng) -> Result<(), String> {
        let positions: Vec<Vec2> = match &g.placement {
            Placement::At(ps) => ps.clone(),
            Placement::Random { count, region } => {
                let mut out = Vec::with_capacity(*count);
                for k in 0..*count {
                    let p = (0..10_000)
                        .map(|_| {
                            Vec2::new(
                                rng.random_range(region.min.x..=region.max.x),
                                rng.random_range(region.min.y..=region.max.y),
                            )
                        })
                        .find(|&p| self.puck_spot_free(p, g.radius) && out.iter().all(|q: &Vec2| q.dist(p) >= 2.0 * g.radius))
                        .ok_or_else(|| {
                            format!(
                                "could not place puck {} of {count} in region [{:.2}, {:.2}]-[{:.2}, {:.2}] clear of obstacles, homes and other pucks; enlarge the region or place fewer pucks",
                                k + 1, region.min.x, region.min.y, region.max.x, region.max.y
                            )
                        })?;
                    out.push(p);
                }
                out
            }
        };
        for pos in positions {
            let id = self.pucks.len();
            self.pucks.push(Puck {
                id,
                kind: g.kind,
                shape: g.shape,
                size: g.size,
                radius: g.radius,
                pos,
                state: PuckState::Free,
                appeared_at: now,
            });
        }
        Ok(())
    }

    /// Whether a puck of `radius` can lie at `p`: inside the arena, outside
    /// obstacles and homes, apart from other pucks on the ground.
    fn puck_spot_free(&self, p: Vec2, radius: f64) -> bool {
        self.arena.shrink(radius).contains(p)
            && self.obstacles.iter().all(|o| o.surface(p).0 >= radius)
            && self.homes.iter().all(|h| h.pos.dist(p) >= h.radius + radius)
            && self
                .pucks
                .iter()
                .filter(|q| q.state.on_ground())
                .all(|q| q.pos.dist(p) >= q.radius + radius)
    }

    /// Adds `count` robots around `near` on rings of growing radius, each at
    /// a random free spot on its ring, so no two overlap.
    pub fn add_robots(
        &mut self,
        sc: &Scenario,
        count: usize,
        near: Vec2,
        now: f64,
        rng: &mut SimRng,
    ) -> Result<(), String> {
        let body = &sc.robots.body;
        for _ in 0..count {
            let id = self.robots.len();
            let pos = self
                .free_spot_near(near, body.radius, None, rng)
                .ok_or_else(|| format!("no free place for robot {id} near ({:.2}, {:.2})", near.x, near.y))?;
            let speciality = match sc.robots.kind {
                TeamKind::Homogeneous => None,
                TeamKind::Heterogeneous => Some(id % self.kinds.len().max(1)),
            };
            self.robots.push(Robot {
                id,
                pos,
                heading: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                radius: body.radius,
                speciality,
                alive: true,
                state: 0,
                state_since: now,
                target: None,
                carrying: None,
                wander: Vec2::ZERO,
                wander_left: 0,
                progress: Default::default(),
                ignoring: None,
                rng: rng::robot_stream(sc.seed, id),
                metrics: RobotMetrics::new(self.fsa.state_names.len(), now),
            });
        }
        Ok(())
    }

    /// A spot for a body of `radius` near `near` that touches nothing but
    /// (optionally) robot `except`, the one being moved: tried on rings of
    /// 0.1 m, 0.2 m, ... out, at random angles, so the nearest free spot wins.
    pub fn free_spot_near(
        &self,
        near: Vec2,
        radius: f64,
        except: Option<RobotId>,
        rng: &mut SimRng,
    ) -> Option<Vec2> {
        if self.body_fits(near, radius, except) {
            return Some(near);
        }
        let max_ring = self.arena.width().max(self.arena.height()) * 1.5;
        let mut k = 1;
        loop {
            let ring = 0.1 * k as f64;
            if ring > max_ring {
                return None;
            }
            let tries = ((ring * 12.0).ceil() as usize).max(6);
            let phase = rng.random_range(0.0..std::f64::consts::TAU);
            for t in 0..tries {
                let a = phase + t as f64 * std::f64::consts::TAU / tries as f64;
                let p = near + Vec2::from_angle(a) * ring;
                if self.body_fits(p, radius, except) {
                    return Some(p);
                }
            }
            k += 1;
        }
    }

    /// Whether a robot body of `radius` at `p` overlaps no wall, obstacle or
    /// other robot (`except` is the robot itself). Brute force: for placement
    /// and checks only, never in the step loop.
    pub fn body_fits(&self, p: Vec2, radius: f64, except: Option<RobotId>) -> bool {
        self.arena.shrink(radius - OVERLAP_TOLERANCE).contains(p)
            && self
                .obstacles
                .iter()
                .all(|o| o.surface(p).0 >= radius - OVERLAP_TOLERANCE)
            && self
                .robots
                .iter()
                .filter(|r| Some(r.id) != except)
                .all(|r| r.pos.dist(p) >= r.radius + radius - OVERLAP_TOLERANCE)
    }

    /// The home a robot carrying a puck of `kind` should go to: the nearest
    /// accepting home within `range`.
    pub fn home_for(&self, kind: KindId, from: Vec2, range: f64) -> Option<HomeId> {
        self.homes
            .iter()
            .filter(|h| h.accepts(kind) && h.pos.dist(from) - h.radius <= range)
            .min_by(|a, b| a.pos.dist_sq(from).total_cmp(&b.pos.dist_sq(from)))
            .map(|h| h.id)
    }

    /// Counts of pucks by state: (free, claimed, carried, delivered).
    pub fn puck_counts(&self) -> (usize, usize, usize, usize) {
        let mut c = (0, 0, 0, 0);
        for p in &self.pucks {
            match p.state {
                PuckState::Free => c.0 += 1,
                PuckState::Claimed(_) => c.1 += 1,
                PuckState::Carried(_) => c.2 += 1,
                PuckState::Delivered(_) => c.3 += 1,
            }
        }
        c
    }

    /// Every way robots and pucks can disagree, as messages; empty when consistent.
    /// Used by tests after every step.
    pub fn consistency_errors(&self) -> Vec<String> {
        let mut errs = Vec::new();
        for p in &self.pucks {
            match p.state {
                PuckState::Carried(r) if self.robots.get(r).and_then(|r| r.carrying) != Some(p.id) => {
                    errs.push(format!(
                        "puck {} is carried by robot {r}, which does not hold it",
                        p.id
                    ));
                }
                PuckState::Claimed(r) if self.robots.get(r).and_then(|r| r.target) != Some(p.id) => {
                    errs.push(format!(
                        "puck {} is claimed by robot {r}, which does not target it",
                        p.id
                    ));
                }
                PuckState::Delivered(h) if h >= self.homes.len() => {
                    errs.push(format!("puck {} delivered to missing home {h}", p.id))
                }
                _ => {}
            }
        }
        for r in &self.robots {
            if let Some(c) = r.carrying {
                if self.pucks.get(c).map(|p| p.state) != Some(PuckState::Carried(r.id)) {
                    errs.push(format!(
                        "robot {} holds puck {c}, which is not carried by it",
                        r.id
                    ));
                }
            }
        }
        errs
    }
}
