//! Typed ids: a robot, a puck, a home, a puck kind and an obstacle are each
//! numbered from 0 in their own set, and a newtype per set keeps one from
//! being passed where another is meant (a robot id as a puck id compiles
//! with bare integers, and indexes the wrong array). Stored as `u32`
//! (scenarios are far below 2^32 items; the grids hold ids as u32 too).
//!
//! The world's sets are [`IdVec`]s, indexed by their own id type only:
//! `world.pucks[puck]` takes a [`PuckId`], and a [`RobotId`] there does not
//! compile:
//!
//! ```compile_fail
//! use forage_core::id::{IdVec, PuckId, RobotId};
//! let pucks: IdVec<PuckId, f64> = IdVec::from(vec![0.5]);
//! let _ = pucks[RobotId(0)];
//! ```
//!
//! and neither does an allocator that answers a robot where a puck is
//! asked for:
//!
//! ```compile_fail
//! use forage_core::allocation::{Allocator, Candidate, Chooser, Memory};
//! use forage_core::id::PuckId;
//! use forage_core::rng::RobotRng;
//! struct Me;
//! impl Allocator for Me {
//!     fn choose(&self, robot: &Chooser, _: &mut Memory, _: &[Candidate], _: &mut RobotRng) -> Option<PuckId> {
//!         Some(robot.id)
//!     }
//! }
//! ```

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Index, IndexMut, RangeFrom};

/// What every id type is: a number in its own set. Implemented by the
/// typed ids and by `usize` (for containers of untyped items, such as a
/// [`crate::grid::Grid`] in a test).
pub trait Id: Copy + Eq + Ord + fmt::Debug {
    /// The id of the item at `index` of its set.
    fn new(index: usize) -> Self;
    /// Its index in its set.
    fn index(self) -> usize;
}

impl Id for usize {
    #[inline]
    fn new(index: usize) -> usize {
        index
    }
    #[inline]
    fn index(self) -> usize {
        self
    }
}

