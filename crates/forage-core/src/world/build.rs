//! Building a world: homes, obstacles and pucks copied to every tile,
//! random pucks drawn, robots placed around their start points without
//! overlap (grid-backed, with an exhaustive reference), and the free
//! spots respawns and events ask for.

use super::home::{describe, Home, HomeIndex};
use super::puck::{Puck, PuckState};
use super::robot::{Robot, RobotMetrics};
use super::World;
use crate::geom::{Obstacle, Rect, Region, Vec2};
use crate::grid::Buckets;
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::rng::{self, SimRng};
use crate::scenario::{Placement, PuckGroup, Scenario, TeamKind};
use rand::RngExt;
use std::fmt;

/// The scenario describes a world that cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    Fsa(String),
    NoRoom {
        what: String,
        detail: String,
    },
    /// `allocation.strategy` names a strategy the program must supply
    /// (`python`), and none was given.
    NoAllocator(String),
    /// The machine would not give the memory the world needs (a world
    /// beyond the default size limits, built with `--allow-large`).
    OutOfMemory {
        /// The scenario field whose size asked for it: `pucks`,
        /// `robots.count`, `tiles`, ...
        field: String,
        /// How many items were being reserved.
        count: usize,
        /// Their size in bytes.
        bytes: usize,
    },
}

impl BuildError {
    /// The scenario field responsible and what is wrong with it (the
    /// diagnostic forage-scenario shows at that field's line).
    pub fn field_and_detail(&self) -> (String, String) {
        match self {
            BuildError::Fsa(m) => ("robots.fsa".into(), m.clone()),
            BuildError::NoAllocator(m) => ("allocation.strategy".into(), m.clone()),
            BuildError::NoRoom { what, detail } => (what.clone(), detail.clone()),
            BuildError::OutOfMemory { field, count, bytes } => (
                field.clone(),
                format!(
                    "not enough memory to build the world: {count} items need {:.2} GB more and this machine would not give it; make the world smaller, or run on a machine with more memory",
                    *bytes as f64 / 1e9
                ),
            ),
        }
    }
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (field, detail) = self.field_and_detail();
        write!(
            f,
            "{}: {}",
            crate::text::escape(&field),
            crate::text::escape(&detail)
        )
    }
}

impl std::error::Error for BuildError {}

/// Reserves room for `n` more items of `v`, or names the scenario `field`
/// whose size asked for more memory than the machine gives.
fn reserve<T>(v: &mut Vec<T>, n: usize, field: &str) -> Result<(), BuildError> {
    v.try_reserve_exact(n).map_err(|_| out_of_memory::<T>(n, field))
}

/// [`reserve`] for an [`IdVec`].
fn reserve_ids<I: crate::id::Id, T>(v: &mut IdVec<I, T>, n: usize, field: &str) -> Result<(), BuildError> {
    v.try_reserve_exact(n).map_err(|_| out_of_memory::<T>(n, field))
}

fn out_of_memory<T>(count: usize, field: &str) -> BuildError {
    BuildError::OutOfMemory {
        field: field.into(),
        count,
        bytes: count.saturating_mul(std::mem::size_of::<T>()),
    }
}

/// The rings around one start point known to hold no free spot, while
/// robots are placed around it ([`World::add_robots`]).
#[derive(Default)]
struct FullRings {
    from: Option<Vec2>,
    /// `rings[k]`: ring k was found full (a ring found not full is tried
    /// again: a later robot may have filled it).
    rings: Vec<bool>,
}

impl FullRings {
    fn known(&self, k: usize) -> bool {
        self.rings.get(k).copied().unwrap_or(false)
    }
    fn set(&mut self, k: usize, full: bool) {
        if full {
            if self.rings.len() <= k {
                self.rings.resize(k + 1, false);
            }
            self.rings[k] = true;
        }
    }
}

/// The positions of a group placed at given positions (fixed or already
/// drawn), if it is.
fn fixed(g: &PuckGroup) -> Option<&[Vec2]> {
    match &g.placement {
        Placement::At(ps) | Placement::Drawn { at: ps, .. } => Some(ps),
        Placement::Random { .. } => None,
    }
}

