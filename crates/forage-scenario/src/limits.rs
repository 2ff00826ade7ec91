//! What a scenario will cost to build and run, estimated from the validated
//! numbers alone (nothing is allocated), and the limits it must stay within.
//!
//! A scenario file is input from anyone: a colleague's file, a typo'd
//! exponent. Validation refuses, before anything is built, a mission whose
//! world, team, pucks or step count would exhaust memory or never finish on
//! an ordinary workstation, and says which number is too large. The
//! *default* limits are sized for a 16 GB machine and admit every shipped
//! scenario (`scale-100000` included) with room to spare; `--allow-large`
//! (on every command that loads scenarios) lifts them for big machines. The
//! *hard* limits are never lifted: they keep every size finite and every
//! computation downstream exact (positions, step counters, grid indices).
//!
//! The limits are a property of the machine, not of the mission, so a
//! scenario file cannot lift them itself.
//!
//! Documented in `docs/scenario-format.md` ("Size limits").

use forage_core::scenario::{Change, Placement, Scenario};
use forage_core::world::{Puck, Robot};
use std::sync::atomic::{AtomicBool, Ordering};

static ALLOW_LARGE: AtomicBool = AtomicBool::new(false);

/// Lifts (or restores) the default limits for this process: what
/// `--allow-large` does. The hard limits stay.
pub fn set_allow_large(allow: bool) {
    ALLOW_LARGE.store(allow, Ordering::Relaxed);
}

/// Whether `--allow-large` is in force.
pub fn allow_large() -> bool {
    ALLOW_LARGE.load(Ordering::Relaxed)
}

/// Upper bounds on what a scenario may cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Longest side of the whole world (all tiles), metres.
    pub side: f64,
    /// Robots at the start plus every robot events add.
    pub robots: f64,
    /// Robots placed around one point: a tile's share of the team (each
    /// tile has its own start point), or one `add_robots` event. They are
    /// placed ring by ring without overlap, at a cost that grows with the
    /// square of their number (10,000 take seconds).
    pub robots_per_start: f64,
    /// Pucks at the start (all tiles) plus every puck events add.
    pub pucks: f64,
    /// Homes, all tiles.
    pub homes: f64,
    /// Obstacles, all tiles, plus those events add (placement and every
    /// robot's avoidance check each of them).
    pub obstacles: f64,
    /// `max_time / dt`.
    pub steps: f64,
    /// The estimated memory of the built world and its step loop, bytes.
    pub memory: f64,
    /// The estimated size of a recording (`--record`, `--html`), bytes: it
    /// is built in memory before it is written.
    pub replay: f64,
}

impl Limits {
    /// The limits unless `--allow-large` is given.
    pub const DEFAULT: Limits = Limits {
        side: 100_000.0,
        robots: 1_000_000.0,
        robots_per_start: 10_000.0,
        pucks: 5_000_000.0,
        homes: 1_000_000.0,
        obstacles: 10_000.0,
        steps: 100_000_000.0,
        memory: 4.0 * GIB,
        replay: 2.0 * GIB,
    };

    /// The limits `--allow-large` cannot lift. Sides stay where an f64
    /// still resolves a micrometre; counts where ids fit a u32 (the replay
    /// format and the grids store them so) and the step counter is exact.
    pub const HARD: Limits = Limits {
        side: 1.0e9,
        robots: 10_000_000.0,
        robots_per_start: 10_000_000.0,
        pucks: 100_000_000.0,
        homes: 10_000_000.0,
        obstacles: 1_000_000.0,
        steps: 1.0e15,
        memory: f64::INFINITY,
        replay: f64::INFINITY,
    };

