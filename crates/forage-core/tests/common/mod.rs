//! Small scenarios built in code, so core tests do not depend on the TOML layer.
#![allow(dead_code)]

use forage_core::fsa;
use forage_core::geom::{Rect, Region, Vec2};
use forage_core::id::{IdVec, KindId, PuckId, RobotId};
use forage_core::scenario::*;

pub const COLOURS: [(&str, &str); 3] = [("red", "#d62728"), ("green", "#2ca02c"), ("blue", "#1f77b4")];

/// The dissertation's arena with `pucks[k]` random pucks of kind k, `robots`
/// robots, and one home per kind (or one shared home).
pub fn mission(robots: usize, pucks: &[usize], per_kind_homes: bool, team: TeamKind, seed: u64) -> Scenario {
    let kinds: Vec<KindSpec> = (0..pucks.len())
        .map(|k| KindSpec {
            name: COLOURS[k].0.into(),
            colour: COLOURS[k].1.into(),
        })
        .collect();
    let corners = [Vec2::new(2.5, 27.0), Vec2::new(28.5, 27.0), Vec2::new(28.5, 3.0)];
    let homes = if per_kind_homes {
        (0..pucks.len())
            .map(|k| HomeSpec {
                accepts: Some(vec![KindId::new(k)]),
                ..HomeSpec::disc(&format!("home-{}", kinds[k].name), corners[k], 1.5)
            })
            .collect()
    } else {
        vec![HomeSpec::disc("home", Vec2::new(15.5, 2.5), 1.5)]
    };
    let region = Rect {
        min: Vec2::new(5.0, 5.0),
        max: Vec2::new(26.0, 25.0),
    };
    Scenario {
        name: "test".into(),
        description: String::new(),
        seed,
        dt: 0.1,
        max_time: 3000.0,
        arena: Arena {
            width: 31.0,
            height: 30.0,
            start: defaults::START,
        },
        physics: defaults::physics(),
        motion: defaults::motion(),
        kinds,
        homes,
        obstacles: vec![],
        pucks: pucks
            .iter()
            .enumerate()
            .map(|(k, &n)| PuckGroup {
                kind: KindId::new(k),
                shape: Shape::Circle,
                size: 1.0,
                radius: 0.3,
                placement: Placement::Random {
                    count: n,
                    region: Region::Rect { rect: region },
                },
            })
            .collect(),
        robots: Team {
            count: robots,
            kind: team,
            body: defaults::body(),
            switch: Switch::WhenExhausted,
            fsa: fsa::builtin(if per_kind_homes { "table-4.5" } else { "table-4.4" }).unwrap(),
        },
        allocation: AllocationSpec::new(Strategy::MaxPriority, Claims::Global),
        events: vec![],
        mission: MissionMode::Complete,
        pickup: forage_core::scenario::Pickup::Carry,
        tiles: Tiles::ONE,
        output: Default::default(),
    }
}

// ---------------------------------------------------------------------------
// More builders.

use forage_core::geom::Obstacle;
use forage_core::world::{PuckState, World, OVERLAP_TOLERANCE};
use forage_core::Simulation;

/// Like [`mission`], but in a `width` x `height` arena: homes in the corners
/// (or one shared home at the bottom middle), robots start at (2.5, 3.0),
/// random pucks at least 4 m from the walls. Needs width, height >= 12.
pub fn arena_mission(
    width: f64,
    height: f64,
    robots: usize,
    pucks: &[usize],
    per_kind_homes: bool,
    team: TeamKind,
    seed: u64,
) -> Scenario {
    let mut sc = mission(robots, pucks, per_kind_homes, team, seed);
    sc.arena.width = width;
    sc.arena.height = height;
    let corners = [
        Vec2::new(2.5, height - 3.0),
        Vec2::new(width - 2.5, height - 3.0),
        Vec2::new(width - 2.5, 3.0),
    ];
    if per_kind_homes {
        for (k, h) in sc.homes.iter_mut().enumerate() {
            h.place_at(corners[k]);
        }
    } else {
        sc.homes[0].place_at(Vec2::new(width / 2.0, 2.5));
    }
    let region = Rect {
        min: Vec2::new(4.0, 4.0),
        max: Vec2::new(width - 4.0, height - 4.0),
    };
    for g in &mut sc.pucks {
        if let Placement::Random { region: r, .. } = &mut g.placement {
            *r = Region::Rect { rect: region };
        }
    }
    sc
}

