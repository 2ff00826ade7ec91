//! The analysis toolkit every study uses: the statistics ([`stats`]), the
//! one policy for comparing two arms run on common seeds ([`paired`]),
//! numbers as reports write them ([`fmt`]) and charts ([`plot`]). It knows
//! no study and reads no results folder.

pub mod fmt;
pub mod paired;
pub mod plot;
pub mod stats;
