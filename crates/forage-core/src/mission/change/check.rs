//! The one check of a live change -- the viewer's live mode, the Python
//! module's `Simulation.inject`, a program's own -- which
//! [`crate::Simulation::inject`] runs before it applies anything, so a
//! refused change leaves the mission as it was. It holds a change to the
//! rules a scenario file's events are held to ([`super::rules`]), against
//! the running world: its arena, its obstacles (those events added too),
//! its robots as they are now.

use super::rules::{self, Broken};
use crate::geom::Vec2;
use crate::id::{KindId, RobotId};
use crate::mission::clock::{Clock, EndReason};
use crate::scenario::{Change, Placement, Scenario};
use crate::world::World;
use std::fmt;

/// Why a change to a running mission was refused (nothing changed), or, for
/// [`ChangeError::NotCarriedOut`], could not be carried out as asked.
#[derive(Clone, Debug, PartialEq)]
pub enum ChangeError {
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
    /// The change itself failed (random pucks or robots found no room).
    NotCarriedOut(String),
}

impl fmt::Display for ChangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChangeError::Ended(e) => {
                write!(f, "the mission has ended ({}); restart to run it again", e.name())
            }
            ChangeError::UnknownKind { kind, kinds } => match kinds {
                0 => write!(f, "there is no kind {kind}; the mission has no kinds"),
                1 => write!(f, "there is no kind {kind}; the only kind is 0"),
                n => write!(f, "there is no kind {kind}; kinds are 0 to {}", n - 1),
            },
            ChangeError::UnknownKindName { name, kinds } => write!(
                f,
                "there is no kind `{}`; kinds are {}",
                crate::text::escape(name),
                kinds.join(", ")
            ),
            ChangeError::PositionNotANumber => write!(f, "the puck position is not a number"),
            ChangeError::PuckNotPositive => write!(f, "puck radius and size must be greater than 0"),
            ChangeError::TooHeavy { size, capacity } => {
                write!(f, "puck size {size} exceeds the robots' capacity {capacity}")
            }
            ChangeError::OutsideArena(p) => write!(f, "({:.2}, {:.2}) is outside the arena", p.x, p.y),
            ChangeError::InsideObstacle(p) => write!(f, "({:.2}, {:.2}) is inside an obstacle", p.x, p.y),
            ChangeError::BadObstacle => write!(
                f,
                "an obstacle must have a positive size and lie inside the arena"
            ),
            ChangeError::ObstacleOverHome => write!(f, "an obstacle must not cover a home"),
            ChangeError::NoRobot { robot, time } => {
                write!(f, "fail_robot: there is no robot {robot} at t = {time}")
            }
            ChangeError::RobotFailed(robot) => write!(f, "fail_robot: robot {robot} has already failed"),
            ChangeError::KindFractions { kinds } => {
                write!(f, "kind fractions must be {kinds} numbers in [0, 1] summing to 1")
            }
            ChangeError::NotCarriedOut(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for ChangeError {}

/// The index of the kind called `name` (a kind may be given by name
/// wherever a live change takes one: the viewer's commands, Python's
/// `inject`).
pub fn kind_named(sim: &crate::Simulation, name: &str) -> Result<KindId, ChangeError> {
    let kinds = &sim.world().kinds;
    kinds
        .iter_ids()
        .find(|(_, k)| *k == name)
        .map(|(id, _)| id)
        .ok_or_else(|| ChangeError::UnknownKindName {
            name: name.to_string(),
            kinds: kinds.as_slice().to_vec(),
        })
}

/// Whether a mission at `clock`, of scenario `sc` and world `w`, takes
/// `change` now: the mission has not ended for good; a puck is of a kind that exists, liftable, inside the arena and
/// clear of obstacles; an obstacle has a size, lies inside the arena and
/// covers no home; robots are added inside the arena; a failed robot
/// exists and works; kind fractions are one per kind, in [0, 1], summing
/// to 1.
pub fn check(clock: &Clock, sc: &Scenario, w: &World, change: &Change) -> Result<(), ChangeError> {
    if let Some(e) = clock.ended.filter(|e| e.is_final()) {
        return Err(ChangeError::Ended(e));
    }
    match change {
        Change::AddPucks(g) => {
            if w.kinds.get(g.kind).is_none() {
                return Err(ChangeError::UnknownKind {
                    kind: g.kind,
                    kinds: w.kinds.len(),
                });
            }
            let at: &[Vec2] = match &g.placement {
                Placement::At(ps) | Placement::Drawn { at: ps, .. } => ps,
                Placement::Random { .. } => &[],
            };
            if at.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                return Err(ChangeError::PositionNotANumber);
            }
            rules::puck(g.size, g.radius, sc.robots.body.capacity).map_err(|e| match e {
                Broken::TooHeavy { size, capacity } => ChangeError::TooHeavy { size, capacity },
                _ => ChangeError::PuckNotPositive,
            })?;
            if let Some(p) = at.iter().find(|p| !rules::disc_inside(&w.arena, **p, g.radius)) {
                return Err(ChangeError::OutsideArena(*p));
            }
            if let Some(p) = at
                .iter()
                .find(|p| w.obstacles.iter().any(|o| rules::overlaps(o, **p, g.radius)))
            {
                return Err(ChangeError::InsideObstacle(*p));
            }
        }
        Change::AddObstacle(o) => {
            if rules::obstacle(o, &w.arena).is_err() {
                return Err(ChangeError::BadObstacle);
            }
            if w.homes.iter().any(|h| rules::covers_home(o, &h.region)) {
                return Err(ChangeError::ObstacleOverHome);
            }
        }
        Change::AddRobots { near, .. } => {
            // (A coordinate that is not a number is inside nothing.)
            if !rules::disc_inside(&w.arena, *near, sc.robots.body.radius) {
                return Err(ChangeError::OutsideArena(*near));
            }
        }
        Change::FailRobot { robot } => match w.robots.get(*robot) {
            None => {
                return Err(ChangeError::NoRobot {
                    robot: *robot,
                    time: crate::time::round(clock.time, sc.dt),
                })
            }
            Some(r) if !r.alive => return Err(ChangeError::RobotFailed(*robot)),
            Some(_) => {}
        },
        Change::SetKindFractions { fractions, .. } => {
            if fractions.len() != w.kinds.len() || rules::fractions(fractions).is_err() {
                return Err(ChangeError::KindFractions { kinds: w.kinds.len() });
            }
        }
    }
    Ok(())
}