/// Standard pucks of `kind` at fixed positions.
pub fn pucks_at(kind: usize, positions: &[(f64, f64)]) -> PuckGroup {
    PuckGroup {
        kind: KindId::new(kind),
        shape: Shape::Circle,
        size: 1.0,
        radius: 0.3,
        placement: Placement::At(positions.iter().map(|&(x, y)| Vec2::new(x, y)).collect()),
    }
}

/// A crowded mission: `robots` robots in a 12 x 12 m arena, one home for
/// everything, and four pucks in a tight cluster every robot sees at once.
pub fn crowded(robots: usize, claims: Claims, seed: u64) -> Scenario {
    let mut sc = mission(robots, &[0], false, TeamKind::Homogeneous, seed);
    sc.arena.width = 12.0;
    sc.arena.height = 12.0;
    sc.homes[0].place_at(Vec2::new(9.5, 2.5));
    sc.pucks = vec![pucks_at(0, &[(7.0, 8.0), (7.7, 8.0), (7.0, 8.7), (7.7, 8.7)])];
    sc.allocation.claims = claims;
    sc.max_time = 1500.0;
    sc
}

/// Steps `sim` until some robot carries a puck; returns (time, robot).
pub fn first_carry(sim: &mut Simulation, max_steps: usize) -> Option<(f64, RobotId)> {
    for _ in 0..max_steps {
        sim.step();
        if let Some(r) = sim.world().robots.iter().find(|r| r.carrying.is_some()) {
            return Some((sim.time(), r.id));
        }
        if sim.ended().is_some() {
            return None;
        }
    }
    None
}

// ---------------------------------------------------------------------------
// Invariants, checked after every step.

/// Everything that must hold of a world at any instant, as messages.
/// Solid `contacts`: bodies must not overlap each other, walls or
/// obstacles; `StaticOnly`: robots must not overlap walls or obstacles;
/// `None`: robot centres must stay inside the arena shrunk by `clearance`.
pub fn world_errors(w: &World, contacts: Contacts, clearance: f64) -> Vec<String> {
    let solid = contacts != Contacts::None;
    let tol = OVERLAP_TOLERANCE;
    let mut errs = w.consistency_errors();
    let (free, claimed, carried, delivered) = w.puck_counts();
    if free + claimed + carried + delivered != w.pucks.len() {
        errs.push(format!(
            "puck counts {free}+{claimed}+{carried}+{delivered} != {}",
            w.pucks.len()
        ));
    }
    let holders = w.robots.iter().filter(|r| r.carrying.is_some()).count();
    if holders != carried {
        errs.push(format!("{holders} robots carry, but {carried} pucks are carried"));
    }
    for p in &w.pucks {
        match p.state {
            PuckState::Claimed(r) | PuckState::Carried(r) if !w.robots[r].alive => {
                errs.push(format!("puck {} is {:?} by failed robot {r}", p.id, p.state))
            }
            _ => {}
        }
        if p.state.on_ground() {
            if !w.arena.shrink(p.radius - tol).contains(p.pos) {
                errs.push(format!("puck {} at {:?} crosses a wall", p.id, p.pos));
            }
            for (k, o) in w.obstacles.iter().enumerate() {
                if o.surface(p.pos).0 < p.radius - tol {
                    errs.push(format!("puck {} at {:?} is inside obstacle {k}", p.id, p.pos));
                }
            }
        }
    }
    for r in &w.robots {
        if !r.alive && (r.carrying.is_some() || r.target.is_some()) {
            errs.push(format!("failed robot {} still holds or targets a puck", r.id));
        }
        if !r.pos.x.is_finite() || !r.pos.y.is_finite() {
            errs.push(format!("robot {} at non-finite {:?}", r.id, r.pos));
            continue;
        }
        if solid {
            if !w.arena.shrink(r.radius - tol).contains(r.pos) {
                errs.push(format!("robot {} at {:?} crosses a wall", r.id, r.pos));
            }
            for (k, o) in w.obstacles.iter().enumerate() {
                let d = o.surface(r.pos).0;
                if d < r.radius - tol {
                    errs.push(format!(
                        "robot {} at {:?} is {:.6} m inside obstacle {k}",
                        r.id,
                        r.pos,
                        r.radius - d
                    ));
                }
            }
            let others = if contacts.robots_collide() {
                &w.robots.as_slice()[r.id.index() + 1..]
            } else {
                &[]
            };
            for q in others {
                let d = r.pos.dist(q.pos);
                if d < r.radius + q.radius - tol {
                    errs.push(format!(
                        "robots {} and {} overlap by {:.6} m",
                        r.id,
                        q.id,
                        r.radius + q.radius - d
                    ));
                }
            }
        } else if !w.arena.shrink(clearance - tol).contains(r.pos) {
            errs.push(format!("robot {} at {:?} left the arena", r.id, r.pos));
        }
    }
    errs
}

