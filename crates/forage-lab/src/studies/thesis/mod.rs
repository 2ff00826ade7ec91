//! The dissertation's chapter 4 (E1-E5) as a plan, and the report that
//! sets our statistics beside its single runs.
//!
//! The plan runs every experiment over the factors the dissertation does
//! not state ([`cells`]), both teams of an experiment on common seeds. The
//! analysis compares the teams of E1-E4 ([`teams`]) and fits E5's curve
//! ([`e5`]) in every cell, all the tests of the report gathered under one
//! Holm correction ([`family`]) on the verdict rules of [`verdict`];
//! [`scale`] sets our seconds beside the dissertation's; [`render`]
//! writes the report.

pub mod cells;
pub mod e5;
pub mod family;
pub mod published;
pub mod render;
pub mod scale;
pub mod teams;
pub mod verdict;

pub use cells::{Cell, Labelled, MAIN};
pub use family::{Family, Judged};
pub use published::{Published, PUBLISHED, PUBLISHED_E5};
pub use render::Finding;
pub use verdict::Verdict;

use super::{Experiment, Rendered, Settings, Study};
use crate::analysis::stats::Obs;
use crate::engine::data::{self, Data};
use crate::engine::plan::Plan;
use crate::engine::results::Manifest;
use crate::LabError;
use cells::{cell_params, cells, group, FACTORS};
use std::path::Path;

/// The thesis study.
pub struct Thesis;

impl Study for Thesis {
    const NAME: &'static str = "thesis";
    type Options = Options;
    type Analysis = Report;

    fn plan(o: &Options) -> Result<Plan, LabError> {
        plan(*o)
    }

    fn analyse(dir: &Path) -> Result<Report, LabError> {
        analyse(dir)
    }

    fn render(dir: &Path, r: &Report) -> Result<Rendered, LabError> {
        let (markdown, findings) = render::report(dir, r)?;
        Ok(Rendered {
            markdown,
            terminal: findings
                .iter()
                .map(|f| format!("{}: {} ({})\n", f.claim, f.verdict.plain(), f.evidence))
                .collect(),
        })
    }
}

impl Experiment for Thesis {
    fn options(s: &Settings) -> Result<Options, LabError> {
        Ok(Options {
            reps: s.reps.unwrap_or(DEFAULT_REPS),
            quick: s.quick,
        })
    }
}

/// Options of `forage experiment thesis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Seeds per configuration.
    pub reps: u64,
    /// A shrunken configuration for tests: `max_time = 300` s everywhere,
    /// two factor cells only (the reproduction's and its clustered twin)
    /// and E5 team sizes 1, 3 and 6 only.
    pub quick: bool,
}

/// Seeds per configuration by default. At 200 one verdict of the summary
/// (E1 on Total) still flipped between 100 and 200 seeds; at 400 none of
/// the summary's flips between 200 and 400 (the report's stability check
/// measures it on every run, and verdicts that flip are shown as unstable).
pub const DEFAULT_REPS: u64 = 400;

impl Default for Options {
    fn default() -> Options {
        Options {
            reps: DEFAULT_REPS,
            quick: false,
        }
    }
}

/// E5's team sizes: 1-16 (the dissertation's 3-8, extended both ways).
pub fn e5_sizes(quick: bool) -> Vec<u64> {
    if quick {
        vec![1, 3, 6]
    } else {
        (1..=16).collect()
    }
}

/// E5's time limit: long enough that one robot finishes 54 pucks.
pub const E5_MAX_TIME: f64 = 12000.0;

/// The plan of `forage experiment thesis`.
pub fn plan(opts: Options) -> Result<Plan, LabError> {
    if opts.reps == 0 {
        return Err(LabError::new("--reps must be at least 1"));
    }
    let mut set: Vec<(String, toml::Value)> = Vec::new();
    if opts.quick {
        set.push(("max_time".into(), toml::Value::Float(300.0)));
    }
    let mut groups = Vec::new();
    for cell in cells(opts.quick) {
        let cl = cell.labels();
        for p in &PUBLISHED {
            let e = p.id.to_lowercase();
            for team in ["homogeneous", "heterogeneous"] {
                let scenario = format!("{e}-{team}");
                let mut labels: Vec<(&str, &str)> = vec![("experiment", p.id), ("team", team)];
                labels.extend(cl.iter().map(|(k, v)| (*k, v.as_str())));
                groups.push(group(&scenario, &labels, cell_params(&scenario, &cell)?, &set)?);
            }
        }
    }
    // E5 in every cell too: its verdict gets a factor table like E1-E4's.
    let mut e5_set = set.clone();
    if !opts.quick {
        e5_set.push(("max_time".into(), toml::Value::Float(E5_MAX_TIME)));
    }
    for cell in cells(opts.quick) {
        let cl = cell.labels();
        for n in e5_sizes(opts.quick) {
            let mut labels: Vec<(&str, &str)> = vec![("experiment", "E5"), ("team", "homogeneous")];
            labels.extend(cl.iter().map(|(k, v)| (*k, v.as_str())));
            let mut params = vec![("robots.count".to_string(), toml::Value::Integer(n as i64))];
            params.extend(cell_params("e5-team-6", &cell)?);
            groups.push(group("e5-team-6", &labels, params, &e5_set)?);
        }
    }
    let reps: Vec<u64> = (1..=opts.reps).collect();
    let mut label_columns = vec!["experiment".to_string(), "team".to_string()];
    label_columns.extend(FACTORS.iter().map(|s| s.to_string()));
    let plan = Plan {
        kind: Thesis::NAME.to_string(),
        name: "thesis".into(),
        description: "the dissertation's chapter 4: E1-E5 over the unstated factors".into(),
        source: format!(
            "forage experiment thesis --reps {}{}",
            opts.reps,
            if opts.quick { " --quick" } else { "" }
        ),
        label_columns,
        param_columns: vec!["robots.count".into()],
        groups,
        runs: Vec::new(),
    };
    // Common random numbers: every run of an experiment with replicate r
    // gets the same seed, whatever its team, cell or team size, so both
    // teams forage the same puck layouts from the same start poses.
    Ok(plan.expand_common(&reps, |g| {
        let e = g
            .labels
            .iter()
            .find(|(k, _)| k == "experiment")
            .map_or("", |(_, v)| v.as_str());
        format!("thesis;{e}")
    }))
}

