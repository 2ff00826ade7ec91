//! Changes made by hand while a mission runs -- the viewer's live mode and
//! the Python module's `Simulation.inject` -- and the one check every
//! change goes through: [`check`], which [`crate::Simulation::inject`] runs
//! before it applies anything, so a refused change leaves the mission as it
//! was.

use crate::geom::{Obstacle, Rect, Vec2};
use crate::id::{KindId, RobotId};
use crate::mission::clock::EndReason;
use crate::mission::Mission;
use crate::scenario::{defaults, EventAction, Placement, PuckGroup, Scenario, Shape};
use std::fmt;

/// A change made while the mission runs.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    AddPuck { kind: usize, x: f64, y: f64 },
    AddObstacle(Obstacle),
    FailRobot(usize),
}

/// The shape, size and radius of an added puck of `kind`: those of the
/// scenario's first group of that kind, else the defaults.
pub fn puck_look(sc: &Scenario, kind: KindId) -> (Shape, f64, f64) {
    sc.pucks
        .iter()
        .find(|g| g.kind == kind)
        .map(|g| (g.shape, g.size, g.radius))
        .unwrap_or((
            Shape::Circle,
            defaults::PUCK_SIZE.min(sc.robots.body.capacity),
            defaults::PUCK_RADIUS,
        ))
}

/// The index of the kind called `name` (a kind may be given by name
/// wherever a live change takes one: the viewer's commands, Python's
/// `inject`).
pub fn kind_named(sim: &crate::Simulation, name: &str) -> Result<usize, EditError> {
    let kinds = &sim.world().kinds;
    kinds
        .iter()
        .position(|k| k == name)
        .ok_or_else(|| EditError::UnknownKindName {
            name: name.to_string(),
            kinds: kinds.iter().cloned().collect(),
        })
}

/// A number typed by a user as an id: past any id there can be, it names
/// none (the check refuses it) instead of wrapping round to a small one.
fn saturating_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// A rectangle obstacle from two corners in any order.
pub fn rect_obstacle(a: Vec2, b: Vec2) -> Obstacle {
    Obstacle::Rect {
        rect: Rect {
            min: Vec2::new(a.x.min(b.x), a.y.min(b.y)),
            max: Vec2::new(a.x.max(b.x), a.y.max(b.y)),
        },
    }
}

/// Why a change to a running mission was refused (nothing changed), or, for
/// [`EditError::NotCarriedOut`], could not be carried out as asked.
#[derive(Clone, Debug, PartialEq)]
pub enum EditError {
    /// The mission ran out of time or robots: it has ended for good, and a
    /// saved change after its end would, as a pending event, keep the saved
    /// mission running. (One that delivered everything, or stalled, resumes.)
    Ended(EndReason),
    UnknownKind {
        kind: KindId,
        kinds: usize,
    },
    /// A kind given by a name the mission has no kind of.
    UnknownKindName {
        name: String,
        kinds: Vec<String>,
    },
    PositionNotANumber,
    PuckNotPositive,
    TooHeavy {
        size: f64,
        capacity: f64,
    },
    OutsideArena(Vec2),
    InsideObstacle(Vec2),
    /// An obstacle of no size, or not wholly inside the arena.
    BadObstacle,
    ObstacleOverHome,
    NoRobot {
        robot: RobotId,
        time: f64,
    },
    RobotFailed(RobotId),
    KindFractions {
        kinds: usize,
    },
    /// The event itself failed (random pucks or robots found no room).
    NotCarriedOut(String),
}