/// Tracks a running simulation and checks, after every step, the world
/// invariants plus what must hold between steps: delivered pucks stay
/// delivered (so the count never decreases), pucks on the ground do not
/// move unless just put down, and the puck total only grows.
pub struct Checker {
    contacts: Contacts,
    clearance: f64,
    prev: Vec<(PuckState, Vec2)>,
    obstacles: usize,
    delivered: usize,
    pub steps: usize,
    log: LogModel,
}

impl Checker {
    pub fn new(sim: &Simulation) -> Checker {
        let ph = &sim.scenario().physics;
        Checker {
            contacts: ph.contacts,
            clearance: ph.wall_clearance,
            prev: Vec::new(),
            obstacles: sim.world().obstacles.len(),
            delivered: 0,
            steps: 0,
            log: LogModel::new(sim),
        }
    }

    /// Errors in the current state of `sim` (call after each step).
    pub fn check(&mut self, sim: &Simulation) -> Vec<String> {
        let w = sim.world();
        let mut errs = world_errors(w, self.contacts, self.clearance);
        errs.extend(self.log.follow(sim));
        let t = sim.time();
        if w.pucks.len() < self.prev.len() {
            errs.push(format!(
                "puck total fell from {} to {}",
                self.prev.len(),
                w.pucks.len()
            ));
        }
        for (p, &(state, pos)) in w.pucks.iter().zip(&self.prev) {
            if let PuckState::Delivered(_) = state {
                if p.state != state {
                    errs.push(format!("delivered puck {} became {:?}", p.id, p.state));
                }
            }
            // A new obstacle may push lying pucks out of its way.
            let pushed = w.obstacles.len() != self.obstacles;
            if state.on_ground() && p.state.on_ground() && p.pos != pos && !pushed {
                errs.push(format!(
                    "puck {} moved on the ground {:?} -> {:?}",
                    p.id, pos, p.pos
                ));
            }
        }
        let delivered = w.puck_counts().3;
        if delivered < self.delivered {
            errs.push(format!("delivered count fell {} -> {delivered}", self.delivered));
        }
        self.delivered = delivered;
        self.obstacles = w.obstacles.len();
        self.prev.clear();
        self.prev.extend(w.pucks.iter().map(|p| (p.state, p.pos)));
        self.steps += 1;
        errs.into_iter().map(|e| format!("t = {t:.1} s: {e}")).collect()
    }
}

