//! forage-core: the simulation of multi-robot multi-foraging.
//!
//! Data flows one way: a validated [`scenario::Scenario`] builds a
//! [`mission::Mission`] (the world and the rest of the mission's state);
//! the [`step::Pipeline`] runs events -> sense -> decide -> apply -> move
//! and resolve contacts -> record over it; [`metrics`] turns the run into a
//! [`metrics::Report`]. [`sim::Simulation`] holds a mission, its pipeline
//! and its allocator behind one handle. This crate does no I/O.

pub mod allocation;
pub mod geom;
pub mod grid;
pub mod id;
pub mod metrics;
pub mod mission;
pub mod rng;
pub mod robot;
pub mod scenario;
pub mod sim;
pub mod step;
pub mod text;
pub mod time;
pub mod world;

// The paths the forage command, the Python module, the viewer and the lab
// have always used, kept for them: the modules live in their rooms.
pub use allocation::assignment;
pub use mission::{log, respawn, series};
pub use robot::{contacts, fsa, motion, sensing};

pub use metrics::Report;
pub use mission::Mission;
pub use scenario::Scenario;
pub use sim::Simulation;
pub use step::Pipeline;
pub use world::BuildError;