macro_rules! id {
    ($(#[$doc:meta])* $name:ident, $what:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, serde::Serialize)]
        #[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
        pub struct $name(pub u32);

        impl $name {
            /// The id of the item at `index` of its set.
            #[inline]
            pub fn new(index: usize) -> $name {
                debug_assert!(index <= u32::MAX as usize, concat!($what, " index out of range"));
                $name(index as u32)
            }

            /// The id a user typed as a number: past any id there can be
            /// it names none (`u32::MAX`, which a check refuses) rather
            /// than wrapping round to a small one.
            #[inline]
            pub fn saturating(n: u64) -> $name {
                $name(u32::try_from(n).unwrap_or(u32::MAX))
            }

            /// Its index in its set (e.g. `world.robots.as_slice()[id.index()]`).
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl Id for $name {
            #[inline]
            fn new(index: usize) -> $name {
                $name::new(index)
            }
            #[inline]
            fn index(self) -> usize {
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
id!(
    /// An obstacle: its index in `World::obstacles` (the scenario's, tile
    /// by tile, then those events added).
    ObstacleId,
    "obstacle"
);

/// A set of items numbered by their own id type `I`: a `Vec` that is
/// indexed by `I` and by nothing else (see the module doc). Pushing gives
/// the new item's id; iterating goes in id order.
#[derive(Clone, PartialEq)]
pub struct IdVec<I, T> {
    items: Vec<T>,
    id: PhantomData<fn(I) -> I>,
}

impl<I: Id, T> IdVec<I, T> {
    pub fn new() -> IdVec<I, T> {
        IdVec::from(Vec::new())
    }

    pub fn with_capacity(n: usize) -> IdVec<I, T> {
        IdVec::from(Vec::with_capacity(n))
    }

    /// Reserves room for `n` more items, or fails (instead of aborting)
    /// when the memory cannot be had: a world built with `--allow-large`
    /// may ask for more than the machine has.
    pub fn try_reserve_exact(&mut self, n: usize) -> Result<(), std::collections::TryReserveError> {
        self.items.try_reserve_exact(n)
    }

    /// `n` items made by `f` from their ids.
    pub fn from_fn(n: usize, f: impl FnMut(I) -> T) -> IdVec<I, T> {
        IdVec::from((0..n).map(I::new).map(f).collect::<Vec<T>>())
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The id the next pushed item gets.
    #[inline]
    pub fn next_id(&self) -> I {
        I::new(self.items.len())
    }

    /// Adds `item`; returns its id.
    pub fn push(&mut self, item: T) -> I {
        let id = self.next_id();
        self.items.push(item);
        id
    }

    #[inline]
    pub fn get(&self, id: I) -> Option<&T> {
        self.items.get(id.index())
    }

    #[inline]
    pub fn get_mut(&mut self, id: I) -> Option<&mut T> {
        self.items.get_mut(id.index())
    }

    /// Every id, in order.
    pub fn ids(&self) -> impl DoubleEndedIterator<Item = I> + ExactSizeIterator + Clone {
        (0..self.items.len()).map(I::new)
    }

    #[inline]
    pub fn iter(&self) -> std::slice::Iter<'_, T> {
        self.items.iter()
    }

    #[inline]
    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, T> {
        self.items.iter_mut()
    }

    /// Every item with its id, in id order.
    pub fn iter_ids(&self) -> impl DoubleEndedIterator<Item = (I, &T)> + ExactSizeIterator + Clone {
        self.items.iter().enumerate().map(|(i, t)| (I::new(i), t))
    }

    pub fn last(&self) -> Option<&T> {
        self.items.last()
    }

    /// The items as a plain slice, by position (for code that walks them
    /// in chunks, or hands them to a routine over untyped items).
    #[inline]
    pub fn as_slice(&self) -> &[T] {
        &self.items
    }

    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.items
    }

    pub fn clear(&mut self) {
        self.items.clear()
    }

    /// Grows or shrinks to `n` items, new ones made by `f`.
    pub fn resize_with(&mut self, n: usize, f: impl FnMut() -> T) {
        self.items.resize_with(n, f)
    }

    pub fn to_vec(&self) -> Vec<T>
    where
        T: Clone,
    {
        self.items.clone()
    }

    pub fn into_vec(self) -> Vec<T> {
        self.items
    }
}

impl<I: Id, T: Clone> IdVec<I, T> {
    /// Grows or shrinks to `n` items, new ones copies of `value`.
    pub fn resize(&mut self, n: usize, value: T) {
        self.items.resize(n, value)
    }
}

impl<I: Id, T> Default for IdVec<I, T> {
    fn default() -> IdVec<I, T> {
        IdVec::new()
    }
}

impl<I, T: fmt::Debug> fmt::Debug for IdVec<I, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.items.fmt(f)
    }
}

impl<I, T> From<Vec<T>> for IdVec<I, T> {
    /// The items of `items`, numbered in order.
    fn from(items: Vec<T>) -> IdVec<I, T> {
        IdVec {
            items,
            id: PhantomData,
        }
    }
}

impl<I: Id, T> FromIterator<T> for IdVec<I, T> {
    fn from_iter<It: IntoIterator<Item = T>>(it: It) -> IdVec<I, T> {
        IdVec::from(it.into_iter().collect::<Vec<T>>())
    }
}

impl<I: Id, T> Extend<T> for IdVec<I, T> {
    fn extend<It: IntoIterator<Item = T>>(&mut self, it: It) {
        self.items.extend(it)
    }
}

impl<I: Id, T> Index<I> for IdVec<I, T> {
    type Output = T;
    #[inline]
    fn index(&self, id: I) -> &T {
        &self.items[id.index()]
    }
}

impl<I: Id, T> Index<RangeFrom<I>> for IdVec<I, T> {
    type Output = [T];
    /// The items from an id on (those added since it was the next id).
    #[inline]
    fn index(&self, from: RangeFrom<I>) -> &[T] {
        &self.items[from.start.index()..]
    }
}

impl<I: Id, T> IndexMut<I> for IdVec<I, T> {
    #[inline]
    fn index_mut(&mut self, id: I) -> &mut T {
        &mut self.items[id.index()]
    }
}

impl<'a, I, T> IntoIterator for &'a IdVec<I, T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

impl<'a, I, T> IntoIterator for &'a mut IdVec<I, T> {
    type Item = &'a mut T;
    type IntoIter = std::slice::IterMut<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter_mut()
    }
}

impl<I, T> IntoIterator for IdVec<I, T> {
    type Item = T;
    type IntoIter = std::vec::IntoIter<T>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.into_iter()
    }
}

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

    #[test]
    fn an_id_vec_numbers_its_items_in_order() {
        let mut v: IdVec<PuckId, &str> = IdVec::new();
        assert_eq!(v.push("a"), PuckId(0));
        assert_eq!(v.push("b"), PuckId(1));
        assert_eq!(v[PuckId(1)], "b");
        v[PuckId(0)] = "c";
        assert_eq!(v.get(PuckId(2)), None);
        assert_eq!(v.ids().collect::<Vec<_>>(), [PuckId(0), PuckId(1)]);
        assert_eq!(
            v.iter_ids().map(|(i, s)| (i.0, *s)).collect::<Vec<_>>(),
            [(0, "c"), (1, "b")]
        );
        assert_eq!(v[PuckId(1)..], ["b"]);
    }

    /// Ids serialise as their bare numbers: reports and frames that held
    /// `usize` ids read the same.
    #[test]
    fn ids_serialise_as_numbers() {
        assert_eq!(serde_json::to_string(&RobotId(7)).unwrap(), "7");
        assert_eq!(serde_json::to_string(&Some(HomeId(2))).unwrap(), "2");
    }
}