impl fmt::Display for EditError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EditError::Ended(e) => write!(f, "the mission has ended ({}); restart to run it again", e.name()),
            EditError::UnknownKind { kind, kinds } => match kinds {
                0 => write!(f, "there is no kind {kind}; the mission has no kinds"),
                1 => write!(f, "there is no kind {kind}; the only kind is 0"),
                n => write!(f, "there is no kind {kind}; kinds are 0 to {}", n - 1),
            },
            EditError::UnknownKindName { name, kinds } => write!(
                f,
                "there is no kind `{}`; kinds are {}",
                crate::text::escape(name),
                kinds.join(", ")
            ),
            EditError::PositionNotANumber => write!(f, "the puck position is not a number"),
            EditError::PuckNotPositive => write!(f, "puck radius and size must be greater than 0"),
            EditError::TooHeavy { size, capacity } => {
                write!(f, "puck size {size} exceeds the robots' capacity {capacity}")
            }
            EditError::OutsideArena(p) => write!(f, "({:.2}, {:.2}) is outside the arena", p.x, p.y),
            EditError::InsideObstacle(p) => write!(f, "({:.2}, {:.2}) is inside an obstacle", p.x, p.y),
            EditError::BadObstacle => write!(
                f,
                "an obstacle must have a positive size and lie inside the arena"
            ),
            EditError::ObstacleOverHome => write!(f, "an obstacle must not cover a home"),
            EditError::NoRobot { robot, time } => {
                write!(f, "fail_robot: there is no robot {robot} at t = {time}")
            }
            EditError::RobotFailed(robot) => write!(f, "fail_robot: robot {robot} has already failed"),
            EditError::KindFractions { kinds } => {
                write!(f, "kind fractions must be {kinds} numbers in [0, 1] summing to 1")
            }
            EditError::NotCarriedOut(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for EditError {}

/// Whether mission `m` takes `action` now: the mission has not ended for good,
/// a puck is of a kind that exists, liftable, inside the arena and clear of
/// obstacles, an obstacle has a size, lies inside the arena and covers no
/// home, a failed robot exists and works, kind fractions sum to 1. A
/// scenario file's events are checked when the file is read, with the
/// file's positions (forage-scenario); this is the check for changes made
/// while the mission runs.
pub fn check(m: &Mission, action: &EventAction) -> Result<(), EditError> {
    if let Some(e) = m.clock.ended.filter(|e| e.is_final()) {
        return Err(EditError::Ended(e));
    }
    let (sc, w) = (&m.scenario, &m.world);
    match action {
        EventAction::AddPucks(g) => {
            if w.kinds.get(g.kind).is_none() {
                return Err(EditError::UnknownKind {
                    kind: g.kind,
                    kinds: w.kinds.len(),
                });
            }
            if let Placement::At(ps) = &g.placement {
                if ps.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                    return Err(EditError::PositionNotANumber);
                }
            }
            if !(g.radius > 0.0 && g.size > 0.0) {
                return Err(EditError::PuckNotPositive);
            }
            let capacity = sc.robots.body.capacity;
            if g.size > capacity {
                return Err(EditError::TooHeavy {
                    size: g.size,
                    capacity,
                });
            }
            if let Placement::At(ps) = &g.placement {
                if let Some(p) = ps.iter().find(|p| !w.arena.shrink(g.radius).contains(**p)) {
                    return Err(EditError::OutsideArena(*p));
                }
                if let Some(p) = ps
                    .iter()
                    .find(|p| w.obstacles.iter().any(|o| o.surface(**p).0 < g.radius))
                {
                    return Err(EditError::InsideObstacle(*p));
                }
            }
        }
        EventAction::AddObstacle(o) => {
            let ok = match *o {
                Obstacle::Circle { centre, radius } => {
                    radius > 0.0 && radius.is_finite() && w.arena.shrink(radius).contains(centre)
                }
                Obstacle::Rect { rect } => {
                    rect.min.x < rect.max.x
                        && rect.min.y < rect.max.y
                        && w.arena.contains(rect.min)
                        && w.arena.contains(rect.max)
                }
            };
            if !ok {
                return Err(EditError::BadObstacle);
            }
            if w.homes.iter().any(|h| h.region.overlaps_obstacle(o)) {
                return Err(EditError::ObstacleOverHome);
            }
        }
        EventAction::FailRobot { robot } => match w.robots.get(*robot) {
            None => {
                return Err(EditError::NoRobot {
                    robot: *robot,
                    time: crate::time::round(m.clock.time, m.scenario.dt),
                })
            }
            Some(r) if !r.alive => return Err(EditError::RobotFailed(*robot)),
            Some(_) => {}
        },
        EventAction::SetKindFractions { fractions, .. } => {
            if fractions.len() != w.kinds.len()
                || fractions.iter().any(|f| !(0.0..=1.0).contains(f))
                || (fractions.iter().sum::<f64>() - 1.0).abs() > 1e-6
            {
                return Err(EditError::KindFractions { kinds: w.kinds.len() });
            }
        }
        EventAction::AddRobots { .. } => {}
    }
    Ok(())
}

/// The event `edit` becomes in a mission of `sc` (checked when applied).
pub fn action(sc: &Scenario, edit: &Edit) -> EventAction {
    match *edit {
        Edit::AddPuck { kind, x, y } => {
            let kind = KindId(saturating_u32(kind));
            let (shape, size, radius) = puck_look(sc, kind);
            EventAction::AddPucks(PuckGroup {
                kind,
                shape,
                size,
                radius,
                placement: Placement::At(vec![Vec2::new(x, y)]),
            })
        }
        Edit::AddObstacle(o) => EventAction::AddObstacle(o),
        Edit::FailRobot(robot) => EventAction::FailRobot {
            robot: RobotId(saturating_u32(robot)),
        },
    }
}