    /// The limits in force in this process.
    pub fn current() -> Limits {
        if allow_large() {
            Limits::HARD
        } else {
            Limits::DEFAULT
        }
    }
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// What a scenario will cost, estimated from its numbers (f64: a count
/// that would overflow an integer still compares correctly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// The whole world's width and height, metres.
    pub width: f64,
    pub height: f64,
    /// One tile's width and height (the arena's), metres.
    pub tile_width: f64,
    pub tile_height: f64,
    pub robots: f64,
    /// The most robots placed around one point, and where that is asked
    /// for: `None` for the team, `Some(i)` for event `i` of the scenario's
    /// events in firing order.
    pub robots_per_start: (f64, Option<usize>),
    pub pucks: f64,
    pub homes: f64,
    pub obstacles: f64,
    pub steps: f64,
    /// Bytes: the world's robots, pucks and homes, the step loop's
    /// per-robot and per-puck buffers and its spatial grids.
    pub memory: f64,
}

/// Bytes a robot costs beyond its struct: time-in-state counters, the step
/// loop's positions, intents, grid entries and parked flags.
const ROBOT_EXTRA_BYTES: f64 = 160.0;
/// Bytes a puck costs beyond its struct: grid entries, placement buckets
/// and positions while the world is built. Measured: 2 x 10^7 random pucks
/// peak at 3.5 GB resident (about 177 bytes each, the struct 64 of them).
const PUCK_EXTRA_BYTES: f64 = 120.0;
/// Bytes per home: its struct, name and the home grid entry.
const HOME_BYTES: f64 = 160.0;
/// Bytes per spatial grid cell (cell starts, placement buckets).
const CELL_BYTES: f64 = 32.0;
/// The step loop's grids never have more cells than this
/// (`forage_core::grid::MAX_CELLS`), nor many more than items.
const MAX_GRID_CELLS: f64 = forage_core::grid::MAX_CELLS as f64;

impl Cost {
    /// The cost of a validated scenario.
    pub fn of(sc: &Scenario) -> Cost {
        let tiles = sc.tiles.x as f64 * sc.tiles.y as f64;
        let width = sc.arena.width * sc.tiles.x as f64;
        let height = sc.arena.height * sc.tiles.y as f64;
        let group_pucks: f64 = sc.pucks.iter().map(|g| placed(&g.placement)).sum();
        let mut robots = sc.robots.count as f64;
        // The team is dealt to the tiles' start points in equal blocks.
        let mut per_start = ((sc.robots.count as f64) / tiles).ceil();
        let mut per_start_at = None;
        let mut pucks = group_pucks * tiles;
        let mut obstacles = sc.obstacles.len() as f64 * tiles;
        for (i, e) in sc.events.iter().enumerate() {
            match &e.change {
                Change::AddPucks(g) => pucks += placed(&g.placement),
                Change::AddRobots { count, .. } => {
                    robots += *count as f64;
                    if *count as f64 > per_start {
                        per_start = *count as f64;
                        per_start_at = Some(i);
                    }
                }
                Change::AddObstacle(_) => obstacles += 1.0,
                // A step change re-draws pucks' kinds: no new pucks.
                Change::FailRobot { .. } | Change::SetKindFractions { .. } => {}
            }
        }
        let homes = sc.homes.len() as f64 * tiles;
        let steps = (sc.max_time / sc.dt).ceil();
        let states = sc.robots.fsa.states.len() as f64;
        let robot_bytes = std::mem::size_of::<Robot>() as f64 + 8.0 * states + ROBOT_EXTRA_BYTES;
        let puck_bytes = std::mem::size_of::<Puck>() as f64 + PUCK_EXTRA_BYTES;
        // Three grids (robots, pucks, homes), each at most MAX_GRID_CELLS.
        let cells = 3.0 * MAX_GRID_CELLS.min(width * height / 64.0).max(1.0);
        let memory = robots * robot_bytes + pucks * puck_bytes + homes * HOME_BYTES + cells * CELL_BYTES;
        Cost {
            width,
            height,
            tile_width: sc.arena.width,
            tile_height: sc.arena.height,
            robots,
            robots_per_start: (per_start, per_start_at),
            pucks,
            homes,
            obstacles,
            steps,
            memory,
        }
    }