/// The world as the event log tells it: every puck's state, what each
/// robot carries, which robots work, how many obstacles, and each robot's
/// deliveries, conflicts and abandoned targets -- changed only by the
/// events `sim.log()` publishes, and compared with the world and the
/// robots' own counters, so a change the log does not tell of (or tells
/// wrongly) is found.
struct LogModel {
    cursor: u64,
    pucks: IdVec<PuckId, PuckState>,
    carrying: IdVec<RobotId, Option<PuckId>>,
    alive: IdVec<RobotId, bool>,
    /// (delivered, conflicts, abandoned) per robot.
    counts: IdVec<RobotId, (usize, usize, usize)>,
    obstacles: usize,
    deliveries: usize,
}

impl LogModel {
    fn new(sim: &Simulation) -> LogModel {
        let w = sim.world();
        LogModel {
            cursor: sim.log().cursor(),
            pucks: w.pucks.iter().map(|p| p.state).collect(),
            carrying: w.robots.iter().map(|r| r.carrying).collect(),
            alive: w.robots.iter().map(|r| r.alive).collect(),
            counts: w.robots.iter().map(counts).collect(),
            obstacles: w.obstacles.len(),
            deliveries: sim.log().deliveries().len(),
        }
    }

    /// Applies the events published since the last call; errors where the
    /// log and the world disagree.
    fn follow(&mut self, sim: &Simulation) -> Vec<String> {
        use forage_core::log::Event;
        let w = sim.world();
        let (events, missed) = sim.log().since(self.cursor);
        self.cursor = sim.log().cursor();
        let mut errs = Vec::new();
        if missed > 0 {
            errs.push(format!("the log dropped {missed} events before they were read"));
        }
        let mut want = |ok: bool, what: String| {
            if !ok {
                errs.push(what);
            }
        };
        for e in events {
            let ev = e.event;
            let msg = |m: &str| format!("{ev:?} at step {}: {m}", e.step);
            match ev {
                Event::Claimed { robot, puck } => {
                    let s = &mut self.pucks[puck];
                    want(*s == PuckState::Free, msg(&format!("claimed a {s:?} puck")));
                    *s = PuckState::Claimed(robot);
                }
                Event::Released { robot, puck } => {
                    let s = &mut self.pucks[puck];
                    want(
                        *s == PuckState::Claimed(robot),
                        msg(&format!("released a {s:?} puck")),
                    );
                    *s = PuckState::Free;
                }
                Event::Grasped { robot, puck } => {
                    let s = &mut self.pucks[puck];
                    want(s.on_ground(), msg(&format!("grasped a {s:?} puck")));
                    *s = PuckState::Carried(robot);
                    self.carrying[robot] = Some(puck);
                }
                Event::Delivered {
                    robot,
                    puck,
                    kind,
                    home,
                } => {
                    let s = &mut self.pucks[puck];
                    want(
                        *s == PuckState::Carried(robot),
                        msg(&format!("delivered a {s:?} puck")),
                    );
                    want(w.pucks[puck].kind == kind, msg("of another kind"));
                    *s = PuckState::Delivered(home);
                    self.carrying[robot] = None;
                    self.deliveries += 1;
                    self.counts[robot].0 += 1;
                }
                Event::Dropped { robot, puck } => {
                    let s = &mut self.pucks[puck];
                    want(
                        *s == PuckState::Carried(robot),
                        msg(&format!("dropped a {s:?} puck")),
                    );
                    *s = PuckState::Free;
                    self.carrying[robot] = None;
                }
                Event::RobotFailed { robot } => {
                    want(self.alive[robot], msg("failed twice"));
                    self.alive[robot] = false;
                }
                Event::RobotsAdded { first, count } => {
                    want(first == self.alive.next_id(), msg("not the next robot ids"));
                    for r in &w.robots[first..][..count as usize] {
                        self.alive.push(true);
                        self.carrying.push(r.carrying);
                        self.counts.push((0, 0, 0));
                    }
                }
                Event::PucksAdded { first, count } => {
                    want(first == self.pucks.next_id(), msg("not the next puck ids"));
                    self.pucks.extend((0..count).map(|_| PuckState::Free));
                }
                Event::Respawned { delivered, new, kind } => {
                    let was = self.pucks[delivered];
                    want(
                        matches!(was, PuckState::Delivered(_)),
                        msg("respawned an undelivered puck"),
                    );
                    want(new == self.pucks.next_id(), msg("not the next puck id"));
                    want(w.pucks[new].kind == kind, msg("of another kind"));
                    self.pucks.push(PuckState::Free);
                }
                Event::ObstacleAdded { obstacle } => {
                    want(obstacle.index() == self.obstacles, msg("not the next obstacle"));
                    self.obstacles += 1;
                }
                Event::Conflict { robot, .. } => self.counts[robot].1 += 1,
                Event::Abandoned { robot, .. } => self.counts[robot].2 += 1,
                Event::Chasing { .. } | Event::ClaimRefused { .. } | Event::KindFractionsChanged { .. } => {}
            }
        }
        let states: IdVec<PuckId, PuckState> = w.pucks.iter().map(|p| p.state).collect();
        if states != self.pucks {
            let i = (0..states.len().max(self.pucks.len()))
                .map(PuckId::new)
                .find(|&i| states.get(i) != self.pucks.get(i))
                .unwrap_or(PuckId(0));
            errs.push(format!(
                "the log says puck {i} is {:?}, the world {:?}",
                self.pucks.get(i),
                states.get(i)
            ));
        }
        let carrying: IdVec<RobotId, Option<PuckId>> = w.robots.iter().map(|r| r.carrying).collect();
        if carrying != self.carrying {
            errs.push(format!(
                "the log's carried pucks {:?} differ from the world's {carrying:?}",
                self.carrying
            ));
        }
        let have: IdVec<RobotId, (usize, usize, usize)> = w.robots.iter().map(counts).collect();
        if have != self.counts {
            let i = have
                .ids()
                .find(|&i| have.get(i) != self.counts.get(i))
                .unwrap_or(RobotId(0));
            errs.push(format!(
                "robot {i}: the log tells of (delivered, conflicts, abandoned) {:?}, its counters say {:?}",
                self.counts.get(i),
                have.get(i)
            ));
        }
        let alive: IdVec<RobotId, bool> = w.robots.iter().map(|r| r.alive).collect();
        if alive != self.alive {
            errs.push(format!(
                "the log's working robots {:?} differ from the world's {alive:?}",
                self.alive
            ));
        }
        if w.obstacles.len() != self.obstacles {
            errs.push(format!(
                "the log tells of {} obstacles, the world has {}",
                self.obstacles,
                w.obstacles.len()
            ));
        }
        if sim.log().deliveries().len() != self.deliveries {
            errs.push(format!(
                "{} deliveries kept, {} published",
                sim.log().deliveries().len(),
                self.deliveries
            ));
        }
        errs
    }
}

/// A robot's (delivered, conflicts, abandoned) counters.
fn counts(r: &forage_core::world::Robot) -> (usize, usize, usize) {
    (r.metrics.delivered, r.metrics.conflicts, r.metrics.abandoned)
}

/// Runs `sim` for at most `max_steps` steps (or to its end), checking every
/// invariant after the build and after every step; panics on the first failure.
pub fn run_checked(sim: &mut Simulation, max_steps: usize) -> Checker {
    let mut c = Checker::new(sim);
    let errs = c.check(sim);
    assert!(errs.is_empty(), "after build: {errs:#?}");
    for _ in 0..max_steps {
        if sim.ended().is_some() {
            break;
        }
        sim.step();
        let errs = c.check(sim);
        assert!(errs.is_empty(), "{errs:#?}");
    }
    c
}

/// Whether obstacle `o` keeps at least `clear` metres from `p`.
pub fn clear_of(o: &Obstacle, p: Vec2, clear: f64) -> bool {
    o.surface(p).0 >= clear
}
