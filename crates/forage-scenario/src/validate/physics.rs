//! `[physics]`: contacts (and whether robots collide), the near test,
//! reach, wall clearance, occlusion and the home base's radius; the
//! defaults depend on `profile`.

use super::checker::{Checker, Short};
use crate::file::PhysicsFile;
use forage_core::scenario::{defaults, Arena, Contacts, NearTest, Physics};

pub(super) fn check(c: &mut Checker, p: Option<&PhysicsFile>, missionlab: bool, arena: &Arena) -> Physics {
    let base = if missionlab {
        defaults::physics_missionlab()
    } else {
        defaults::physics()
    };
    match p {
        None => base,
        Some(p) => {
            let contacts = c.choice(
                "physics.contacts",
                p.contacts.as_deref(),
                base.contacts,
                &[("solid", Contacts::Solid), ("none", Contacts::None)],
            );
            // The profile's robots pass through each other whatever
            // `contacts` says, unless the file asks for collisions.
            let robot_collisions = p.robot_collisions.or(missionlab.then_some(false));
            let contacts = match (contacts, robot_collisions) {
                (_, None) => contacts,
                (Contacts::Solid | Contacts::StaticOnly, Some(true)) => Contacts::Solid,
                (Contacts::Solid | Contacts::StaticOnly, Some(false)) => Contacts::StaticOnly,
                (Contacts::None, Some(false)) => Contacts::None,
                (Contacts::None, Some(true)) => {
                    let how = if p.contacts.is_some() {
                        "contacts = \"none\""
                    } else {
                        "profile = \"missionlab\" (its default contacts = \"none\")"
                    };
                    c.err(
                        "physics.robot_collisions",
                        format!("cannot be true with {how}: nothing collides then; set contacts = \"solid\" or remove robot_collisions"),
                    );
                    Contacts::None
                }
            };
            let near_test = c.choice(
                "physics.near_test",
                p.near_test.as_deref(),
                base.near_test,
                &[("gripper", NearTest::Gripper), ("edge", NearTest::Edge)],
            );
            let reach = c.non_negative("physics.reach", p.reach, base.reach);
            let wall_clearance =
                c.non_negative("physics.wall_clearance", p.wall_clearance, base.wall_clearance);
            if wall_clearance * 2.0 >= arena.width.min(arena.height) {
                c.err(
                    "physics.wall_clearance",
                    format!(
                        "must be less than half the arena's smaller side ({} m), got {wall_clearance:?}",
                        Short(arena.width.min(arena.height) / 2.0)
                    ),
                );
            }
            let base_radius = c.positive("physics.base_radius", p.base_radius, base.base_radius);
            Physics {
                contacts,
                near_test,
                reach,
                wall_clearance,
                occlusion: p.occlusion.unwrap_or(base.occlusion),
                base_radius,
            }
        }
    }
}