    /// Every limit this cost exceeds, as (field path, message). The message
    /// gives the estimate, the limit, and what to do.
    pub fn check(&self, limits: &Limits, tiled: bool) -> Vec<(String, String)> {
        let lift = |hard: bool| {
            if hard {
                "this limit cannot be lifted".to_string()
            } else {
                "make it smaller, or pass --allow-large if this machine can take it".to_string()
            }
        };
        let hard = limits == &Limits::HARD;
        let mut out = Vec::new();
        let world = if tiled { " (all tiles)" } else { "" };
        // A tiled world is big because of its `[scale]`: the problem is
        // reported there, not at the one tile's field.
        let at = |field: &'static str| if tiled { "scale.tiles" } else { field };
        // A side is the arena's fault when one tile is already too long.
        let side_at = |field: &'static str, tile: f64| if tile > limits.side { field } else { at(field) };
        for (path, side, what) in [
            (side_at("arena.width", self.tile_width), self.width, "wide"),
            (side_at("arena.height", self.tile_height), self.height, "high"),
        ] {
            if side > limits.side {
                out.push((
                    path.to_string(),
                    format!(
                        "the world{world} would be {} m {what}, above the limit of {} m; {}",
                        num(side),
                        num(limits.side),
                        lift(hard || side > Limits::HARD.side)
                    ),
                ));
            }
        }
        let counts = [
            (
                if tiled { "scale" } else { "robots.count" },
                self.robots,
                limits.robots,
                Limits::HARD.robots,
                "robots (the team plus robots events add)",
            ),
            (
                at("pucks"),
                self.pucks,
                limits.pucks,
                Limits::HARD.pucks,
                "pucks (every group on every tile plus pucks events add)",
            ),
            (
                at("homes"),
                self.homes,
                limits.homes,
                Limits::HARD.homes,
                "homes (all tiles)",
            ),
            (
                at("obstacles"),
                self.obstacles,
                limits.obstacles,
                Limits::HARD.obstacles,
                "obstacles (all tiles plus those events add)",
            ),
        ];
        for (path, n, limit, hard_limit, what) in counts {
            if n > limit {
                out.push((
                    path.to_string(),
                    format!(
                        "{} {what}, above the limit of {}; {}",
                        num(n),
                        num(limit),
                        lift(hard || n > hard_limit)
                    ),
                ));
            }
        }
        let (per_start, at) = self.robots_per_start;
        if per_start > limits.robots_per_start && self.robots <= limits.robots {
            let (path, what) = match at {
                None if tiled => (
                    "scale".to_string(),
                    "robots per tile start around its start point",
                ),
                None => (
                    "robots.count".to_string(),
                    "robots start around one point (arena.start)",
                ),
                Some(i) => (
                    "events".to_string(),
                    if i == 0 {
                        "robots join at one point in the first add_robots event to fire"
                    } else {
                        "robots join at one point in one add_robots event"
                    },
                ),
            };
            out.push((
                path,
                format!(
                    "{} {what}, above the limit of {}: placing robots without overlap around one point takes time that grows with the square of their number; spread them over tiles ([scale]) or several events, {}",
                    num(per_start),
                    num(limits.robots_per_start),
                    if hard || per_start > Limits::HARD.robots_per_start {
                        "this limit cannot be lifted".to_string()
                    } else {
                        "or pass --allow-large".to_string()
                    }
                ),
            ));
        }
        if self.steps > limits.steps {
            out.push((
                "dt".to_string(),
                format!(
                    "max_time / dt = {} steps, above the limit of {} steps; use a larger dt or a shorter max_time, {}",
                    num(self.steps),
                    num(limits.steps),
                    if hard || self.steps > Limits::HARD.steps {
                        "this limit cannot be lifted".to_string()
                    } else {
                        "or pass --allow-large".to_string()
                    }
                ),
            ));
        }
        if out.is_empty() && self.memory > limits.memory {
            out.push((
                String::new(),
                format!(
                    "building this mission would take about {} of memory ({} robots, {} pucks, {} homes), above the limit of {}; make it smaller, or pass --allow-large if this machine can take it",
                    bytes(self.memory),
                    num(self.robots),
                    num(self.pucks),
                    num(self.homes),
                    bytes(limits.memory)
                ),
            ));
        }
        if out.is_empty() && self.memory > Limits::DEFAULT.memory && !machine_gives(self.memory) {
            // Past the default limits (`--allow-large`) the machine is the
            // limit: ask it up front, so that a world it cannot hold is an
            // error here and not an abort half-way through building it.
            out.push((
                String::new(),
                format!(
                    "building this mission would take about {} of memory ({} robots, {} pucks, {} homes) and this machine would not give that much; make it smaller, or run it on a machine with more memory",
                    bytes(self.memory),
                    num(self.robots),
                    num(self.pucks),
                    num(self.homes)
                ),
            ));
        }
        out
    }
}

