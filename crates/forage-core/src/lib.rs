//! forage-core: the simulation of multi-robot multi-foraging.
//!
//! Data flows one way: a validated [`scenario::Scenario`] builds a
//! [`mission::Mission`] (the world and the rest of the mission's state);
//! the [`step::Pipeline`] runs events -> sense -> decide -> apply -> move
//! and resolve contacts -> record over it; [`metrics`] turns the run into a
//! [`metrics::Report`]. [`sim::Simulation`] holds a mission, its pipeline
//! and its allocator behind one handle. This crate does no I/O.

pub mod allocation;
pub mod assignment;
pub mod contacts;
pub mod edit;
pub mod events;
pub mod fsa;
pub mod geom;
pub mod grid;
pub mod id;
pub mod log;
pub mod metrics;
pub mod mission;
pub mod motion;
pub mod respawn;
pub mod rng;
pub mod scenario;
pub mod sensing;
pub mod series;
pub mod sim;
pub mod step;
pub mod text;
pub mod time;
pub mod world;

pub use metrics::Report;
pub use mission::Mission;
pub use scenario::Scenario;
pub use sim::Simulation;
pub use step::Pipeline;
pub use world::BuildError;
