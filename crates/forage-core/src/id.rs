//! Typed ids: a robot, a puck, a home and a puck kind are each numbered
//! from 0 in their own set, and a newtype per set keeps one from being
//! passed where another is meant (a robot id as a puck id compiles with
//! bare integers, and indexes the wrong array). Stored as `u32` (scenarios
//! are far below 2^32 items; the grids hold ids as u32 too), indexed with
//! [`RobotId::index`] and friends.

use std::fmt;

macro_rules! id {
    ($(#[$doc:meta])* $name:ident, $what:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The id of the item at `index` of its set.
            #[inline]
            pub fn new(index: usize) -> $name {
                debug_assert!(index <= u32::MAX as usize, concat!($what, " index out of range"));
                $name(index as u32)
            }

            /// Its index in its set (e.g. `world.robots[id.index()]`).
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl From<$name> for usize {
            #[inline]
            fn from(id: $name) -> usize {
                id.index()
            }
        }

        impl fmt::Display for $name {
            /// Its number, as reports and messages print it ("robot 3").
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

id!(
    /// A robot: its index in `World::robots`.
    RobotId,
    "robot"
);
id!(
    /// A puck: its index in `World::pucks` (a respawned puck is a new one).
    PuckId,
    "puck"
);
id!(
    /// A home: its index in `World::homes`.
    HomeId,
    "home"
);
id!(
    /// A puck kind: its index in `World::kinds` (`[[kinds]]` order).
    KindId,
    "kind"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_their_index_and_print_as_numbers() {
        for i in [0usize, 1, 41, u32::MAX as usize] {
            assert_eq!(RobotId::new(i).index(), i);
            assert_eq!(usize::from(PuckId::new(i)), i);
            assert_eq!(HomeId::new(i).to_string(), i.to_string());
        }
        assert!(KindId::new(1) < KindId::new(2));
    }
}