/// Whether the operating system would give `bytes` of memory at once: a
/// reservation asked for and given back at once, never touched (so it
/// costs no real memory). Under Linux's default overcommit rule it fails
/// for more than the machine's memory and swap; under `ulimit -v`, for
/// more than the limit. A "yes" is no promise for the whole run: the
/// estimate is rough, and other programs take memory too.
fn machine_gives(bytes: f64) -> bool {
    let Ok(n) = usize::try_from(bytes.ceil() as u64) else {
        return false;
    };
    Vec::<u8>::new().try_reserve_exact(n).is_ok()
}

/// Replay bytes per robot per frame, and per frame: measured on the shipped
/// scenarios (4.2 bytes per robot-frame on `scale-1000`, 40 bytes a frame
/// of 6 robots), rounded up.
const REPLAY_ROBOT_BYTES: f64 = 5.0;
const REPLAY_FRAME_BYTES: f64 = 24.0;

impl Cost {
    /// The estimated size of a recording with a frame every `every` steps.
    pub fn replay_bytes(&self, every: u32) -> f64 {
        let frames = (self.steps / every.max(1) as f64).ceil() + 1.0;
        frames * (self.robots * REPLAY_ROBOT_BYTES + REPLAY_FRAME_BYTES)
    }

    /// Whether a recording every `every` steps stays within the limits;
    /// the message says what to change.
    pub fn check_replay(&self, every: u32, limits: &Limits) -> Result<(), String> {
        let size = self.replay_bytes(every);
        if size <= limits.replay {
            return Ok(());
        }
        Err(format!(
            "recording a frame every {every} step{} would take about {} ({} frames of {} robots), above the limit of {}; record fewer frames (--record-every K), or pass --allow-large if this machine can take it",
            if every == 1 { "" } else { "s" },
            bytes(size),
            num((self.steps / every.max(1) as f64).ceil() + 1.0),
            num(self.robots),
            bytes(limits.replay)
        ))
    }
}

fn placed(p: &Placement) -> f64 {
    match p {
        Placement::At(ps) | Placement::Drawn { at: ps, .. } => ps.len() as f64,
        Placement::Random { count, .. } => *count as f64,
    }
}

/// A count or length for a message: integers as integers with thousands
/// separated, huge or fractional ones in scientific notation.
pub fn num(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e15 && v.fract() == 0.0 {
        let digits = format!("{}", v.abs() as u64);
        let mut out = String::new();
        for (i, ch) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i) % 3 == 0 {
                out.push(',');
            }
            out.push(ch);
        }
        if v < 0.0 {
            format!("-{out}")
        } else {
            out
        }
    } else if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "more than 1.8e308".to_string()
    }
}

/// Bytes for a message, in MiB or GiB.
pub fn bytes(b: f64) -> String {
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else {
        format!("{:.0} MiB", (b / (1024.0 * 1024.0)).max(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(1_000_000.0), "1,000,000");
        assert_eq!(num(999.0), "999");
        assert_eq!(num(1e308), "1.000e308");
        assert_eq!(num(f64::INFINITY), "more than 1.8e308");
        assert_eq!(num(0.5), "5.000e-1");
    }
}
