//! `[output]`: extra data a run records beyond its report.

use super::checker::Checker;
use crate::file::OutputFile;
use forage_core::scenario::{defaults, Output};

/// `[output]`: `every` (seconds between time-series samples) is at least one step.
pub(super) fn check(c: &mut Checker, o: Option<&OutputFile>, dt: f64) -> Output {
    let Some(every) = o.and_then(|o| o.every) else {
        return defaults::output();
    };
    if !every.is_finite() || every < dt - 1e-12 {
        c.err(
            "output.every",
            format!("must be a number of seconds of at least one step (dt = {dt:?} s), got {every:?}"),
        );
        return Output::default();
    }
    Output { every: Some(every) }
}
