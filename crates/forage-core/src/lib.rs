//! forage-core: the simulation of multi-robot multi-foraging.
//!
//! Data flows one way: a validated [`scenario::Scenario`] builds a
//! [`world::World`]; [`sim::Simulation::step`] runs events -> sense ->
//! decide -> apply -> move and resolve contacts -> record; [`metrics`] turns
//! the run into a [`metrics::Report`]. This crate does no I/O.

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
pub use scenario::Scenario;
pub use sim::Simulation;
pub use world::BuildError;
