//! From the file structs to a validated [`Scenario`]: fill defaults, check
//! every rule, and collect each problem with the dotted path of its field.
//!
//! One validator per section of the file format (docs/scenario-format.md),
//! each in its own file; [`build_with`] runs them in the order below, which
//! is the order problems are reported in. A section that needs what an
//! earlier one decided (the arena's size, the kinds, the robots' radius, the
//! obstacles, the homes) gets it as arguments or through [`Ctx`]. Every
//! default comes from `forage_core::scenario::defaults`.

mod allocation;
mod arena;
mod checker;
mod events;
mod fsa;
mod homes;
mod kinds;
mod motion;
mod near;
mod obstacles;
mod output;
mod physics;
mod pucks;
mod robots;
mod scale;
mod top;

pub use checker::{pattern, Checker, Short, MAX_COUNT, MAX_PER_FIELD, MAX_SHOWN};
/// The kinds' default colours (kept here for the viewer's tests).
pub use forage_core::scenario::defaults::PALETTE;
pub use kinds::MAX_KINDS;

use crate::file::ScenarioFile;
use crate::limits::{Cost, Limits};
use checker::Ctx;
use forage_core::scenario::{Scenario, Team};

pub fn build(f: ScenarioFile, origin: &str) -> Result<Scenario, Vec<(String, String)>> {
    build_with(f, origin, &Limits::current())
}

/// [`build`] against the given size limits instead of the process's.
pub fn build_with(f: ScenarioFile, origin: &str, limits: &Limits) -> Result<Scenario, Vec<(String, String)>> {
    let mut c = Checker::default();
    let s = build_inner(&mut c, f, origin, limits);
    if c.is_clean() {
        Ok(s)
    } else {
        Err(c.finish())
    }
}

fn build_inner(c: &mut Checker, f: ScenarioFile, origin: &str, limits: &Limits) -> Scenario {
    let top = top::check(c, &f, origin);
    let arena = arena::check(c, f.arena.as_ref());
    let physics = physics::check(c, f.physics.as_ref(), top.missionlab, &arena);
    let motion = motion::check(c, f.motion.as_ref(), top.missionlab);
    let kinds = kinds::check(c, &f.kinds);
    let (rf, per_tile) = robots::count(c, f.robots);
    let (tiles, robot_count) = scale::check(c, f.scale.as_ref(), per_tile);
    let (team_kind, body, switch) = robots::body(c, &rf, top.missionlab);

    let ctx = Ctx {
        arena: arena.clone(),
        kind_names: kinds.iter().map(|k| k.name.clone()).collect(),
        kind_index: kinds
            .iter()
            .enumerate()
            .rev()
            .map(|(i, k)| (k.name.clone(), i))
            .collect(),
        capacity: body.capacity,
        robot_radius: body.radius,
        wall_keep: body.radius + motion.safety_margin,
    };
    let obstacles = obstacles::check(c, &f.obstacles, &ctx);
    arena::check_start(c, &ctx, &obstacles.list);
    let homes = homes::check(c, &f.homes, &ctx, &obstacles);
    kinds::check_accepted(c, &kinds, &homes);
    let pucks = pucks::check(c, &f.pucks, &f.events, &ctx, &obstacles, &homes);
    let fsa = fsa::check(c, rf.stop_rule.as_deref(), rf.fsa, &ctx, homes.len());
    robots::check_coverage(c, team_kind, switch, &kinds, robot_count);
    let allocation = allocation::check(c, f.allocation);
    let events = events::check(c, &f.events, top.max_time, robot_count, &ctx, &obstacles, &homes);
    let output = output::check(c, f.output.as_ref(), top.dt);

    let sc = Scenario {
        name: top.name,
        description: f.description.unwrap_or_default(),
        seed: top.seed,
        dt: top.dt,
        max_time: top.max_time,
        arena,
        physics,
        motion,
        kinds,
        homes,
        obstacles: obstacles.list.into_iter().map(|(_, o)| o).collect(),
        pucks,
        robots: Team {
            count: robot_count,
            kind: team_kind,
            body,
            switch,
            fsa,
        },
        allocation,
        events,
        mission: top.mission,
        pickup: top.pickup,
        tiles,
        output,
    };
    size_limits(c, &sc, limits);
    sc
}

/// What the mission would cost, against the limits in force (see
/// [`crate::limits`]). Only a scenario with no other problem is costed: a
/// field already reported has a default standing in for it.
fn size_limits(c: &mut Checker, sc: &Scenario, limits: &Limits) {
    if !c.is_clean() {
        return;
    }
    for (path, msg) in Cost::of(sc).check(limits, sc.tiles.count() > 1) {
        c.err(path, msg);
    }
}
