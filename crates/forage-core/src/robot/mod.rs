//! A robot's own machinery, one step at a time: what it perceives
//! (`sensing`), its controller (`fsa/`), how it moves (`motion`: motor
//! schemas and the drive) and how its body meets walls, obstacles and other
//! robots (`contacts`). The robot's state lives in the world
//! ([`crate::world::Robot`]).

pub mod contacts;
pub mod fsa;
pub mod motion;
pub mod sensing;
