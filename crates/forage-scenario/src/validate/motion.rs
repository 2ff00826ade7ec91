//! `[motion]`: kinematics and the motor schemas' gains; `avoid_robots`'s
//! default depends on `profile`.

use super::checker::{Checker, Short};
use crate::file::MotionFile;
use forage_core::scenario::{defaults, Kinematics, MotionParams};

pub(super) fn check(c: &mut Checker, m: Option<&MotionFile>, missionlab: bool) -> MotionParams {
    let md = if missionlab {
        defaults::motion_missionlab()
    } else {
        defaults::motion()
    };
    match m {
        None => md,
        Some(m) => {
            let unicycle = c.choice(
                "motion.kinematics",
                m.kinematics.as_deref(),
                matches!(md.kinematics, Kinematics::Unicycle { .. }),
                &[("holonomic", false), ("unicycle", true)],
            );
            let kinematics = if unicycle {
                match m.max_turn_rate {
                    None => {
                        c.err("motion.kinematics", "kinematics = \"unicycle\" needs `max_turn_rate` (rad/s, > 0), e.g. max_turn_rate = 3.14");
                        md.kinematics
                    }
                    Some(_) => Kinematics::Unicycle {
                        max_turn_rate: c.positive("motion.max_turn_rate", m.max_turn_rate, 1.0),
                    },
                }
            } else {
                if m.max_turn_rate.is_some() {
                    c.err("motion.max_turn_rate", "only applies with kinematics = \"unicycle\"; remove it or set kinematics = \"unicycle\"");
                }
                Kinematics::Holonomic
            };
            let goal_gain = c.non_negative("motion.goal_gain", m.goal_gain, md.goal_gain);
            let avoid_gain = c.non_negative("motion.avoid_gain", m.avoid_gain, md.avoid_gain);
            let sphere_of_influence = c.positive(
                "motion.sphere_of_influence",
                m.sphere_of_influence,
                md.sphere_of_influence,
            );
            let safety_margin = c.non_negative("motion.safety_margin", m.safety_margin, md.safety_margin);
            if safety_margin >= sphere_of_influence {
                let at = if m.safety_margin.is_some() {
                    "motion.safety_margin"
                } else {
                    "motion.sphere_of_influence"
                };
                c.err(
                    at,
                    format!(
                        "safety_margin ({}) must be less than sphere_of_influence ({})",
                        Short(safety_margin),
                        Short(sphere_of_influence)
                    ),
                );
            }
            let wander_gain = c.non_negative("motion.wander_gain", m.wander_gain, md.wander_gain);
            let wander_persistence = c.count(
                "motion.wander_persistence",
                m.wander_persistence,
                md.wander_persistence as usize,
                1,
            );
            let wander_persistence = u32::try_from(wander_persistence).unwrap_or_else(|_| {
                c.err(
                    "motion.wander_persistence",
                    format!("must be at most {}", u32::MAX),
                );
                md.wander_persistence
            });
            MotionParams {
                kinematics,
                goal_gain,
                avoid_gain,
                sphere_of_influence,
                safety_margin,
                wander_gain,
                wander_persistence,
                avoid_robots: m.avoid_robots.unwrap_or(md.avoid_robots),
            }
        }
    }
}
