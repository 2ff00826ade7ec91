//! forage-core: the simulation of multi-robot multi-foraging.
//!
//! Data flows one way: a validated [`scenario::Scenario`] builds a
//! [`world::World`]; [`sim::Simulation::step`] runs sense -> decide -> act ->
//! resolve contacts -> record; [`metrics`] turns the run into a report.
//! This crate does no I/O.

pub mod fsa;
pub mod geom;
pub mod scenario;