/// Tolerance for "bodies do not overlap" in metres.
pub const OVERLAP_TOLERANCE: f64 = 1e-6;

impl World {
    /// Builds the initial world: homes, obstacles and pucks copied to every
    /// tile (random pucks drawn from the scenario seed's puck stream), then
    /// the team dealt round-robin to the tiles' start points.
    pub fn new(sc: &Scenario) -> Result<World, BuildError> {
        let kinds: IdVec<KindId, String> = sc.kinds.iter().map(|k| k.name.clone()).collect();
        let fsa =
            sc.robots.fsa.compile(kinds.as_slice()).map_err(|e| {
                BuildError::Fsa(e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))
            })?;
        let tile = Vec2::new(sc.arena.width, sc.arena.height);
        let (wide, high) = (tile.x * sc.tiles.x as f64, tile.y * sc.tiles.y as f64);
        if !(wide.is_finite() && high.is_finite()) {
            // forage-scenario refuses such a world; a Scenario built in code may not.
            return Err(BuildError::NoRoom {
                what: "arena".into(),
                detail: format!(
                    "the world ({} x {} tiles of {:?} x {:?} m) is too large to represent",
                    sc.tiles.x, sc.tiles.y, tile.x, tile.y
                ),
            });
        }
        // Everything that grows with the world's size is reserved up front,
        // fallibly: past the default limits (`--allow-large`) a world may
        // ask for more memory than the machine has, and that must be an
        // error, not an abort.
        let tiles = sc.tiles.x.saturating_mul(sc.tiles.y);
        let mut offsets: Vec<Vec2> = Vec::new();
        reserve(&mut offsets, tiles, "tiles")?;
        offsets.extend(
            (0..sc.tiles.y).flat_map(|ty| {
                (0..sc.tiles.x).map(move |tx| Vec2::new(tx as f64 * tile.x, ty as f64 * tile.y))
            }),
        );
        let tiled = offsets.len() > 1;
        let mut homes = IdVec::new();
        reserve_ids(&mut homes, sc.homes.len().saturating_mul(tiles), "homes")?;
        for (t, &o) in offsets.iter().enumerate() {
            for h in &sc.homes {
                homes.push(Home {
                    id: homes.next_id(),
                    name: if tiled {
                        format!("{}@{t}", h.name)
                    } else {
                        h.name.clone()
                    },
                    pos: h.position() + o,
                    region: h.region.translated(o),
                    accepts: h.accepts.clone(),
                });
            }
        }
        let mut obstacles = IdVec::new();
        reserve_ids(
            &mut obstacles,
            sc.obstacles.len().saturating_mul(tiles),
            "obstacles",
        )?;
        for &o in &offsets {
            for ob in &sc.obstacles {
                obstacles.push(ob.translated(o));
            }
        }
        let n_pucks = sc
            .pucks
            .iter()
            .map(|g| g.count())
            .sum::<usize>()
            .saturating_mul(tiles);
        let mut pucks = IdVec::new();
        reserve_ids(&mut pucks, n_pucks, "pucks")?;
        // A spawn region per random or drawn group, a spawn point per fixed puck.
        let n_spawns = sc
            .pucks
            .iter()
            .map(|g| match g.placement {
                Placement::At(_) => g.count(),
                _ => 1,
            })
            .sum::<usize>()
            .saturating_mul(tiles);
        let mut spawns = Vec::new();
        reserve(&mut spawns, n_spawns, "pucks")?;
        let mut robots = IdVec::new();
        reserve_ids(&mut robots, sc.robots.count, "robots.count")?;
        let mut w = World {
            arena: Rect {
                min: Vec2::ZERO,
                max: Vec2::new(wide, high),
            },
            start: sc.arena.start,
            bases: offsets.iter().map(|&o| sc.arena.start + o).collect(),
            kinds,
            homes,
            obstacles,
            pucks,
            spawns,
            robots,
            fsa,
        };
        let mut puck_rng = rng::stream(sc.seed, rng::STREAM_PUCKS);
        let mut groups: Vec<(usize, PuckGroup)> = Vec::new();
        reserve(&mut groups, sc.pucks.len().saturating_mul(tiles), "puck groups")?;
        groups.extend(offsets.iter().flat_map(|&o| {
            sc.pucks
                .iter()
                .enumerate()
                .map(move |(g, group)| (g, group.translated(o)))
        }));
        let all: Vec<&PuckGroup> = groups.iter().map(|(_, g)| g).collect();
        w.add_puck_groups(&all, 0.0, &mut puck_rng)
            .map_err(|(k, detail)| BuildError::NoRoom {
                what: format!("pucks[{}]", groups[k].0),
                detail,
            })?;
        let mut robot_rng = rng::stream(sc.seed, rng::STREAM_ROBOTS);
        w.add_robots(sc, sc.robots.count, None, 0.0, &mut robot_rng)
            .map_err(|detail| BuildError::NoRoom {
                what: "robots".into(),
                detail,
            })?;
        Ok(w)
    }

    /// Adds a group of pucks at time `now`. In a continuous mission they
    /// respawn in the region they were placed from: a random group's, a
    /// drawn group's `from` (an event's random pucks are drawn up front and
    /// arrive at fixed positions, but come back anywhere in the event's
    /// region), or a fixed puck's own place.
    pub fn add_pucks(&mut self, g: &PuckGroup, now: f64, rng: &mut SimRng) -> Result<(), String> {
        self.add_puck_groups(&[g], now, rng).map_err(|(_, e)| e)
    }

    /// Adds groups of pucks at time `now`; on failure, which group and why.
    /// Random pucks keep clear of obstacles, homes and every puck on the ground.
    fn add_puck_groups(
        &mut self,
        groups: &[&PuckGroup],
        now: f64,
        rng: &mut SimRng,
    ) -> Result<(), (usize, String)> {
        // Pucks at given positions are not checked against the others, so
        // groups of them only (a live `add_puck`, a saved session's events,
        // a scheduled event's drawn pucks) skip indexing every puck on the
        // ground: adding one puck costs the same however many there are.
        if groups.iter().all(|g| fixed(g).is_some()) {
            for g in groups {
                if let Some(ps) = fixed(g) {
                    self.push_pucks(g, ps, now);
                }
            }
            return Ok(());
        }
        let max_r = groups.iter().map(|g| g.radius).fold(0.0, f64::max);
        let reach = self.pucks.iter().map(|p| p.radius).fold(max_r, f64::max);
        let expected = self.pucks.len() + groups.iter().map(|g| g.count()).sum::<usize>();
        let mut taken = Buckets::new(
            self.arena.width(),
            self.arena.height(),
            4.0 * reach.max(0.1),
            expected,
        );
        for p in self.pucks.iter().filter(|p| p.state.on_ground()) {
            taken.insert(p.id, p.pos, p.radius);
        }
        let homes = HomeIndex::new(self);
        for (k, g) in groups.iter().enumerate() {
            let clear = |p: Vec2, taken: &Buckets<PuckId>| {
                self.arena.shrink(g.radius).contains(p)
                    && !homes.covers(self, p, g.radius)
                    && self.obstacles.iter().all(|o| o.surface(p).0 >= g.radius)
                    && !taken.overlaps(p, g.radius, reach, None, 0.0)
            };
            let positions: Vec<Vec2> = match &g.placement {
                Placement::At(ps) | Placement::Drawn { at: ps, .. } => ps.clone(),
                Placement::Random { count, region } => {
                    let mut out = Vec::with_capacity(*count);
                    for n in 0..*count {
                        let p = (0..10_000)
                            .map(|_| region.sample(rng))
                            .find(|&p| clear(p, &taken))
                            .ok_or_else(|| {
                                (k, format!(
                                    "could not place puck {} of {count} in {} clear of obstacles, homes and other pucks; enlarge the region or place fewer pucks",
                                    n + 1, describe(region)
                                ))
                            })?;
                        taken.insert(PuckId::new(self.pucks.len() + out.len()), p, g.radius);
                        out.push(p);
                    }
                    out
                }
            };
            if fixed(g).is_some() {
                for (i, &pos) in positions.iter().enumerate() {
                    taken.insert(PuckId::new(self.pucks.len() + i), pos, g.radius);
                }
            }
            self.push_pucks(g, &positions, now);
        }
        Ok(())
    }

    /// Adds group `g`'s pucks at `positions`, appearing at `now`, each with
    /// where it respawns: the region the group was placed from, else its
    /// own place.
    fn push_pucks(&mut self, g: &PuckGroup, positions: &[Vec2], now: f64) {
        let spawn = match &g.placement {
            Placement::Random { region, .. } => Some(*region),
            Placement::Drawn { from, .. } => Some(*from),
            Placement::At(_) => None,
        };
        if let Some(r) = spawn {
            self.spawns.push(r);
        }
        for &pos in positions {
            if spawn.is_none() {
                self.spawns.push(Region::Disc {
                    centre: pos,
                    radius: 0.0,
                });
            }
            self.pucks.push(Puck {
                id: self.pucks.next_id(),
                kind: g.kind,
                shape: g.shape,
                size: g.size,
                radius: g.radius,
                pos,
                state: PuckState::Free,
                appeared_at: now,
                spawn: (self.spawns.len() - 1) as u32,
            });
        }
    }

    /// Adds `count` robots, each at the nearest free spot to its start: `near`
    /// if given (an event), else its tile's start point, dealt round-robin by
    /// id. A robot parks at the base nearest where it started.
    pub fn add_robots(
        &mut self,
        sc: &Scenario,
        count: usize,
        near: Option<Vec2>,
        now: f64,
        rng: &mut SimRng,
    ) -> Result<(), String> {
        self.add_robots_pruned(sc, count, near, now, rng, true)
    }

    /// [`World::add_robots`] trying every candidate spot, without skipping
    /// the rings found full: the reference tests hold `add_robots` to.
    #[doc(hidden)]
    pub fn add_robots_exhaustive(
        &mut self,
        sc: &Scenario,
        count: usize,
        near: Option<Vec2>,
        now: f64,
        rng: &mut SimRng,
    ) -> Result<(), String> {
        self.add_robots_pruned(sc, count, near, now, rng, false)
    }

    /// [`World::add_robots`]; `prune` skips the rings around a start point
    /// already found full (the same spots, far fewer tries: placement is
    /// then about linear in the team, not quadratic).
    fn add_robots_pruned(
        &mut self,
        sc: &Scenario,
        count: usize,
        near: Option<Vec2>,
        now: f64,
        rng: &mut SimRng,
        prune: bool,
    ) -> Result<(), String> {
        let body = &sc.robots.body;
        let mut taken = Buckets::new(
            self.arena.width(),
            self.arena.height(),
            4.0 * body.radius,
            self.robots.len() + count,
        );
        for r in &self.robots {
            taken.insert(r.id, r.pos, r.radius);
        }
        let reach = self.robots.iter().map(|r| r.radius).fold(body.radius, f64::max);
        // Rings around the current start point found to hold no free spot:
        // robots sharing a start are consecutive, and a full ring stays full.
        let mut full = FullRings::default();
        for k in 0..count {
            let id = self.robots.next_id();
            let (from, base) = match near {
                Some(p) => {
                    let base = self
                        .bases
                        .iter()
                        .copied()
                        .min_by(|a, b| a.dist_sq(p).total_cmp(&b.dist_sq(p)))
                        .unwrap_or(self.start);
                    (p, base)
                }
                // Dealt in blocks of consecutive ids, so robots that share a
                // tile sit together in memory.
                None => {
                    let base = self.bases[k * self.bases.len() / count];
                    (base, base)
                }
            };
            if full.from != Some(from) {
                full = FullRings {
                    from: Some(from),
                    rings: Vec::new(),
                };
            }
            let free = |p: Vec2| !taken.overlaps(p, body.radius, reach, None, OVERLAP_TOLERANCE);
            let pos = self
                .spot_near_pruned(from, body.radius, rng, free, |k, ring| {
                    prune
                        && (full.known(k) || {
                            let covered = self.ring_covered(from, ring, body.radius, &taken, reach);
                            full.set(k, covered);
                            covered
                        })
                })
                .ok_or_else(|| format!("no free place for robot {id} near ({:.2}, {:.2})", from.x, from.y))?;
            taken.insert(id, pos, body.radius);
            let speciality = match sc.robots.kind {
                TeamKind::Homogeneous => None,
                TeamKind::Heterogeneous => Some(KindId::new(id.index() % self.kinds.len().max(1))),
            };
            self.robots.push(Robot {
                id,
                pos,
                base,
                facing: Vec2::from_angle(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)),
                radius: body.radius,
                speciality,
                alive: true,
                state: 0,
                state_since: now,
                target: None,
                target_disc: (Vec2::ZERO, 0.0),
                carrying: None,
                home_goal: None,
                home_area: Region::Disc {
                    centre: Vec2::ZERO,
                    radius: 0.0,
                },
                wander: Vec2::ZERO,
                wander_left: 0,
                progress: Default::default(),
                ignoring: None,
                rng: rng::robot_stream(sc.seed, id.index()),
                metrics: RobotMetrics::new(self.fsa.state_names.len(), now),
                free_velocity: Vec2::ZERO,
            });
        }
        Ok(())
    }

    /// A spot for a body of `radius` near `near` that touches nothing but
    /// (optionally) robot `except`, the one being moved.
    pub fn free_spot_near(
        &self,
        near: Vec2,
        radius: f64,
        except: Option<RobotId>,
        rng: &mut SimRng,
    ) -> Option<Vec2> {
        self.spot_near(near, radius, rng, |p| {
            self.robots
                .iter()
                .filter(|r| Some(r.id) != except)
                .all(|r| r.pos.dist(p) >= r.radius + radius - OVERLAP_TOLERANCE)
        })
    }

    /// Whether a disc of `radius` at `p` is inside the arena and clear of
    /// every obstacle.
    pub fn clear_of_walls(&self, p: Vec2, radius: f64) -> bool {
        self.arena.shrink(radius - OVERLAP_TOLERANCE).contains(p)
            && self
                .obstacles
                .iter()
                .all(|o| o.surface(p).0 >= radius - OVERLAP_TOLERANCE)
    }

    /// The nearest spot to `near` where a puck of `radius` can lie clear of
    /// walls and obstacles (pucks may touch other pucks and robots).
    pub fn puck_spot_near(&self, near: Vec2, radius: f64, rng: &mut SimRng) -> Option<Vec2> {
        self.spot_near(near, radius, rng, |_| true)
    }

    /// [`World::spot_near`] for the rest of the crate (respawns).
    pub(crate) fn spot_where(
        &self,
        near: Vec2,
        radius: f64,
        rng: &mut SimRng,
        free: impl Fn(Vec2) -> bool,
    ) -> Option<Vec2> {
        self.spot_near(near, radius, rng, free)
    }

    /// The nearest spot to `near` where a body of `radius` is inside the
    /// arena, outside obstacles and accepted by `free`: tried on rings of
    /// 0.1 m, 0.2 m, ... out, at random angles.
    fn spot_near(
        &self,
        near: Vec2,
        radius: f64,
        rng: &mut SimRng,
        free: impl Fn(Vec2) -> bool,
    ) -> Option<Vec2> {
        self.spot_near_pruned(near, radius, rng, free, |_, _| false)
    }

    /// [`World::spot_near`], told by `full(k, ring)` that ring `k` (of
    /// radius `ring`) has no free spot at any angle: its candidates are not
    /// tried. Its random phase is still drawn, so the stream, and every spot
    /// chosen, are exactly those of trying them all.
    fn spot_near_pruned(
        &self,
        near: Vec2,
        radius: f64,
        rng: &mut SimRng,
        free: impl Fn(Vec2) -> bool,
        mut full: impl FnMut(usize, f64) -> bool,
    ) -> Option<Vec2> {
        let fits = |p: Vec2| self.clear_of_walls(p, radius) && free(p);
        if fits(near) {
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
            if full(k, ring) {
                k += 1;
                continue;
            }
            for t in 0..tries {
                let p =
                    near + Vec2::from_angle(phase + t as f64 * std::f64::consts::TAU / tries as f64) * ring;
                if fits(p) {
                    return Some(p);
                }
            }
            k += 1;
        }
    }

    /// Whether no disc of `radius` centred on the circle of radius `ring`
    /// around `c` fits: every point of the circle lies outside the arena
    /// (less the radius), inside a circular obstacle's reach, or overlaps a
    /// disc in `taken` (whose radii are at most `reach`). Each of those
    /// covers an arc; the circle is full when the arcs, each shrunk by a
    /// margin far above rounding error, leave no gap. Only ever says `true`
    /// when every candidate [`World::spot_near`] could try on that circle
    /// would fail (rectangular obstacles are not counted: never a false
    /// `true`, only a missed one).
    fn ring_covered(&self, c: Vec2, ring: f64, radius: f64, taken: &Buckets<RobotId>, reach: f64) -> bool {
        use std::f64::consts::{PI, TAU};
        // Slack in metres on every distance test, and in radians on every arc.
        let eta = 1e-9 + 1e-12 * (c.x.abs() + c.y.abs() + ring + radius);
        const MU: f64 = 1e-6;
        let mut arcs: Vec<(f64, f64)> = Vec::new();
        // {theta : e . (cos, sin) > v}: an arc centred on `e`'s angle.
        let mut beyond = |angle: f64, v: f64| -> bool {
            if v < -1.0 {
                return true;
            }
            if v < 1.0 {
                arcs.push((angle, v.acos()));
            }
            false
        };
        let inner = self.arena.shrink(radius - OVERLAP_TOLERANCE);
        if beyond(0.0, (inner.max.x + eta - c.x) / ring)
            || beyond(PI, (c.x - inner.min.x + eta) / ring)
            || beyond(PI / 2.0, (inner.max.y + eta - c.y) / ring)
            || beyond(-PI / 2.0, (c.y - inner.min.y + eta) / ring)
        {
            return true;
        }
        // {theta : |c + ring (cos, sin) - q| < reach_q}.
        let mut near_disc = |q: Vec2, reach_q: f64| -> bool {
            let r = reach_q - eta;
            let d = q.dist(c);
            if d + ring < r {
                return true;
            }
            if d < 1e-12 || r <= 0.0 || (d - ring).abs() >= r {
                return false;
            }
            let cos = (d * d + ring * ring - r * r) / (2.0 * d * ring);
            if cos < 1.0 {
                arcs.push(((q - c).angle(), cos.max(-1.0).acos()));
            }
            false
        };
        for o in &self.obstacles {
            if let Obstacle::Circle { centre, radius: ro } = o {
                if near_disc(*centre, ro + radius - OVERLAP_TOLERANCE) {
                    return true;
                }
            }
        }
        let mut whole = false;
        taken.for_each_near_circle(c, ring, radius + reach, |q, rq| {
            whole |= near_disc(q, radius + rq - OVERLAP_TOLERANCE);
        });
        if whole {
            return true;
        }
        // Do the arcs, shrunk by MU, cover [0, 2 pi)?
        let mut spans: Vec<(f64, f64)> = Vec::with_capacity(arcs.len() + 4);
        for (mid, half) in arcs {
            let half = half - MU;
            if half <= 0.0 {
                continue;
            }
            if half >= PI {
                return true;
            }
            let lo = (mid - half).rem_euclid(TAU);
            let hi = lo + 2.0 * half;
            if hi > TAU {
                spans.push((lo, TAU));
                spans.push((0.0, hi - TAU));
            } else {
                spans.push((lo, hi));
            }
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut covered = 0.0;
        for (lo, hi) in spans {
            if lo > covered {
                return false;
            }
            covered = f64::max(covered, hi);
        }
        covered >= TAU
    }
}
