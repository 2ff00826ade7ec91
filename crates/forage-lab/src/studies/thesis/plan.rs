//! The analysis plan, fixed before the runs in `plan.toml` beside this
//! file: the seeds and their power calculation, the cells, the measures,
//! the tests and their Holm families, the fidelity rule that picks the
//! headline cell, E5's sizes and fit, and the changelog. The plan and the
//! report read their numbers from it; its SHA-256 goes into the manifest
//! and the report.

use crate::engine::plan::sha256_hex;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The plan file's text, as shipped.
pub const TEXT: &str = include_str!("plan.toml");

/// Where the plan lives in the repository (for the report's words).
pub const PATH: &str = "crates/forage-lab/src/studies/thesis/plan.toml";

/// The SHA-256 of [`TEXT`] when its newest changelog entry was written. A
/// test fails when they differ: a change to the plan must be a new version
/// with a changelog entry, and this constant updated with it.
pub const SHA256: &str = "57c0f92179414edc223be8a98f2dc294f6bf300e4ad0b6ed0403eca345fdeddb";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisPlan {
    pub name: String,
    pub version: u32,
    pub seeds: Seeds,
    pub cells: Cells,
    pub measures: Measures,
    pub tests: Tests,
    pub fidelity: Fidelity,
    pub e5: E5Plan,
    pub changelog: Vec<Change>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seeds {
    pub domain: String,
    pub n: u64,
    pub n_e5: u64,
    pub power: Power,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Power {
    pub effect: f64,
    pub power: f64,
    pub family: usize,
    pub pilot: String,
    pub pilot_cv: BTreeMap<String, f64>,
    pub pilot_n: BTreeMap<String, u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cells {
    pub layout: Vec<String>,
    pub sensing: Vec<f64>,
    pub stop: Vec<String>,
    pub claims: Vec<String>,
    pub literal: Literal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Literal {
    pub layout: String,
    pub sensing: f64,
    pub stop: String,
    pub claims: String,
    pub motion: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measures {
    pub time: Vec<String>,
    pub finishing: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tests {
    pub alpha: f64,
    pub finishing: String,
    pub time: String,
    pub headline_family: String,
    pub factor_family: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fidelity {
    pub measures: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct E5Plan {
    pub sizes: Vec<u64>,
    pub quick_sizes: Vec<u64>,
    pub max_time: f64,
    pub claim: u64,
    pub claim_sizes: [u64; 2],
    pub resamples: usize,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Change {
    pub version: u32,
    pub date: String,
    pub change: String,
}

/// The shipped plan. It is part of the program (a test parses it), so a
/// plan that does not parse is a bug of this build, not a user error.
pub fn get() -> &'static AnalysisPlan {
    static PLAN: OnceLock<AnalysisPlan> = OnceLock::new();
    PLAN.get_or_init(|| match toml::from_str(TEXT) {
        Ok(p) => p,
        Err(e) => panic!("{PATH} does not parse (a bug of this build): {e}"),
    })
}

/// The SHA-256 of the shipped plan's text, hex.
pub fn sha256() -> String {
    sha256_hex(TEXT.as_bytes())
}

/// `thesis v1, sha256 0123456789ab`: how the report and the manifest name
/// the plan.
pub fn id() -> String {
    let p = get();
    format!("{} v{}, sha256 {}", p.name, p.version, &sha256()[..12])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fmt::ALPHA;

    #[test]
    fn the_plan_parses_and_every_change_is_in_its_changelog() {
        let p = get();
        assert_eq!(p.tests.alpha, ALPHA, "the plan's alpha is the lab's");
        let newest = p.changelog.iter().map(|c| c.version).max();
        assert_eq!(
            newest,
            Some(p.version),
            "{PATH}: version {} has no [[changelog]] entry",
            p.version
        );
        assert_eq!(
            sha256(),
            SHA256,
            "{PATH} changed: give it a new version with a [[changelog]] entry saying what changed and why, then set plan::SHA256 to the new hash"
        );
        assert!(p.seeds.n >= 1 && p.seeds.n_e5 >= 1);
        assert!(p.e5.sizes.windows(2).all(|w| w[0] < w[1]));
        assert!(p.e5.sizes.contains(&p.e5.claim));
    }

    /// The plan's n is its own power formula on its own pilot numbers.
    #[test]
    fn the_plans_n_follows_from_its_pilot() {
        let p = get();
        let pw = &p.seeds.power;
        // scipy.stats.norm.ppf(1 - 0.05 / 24) = 2.8652602385321346,
        // norm.ppf(0.9) = 1.2815515655446004.
        let z = 2.8652602385321346 + 1.2815515655446004;
        assert_eq!(pw.family, 12);
        assert_eq!((pw.effect, pw.power, p.tests.alpha), (0.05, 0.90, 0.05));
        for (e, cv) in &pw.pilot_cv {
            let n = ((z * cv / pw.effect).powi(2) / (3.0 / std::f64::consts::PI)).ceil() as u64;
            assert_eq!(Some(&n), pw.pilot_n.get(e), "{e}");
        }
        assert_eq!(pw.pilot_n.values().max(), Some(&p.seeds.n));
    }
}
