//! A new task-allocation strategy in about 20 lines (docs/allocation.md,
//! "Adding a strategy"): keep fetching the kind you fetched last while you
//! see one, else take the nearest puck. Run it on E4:
//!
//!     cargo run --release -p forage --example sticky_kind [SCENARIO]

use forage_core::allocation::{nearest, Allocator, Candidate, Chooser, Memory};
use forage_core::id::PuckId;
use forage_core::rng::RobotRng;

/// The nearest puck of the kind it fetched last, if it sees one; otherwise
/// the nearest of any kind (MaxPriority's rules I and II either way).
pub struct StickyKind;

impl Allocator for StickyKind {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        let same = memory
            .kind
            .and_then(|k| nearest(robot, candidates, |c| c.kind == k));
        let choice = same.or_else(|| nearest(robot, candidates, |_| true))?;
        memory.kind = candidates.iter().find(|c| c.puck == choice).map(|c| c.kind);
        Some(choice)
    }
}

/// Runs `scenario` (a file or a built-in name) with [`StickyKind`].
pub fn run(scenario: &str) -> Result<forage_core::Report, String> {
    let (sc, _) = forage_scenario::load(scenario).map_err(|e| e.to_string())?;
    let mut sim = forage_core::Simulation::new(sc).map_err(|e| e.to_string())?;
    sim.set_allocator(Box::new(StickyKind));
    Ok(sim.run())
}

pub fn main() {
    let scenario = std::env::args().nth(1).unwrap_or_else(|| "e4-homogeneous".into());
    match run(&scenario) {
        Ok(r) => println!(
            "{scenario} with sticky_kind: {}/{} pucks delivered, completion {}, Total {:.1} s",
            r.mission.delivered,
            r.mission.pucks,
            r.mission
                .completion_time_s
                .map_or("not reached".to_string(), |c| format!("{c:.1} s")),
            r.mission.total_foraging_time_s
        ),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