/// `col` of each row as a possibly censored observation, by replicate:
/// a run that did not deliver every puck did not finish (its `finished`
/// column); its completion time is censored at its end time.
pub fn obs(data: &Data, rows: &[&Vec<String>], col: &str) -> Vec<(u64, Obs)> {
    let (Some(c), Some(rep)) = (data.runs.col(col), data.runs.col("rep")) else {
        return Vec::new();
    };
    rows.iter()
        .filter_map(|r| {
            let (time, finished) = if col == "completion_time_s" {
                let done = data::completion(&data.runs, r)?;
                (done.time, done.finished)
            } else {
                (r[c].parse().ok()?, data::finished(&data.runs, r)?)
            };
            Some((r[rep].parse().ok()?, Obs { time, finished }))
        })
        .collect()
}

/// Every test of the report on replicates 1..=`reps` (all of them: None).
fn family(data: &Data, reps: Option<u64>) -> Family {
    Family::new(teams::analyse(data, reps), e5::analyse(data, reps))
}

/// Everything the report shows, as numbers.
pub struct Report {
    pub manifest: Option<Manifest>,
    /// Rows of `runs.csv`.
    pub runs: usize,
    /// Every test at all the seeds and at the first half of them.
    pub judged: Judged,
    /// With more than 200 seeds, the same tests on the first 100 and the
    /// first 200 (the 200 ones are `judged.half` when that is 200 seeds).
    pub at_100: Option<Family>,
    at_200: Option<Family>,
    pub time_scale: scale::TimeScale,
}

impl Report {
    /// The tests on the first 200 seeds, when there are more than 200.
    pub fn at_200(&self) -> Option<&Family> {
        match (&self.at_200, self.judged.half_reps == 200) {
            (Some(f), _) => Some(f),
            (None, true) => self.judged.half.as_ref(),
            (None, false) => None,
        }
    }
}

/// Every test of a thesis folder's report.
pub fn analyse(dir: &Path) -> Result<Report, LabError> {
    let data = Data::read(dir)?;
    let manifest = Manifest::read(dir).ok();
    let max_rep = data.max_rep();
    // Every test of the report, at all seeds and at the first half (the
    // stability rule), each with Holm's correction across the report.
    let half_reps = max_rep / 2;
    let (full, half) = rayon::join(
        || family(&data, None),
        || (half_reps >= 2).then(|| family(&data, Some(half_reps))),
    );
    let judged = Judged {
        full,
        half,
        max_rep,
        half_reps,
    };
    // The issue's own check, 100 against 200 seeds, when the report has
    // more than 200 (at exactly 200 it is the rule's check).
    let (at_100, at_200) = if max_rep > 200 {
        (
            Some(family(&data, Some(100))),
            (half_reps != 200).then(|| family(&data, Some(200))),
        )
    } else {
        (None, None)
    };
    Ok(Report {
        manifest,
        runs: data.runs.rows.len(),
        time_scale: scale::time_scale(&judged.full),
        judged,
        at_100,
        at_200,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_runs_e5_in_every_cell_on_common_seeds() {
        let p = plan(Options { reps: 2, quick: true }).unwrap();
        let cells = cells(true).len();
        assert_eq!(p.groups.len(), cells * (8 + e5_sizes(true).len()));
        let e5: Vec<_> = p
            .runs
            .iter()
            .filter(|r| {
                p.groups[r.group]
                    .labels
                    .iter()
                    .any(|(k, v)| k == "experiment" && v == "E5")
            })
            .collect();
        assert_eq!(e5.len(), cells * 3 * 2);
        let seeds: std::collections::BTreeSet<(u64, u64)> = e5.iter().map(|r| (r.rep, r.seed)).collect();
        assert_eq!(seeds.len(), 2, "one seed per replicate");
    }
}
