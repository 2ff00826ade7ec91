//! The robot controller as data: a finite-state automaton whose states run
//! behaviours and whose transitions fire on triggers (MissionLab's CDL
//! missions; the dissertation's Figures 4.1-4.5 and Tables 4.4-4.5).

mod compile;
mod dot;
mod library;
mod model;
#[cfg(test)]
mod tests;

pub use compile::{fact, CompiledCondition, CompiledFsa, Facts, Lazy};
pub use library::{builtin, builtin_with, library, library_with, StopRule};
pub use model::{Behaviour, Condition, Fsa, FsaError, Literal, State, Transition, Trigger};
