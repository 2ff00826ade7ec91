//! The statistics the reports use: mean, sample standard deviation,
//! Student-t confidence intervals, Welch's two-sample t-test, percentile
//! bootstraps; for paired designs (both arms run on the same seeds) the
//! paired t-test and the Wilcoxon signed-rank test; Holm's correction for
//! many tests; for runs that did not finish (censored times) the paired
//! sign test, Kaplan-Meier medians with confidence intervals and the
//! log-rank test; the bootstrap interval of a curve's argmin; and the fit
//! of the team-performance curve G(N) = aN / (1 + b(N-1) + c(N-1)^2) with a
//! bootstrap interval of its optimum.
//!
//! Everything is computed here (no stats crate; the distributions through
//! the regularised incomplete beta and gamma functions) and checked in the
//! tests against SciPy's values or hand-worked cases.

mod censored;
mod describe;
mod distributions;
mod gn;
mod optimum;
mod paired;

pub use censored::*;
pub use describe::*;
pub use distributions::*;
pub use gn::*;
pub use optimum::*;
pub use paired::*;

/// Asserts that two numbers agree within `tol`.
#[cfg(test)]
pub(crate) fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b}");
}
