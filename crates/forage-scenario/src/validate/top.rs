//! The top level: `name`, `seed`, `dt`, `max_time`, `mission`, `profile`.

use super::checker::{Checker, Short};
use crate::file::ScenarioFile;
use forage_core::scenario::{defaults, MissionMode, Pickup};

/// The top-level fields, checked.
pub(super) struct Top {
    pub(super) name: String,
    pub(super) seed: u64,
    pub(super) dt: f64,
    pub(super) max_time: f64,
    pub(super) mission: MissionMode,
    pub(super) pickup: Pickup,
    /// `profile = "missionlab"`: the defaults of `[physics]`,
    /// `motion.avoid_robots` and `robots.sensor_range`, `target_range` and
    /// `pickup_range` are MissionLab 7.0's.
    pub(super) missionlab: bool,
}

/// `origin` names the file: an unnamed scenario takes its file name.
pub(super) fn check(c: &mut Checker, f: &ScenarioFile, origin: &str) -> Top {
    let name = match f.name.clone() {
        Some(n) if n.trim().is_empty() => {
            c.err("name", "must not be empty; leave it out to use the file name");
            n
        }
        Some(n) => n,
        None => std::path::Path::new(origin)
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .unwrap_or(defaults::NAME)
            .to_string(),
    };
    let seed = match f.seed {
        Some(s) if s < 0 => {
            c.err("seed", format!("must be 0 or more, got {s}"));
            defaults::SEED
        }
        Some(s) => s as u64,
        None => defaults::SEED,
    };
    let dt = c.positive("dt", f.dt, defaults::DT);
    let max_time = c.positive("max_time", f.max_time, defaults::MAX_TIME);
    if f.dt.is_some() && dt > max_time {
        c.err(
            "dt",
            format!("must not exceed max_time ({} s), got {dt:?}", Short(max_time)),
        );
    }
    let mission = c.choice(
        "mission",
        f.mission.as_deref(),
        defaults::MISSION,
        &[
            ("complete", MissionMode::Complete),
            ("continuous", MissionMode::Continuous),
        ],
    );
    let pickup = c.choice(
        "pickup",
        f.pickup.as_deref(),
        defaults::PICKUP,
        &[("carry", Pickup::Carry), ("consume", Pickup::Consume)],
    );
    if pickup == Pickup::Consume && mission != MissionMode::Continuous {
        c.err(
            "pickup",
            "\"consume\" needs mission = \"continuous\" (a consumed puck respawns, so the pucks in play stay fixed); use pickup = \"carry\" in a complete mission",
        );
    }
    let missionlab = c.choice(
        "profile",
        f.profile.as_deref(),
        defaults::MISSIONLAB_PROFILE,
        &[("forage", false), ("missionlab", true)],
    );
    Top {
        name,
        seed,
        dt,
        max_time,
        mission,
        pickup,
        missionlab,
    }
}
