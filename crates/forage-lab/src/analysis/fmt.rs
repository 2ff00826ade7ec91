//! Numbers as a report writes them: p-values, fixed digits, intervals;
//! and the two constants every verdict and interval uses.

use super::stats::Summary;

/// The significance level of every verdict (after Holm's correction).
pub const ALPHA: f64 = 0.05;

/// The confidence level of every interval.
pub const LEVEL: f64 = 0.95;

/// `n` and the noun, plural unless `n` is 1: `1 test`, `3 tests`.
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// The confidence level as a report writes it: `95%`.
pub fn level_pct() -> String {
    // Rounded to a tenth of a percent: 95, not 94.99999999999999.
    format!("{}%", (LEVEL * 1000.0).round() / 10.0)
}

/// A p-value for a report: 4 decimals, or scientific below 1e-4; `—` when
/// there is none.
pub fn pfmt(p: f64) -> String {
    if !p.is_finite() {
        "—".into()
    } else if p < 1e-4 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

/// `x` with `digits` decimals; `—` when it is not a number.
pub fn fixed(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "—".into()
    }
}

/// `x` with one decimal; `—` when it is not a number.
pub fn f1(x: f64) -> String {
    fixed(x, 1)
}

/// A summary's interval, `[lo, hi]` with one decimal; `—` without one.
pub fn ci(s: &Summary) -> String {
    if s.ci_lo.is_finite() {
        format!("[{:.1}, {:.1}]", s.ci_lo, s.ci_hi)
    } else {
        "—".into()
    }
}
