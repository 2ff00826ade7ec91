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
pub mod fidelity;
pub mod plan;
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
use crate::analysis::paired::Obs;
use crate::engine::data::{self, Data};
use crate::engine::plan::{Group, Plan};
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
            reps: s.reps,
            quick: s.quick,
        })
    }

    fn describe(o: &Options, _plan: &Plan) -> Result<String, LabError> {
        describe(*o)
    }

    fn warnings(o: &Options) -> Vec<String> {
        let (n, _) = o.seeds();
        let mut w: Vec<String> = too_few_seeds(n, cells(o.quick).len()).into_iter().collect();
        let planned = plan::get().seeds.n;
        if n < planned {
            w.push(format!(
                "{n} seeds per set is fewer than the analysis plan's {planned} (its power calculation: {} % of Total at {} % power); the report says so",
                100.0 * plan::get().seeds.power.effect,
                100.0 * plan::get().seeds.power.power
            ));
        }
        w
    }
}

/// Options of `forage experiment thesis`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Seeds per set (the plan runs two disjoint sets); None: the plan's
    /// (`seeds.n` for E1-E4, `seeds.n_e5` for E5).
    pub reps: Option<u64>,
    /// A shrunken configuration for tests: `max_time = 300` s everywhere,
    /// two cells only (the pilot's and the MissionLab-literal one) and the
    /// plan's quick E5 team sizes.
    pub quick: bool,
}

impl Options {
    /// Seeds per set of E1-E4 and of E5.
    pub fn seeds(&self) -> (u64, u64) {
        let s = &plan::get().seeds;
        self.reps.map_or((s.n, s.n_e5), |r| (r, r))
    }
}

/// E5's team sizes (the plan's `e5.sizes`; quick: `e5.quick_sizes`),
/// shared with `forage experiment strategies`.
pub fn e5_sizes(quick: bool) -> Vec<u64> {
    let e5 = &plan::get().e5;
    if quick {
        e5.quick_sizes.clone()
    } else {
        e5.sizes.clone()
    }
}

/// E5's time limit (the plan's `e5.max_time`): one robot must be able to
/// deliver all 54 pucks.
pub fn e5_max_time() -> f64 {
    plan::get().e5.max_time
}

/// The plan of `forage experiment thesis`: E1-E4 on replicates 1..2n and
/// E5 on 1..2n_e5, in every cell of the analysis plan.
pub fn plan(opts: Options) -> Result<Plan, LabError> {
    let (n, n_e5) = opts.seeds();
    if n == 0 {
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
        e5_set.push(("max_time".into(), toml::Value::Float(e5_max_time())));
    }
    let mut e5_groups = Vec::new();
    for cell in cells(opts.quick) {
        let cl = cell.labels();
        for n in e5_sizes(opts.quick) {
            let mut labels: Vec<(&str, &str)> = vec![("experiment", "E5"), ("team", "homogeneous")];
            labels.extend(cl.iter().map(|(k, v)| (*k, v.as_str())));
            let mut params = vec![("robots.count".to_string(), toml::Value::Integer(n as i64))];
            params.extend(cell_params("e5-team-6", &cell)?);
            e5_groups.push(group("e5-team-6", &labels, params, &e5_set)?);
        }
    }
    let mut label_columns = vec!["experiment".to_string(), "team".to_string()];
    label_columns.extend(FACTORS.iter().map(|s| s.to_string()));
    let shell = |groups: Vec<Group>| Plan {
        kind: Thesis::NAME.to_string(),
        name: "thesis".into(),
        description: "the dissertation's chapter 4: E1-E5 over the unstated factors".into(),
        source: format!(
            "forage experiment thesis{}{}",
            opts.reps.map_or(String::new(), |r| format!(" --reps {r}")),
            if opts.quick { " --quick" } else { "" }
        ),
        label_columns: label_columns.clone(),
        param_columns: vec!["robots.count".into()],
        groups,
        runs: Vec::new(),
        analysis_plan: Some(plan::id()),
    };
    // Common random numbers: every run of an experiment with replicate r
    // gets the same seed, whatever its team, cell or team size, so both
    // teams forage the same puck layouts from the same start poses.
    let domain = &plan::get().seeds.domain;
    let block = |g: &Group| {
        let e = g
            .labels
            .iter()
            .find(|(k, _)| k == "experiment")
            .map_or("", |(_, v)| v.as_str());
        format!("{domain};{e}")
    };
    let teams = shell(groups).expand_common(&(1..=2 * n).collect::<Vec<_>>(), block);
    let e5 = shell(e5_groups).expand_common(&(1..=2 * n_e5).collect::<Vec<_>>(), block);
    let mut all = teams;
    let offset = all.groups.len();
    all.groups.extend(e5.groups);
    all.runs.extend(e5.runs.into_iter().map(|mut r| {
        r.group += offset;
        r
    }));
    Ok(all)
}

/// What the plan can resolve at `n` seeds per set: the smallest two-sided
/// p an exact paired test (Wilcoxon's signed-rank, McNemar's) can give on
/// n pairs is 2 / 2^n; Holm's first step multiplies the smallest p by the
/// family's size. None when a verdict is possible in both families, else
/// the sentence that says why not.
pub fn too_few_seeds(n: u64, cells: usize) -> Option<String> {
    let alpha = plan::get().tests.alpha;
    let headline = plan::get().seeds.power.family as f64;
    // Per cell and experiment: one finishing test and two time tests.
    let factor = (cells * PUBLISHED.len() * 3) as f64;
    let smallest = 2.0 * 0.5f64.powi(n.min(1000) as i32);
    let (h, f) = (smallest * headline, smallest * factor);
    if h >= alpha {
        Some(format!(
            "{n} seeds per set cannot resolve any verdict: the smallest exact p on {n} pairs is 2/2^{n} = {smallest:.3}, times the headline family's {headline} tests = {h:.3} >= {alpha}; every verdict will be \"not resolved\" (the plan's {} seeds per set)",
            plan::get().seeds.n
        ))
    } else if f >= alpha {
        Some(format!(
            "{n} seeds per set cannot resolve any verdict of the factor tables: the smallest exact p on {n} pairs is 2/2^{n} = {smallest:.2e}, times their {factor} tests = {f:.3} >= {alpha} (the headline's {headline} tests can be resolved; the plan's {} seeds per set)",
            plan::get().seeds.n
        ))
    } else {
        None
    }
}

/// `--dry-run`: the plan in words (cells, runs, a time estimate).
pub fn describe(opts: Options) -> Result<String, LabError> {
    use std::fmt::Write as _;
    let p = plan(opts)?;
    let (n, n_e5) = opts.seeds();
    let cells = cells(opts.quick);
    let mut s = String::new();
    let _ = writeln!(s, "analysis plan {} ({})", plan::id(), plan::PATH);
    let _ = writeln!(
        s,
        "seeds: E1-E4 {n} per set, E5 {n_e5} per set; two disjoint sets (1-{n} and {}-{}; E5 1-{n_e5} and {}-{}), a verdict stands only when both give it",
        n + 1,
        2 * n,
        n_e5 + 1,
        2 * n_e5
    );
    let _ = writeln!(s, "cells ({}):", cells.len());
    for c in &cells {
        let l: Vec<String> = c.labels().iter().map(|(k, v)| format!("{k}={v}")).collect();
        let _ = writeln!(s, "  {}", l.join(", "));
    }
    let e5: usize = p
        .runs
        .iter()
        .filter(|r| p.groups[r.group].scenario == "e5-team-6")
        .count();
    let _ = writeln!(
        s,
        "runs: {} ({} E1-E4, {} E5 at team sizes {:?})",
        p.runs.len(),
        p.runs.len() - e5,
        e5,
        e5_sizes(opts.quick)
    );
    let estimate = estimate_s(&p);
    let _ = writeln!(
        s,
        "estimated time: about {:.0} min on 2 cores (a release build; the analysis adds under a minute)",
        (estimate / 60.0).ceil()
    );
    if let Some(w) = too_few_seeds(n, cells.len()) {
        let _ = writeln!(s, "warning: {w}");
    }
    Ok(s)
}

/// A rough wall-clock estimate of a plan on two cores, seconds: each run
/// costs its robots times its expected simulated steps at a measured rate.
fn estimate_s(p: &Plan) -> f64 {
    // Measured: forage 0.1.0's default thesis run (400 seeds, 2.7e9
    // robot-steps) took 660 s on two cores with a release build, 2.4e-7 s
    // per robot-step. Robot-steps per run from the plan's pilot: E1-E4
    // 5 000 (E1) to 20 000 (E4), 10 800 on average; E5 about 10 000 for
    // one robot, growing by about 1 300 per robot.
    const PER_ROBOT_STEP_S: f64 = 2.4e-7;
    p.runs
        .iter()
        .map(|r| {
            let g = &p.groups[r.group];
            let robots = g
                .params
                .iter()
                .find(|(k, _)| k == "robots.count")
                .and_then(|(_, v)| v.as_integer())
                .map_or(0.0, |n| n as f64);
            let steps_robots = if robots > 0.0 {
                // E5: robot-steps grow from ~10 000 (1 robot) by ~1 300 per robot.
                10_000.0 + 1_300.0 * (robots - 1.0)
            } else {
                10_800.0
            };
            steps_robots * PER_ROBOT_STEP_S
        })
        .sum()
}

/// `col` of each row as a possibly censored observation, by replicate:
/// a run that did not deliver every puck did not finish (its `finished`
/// column); its completion time is censored at its end time.
pub fn obs(data: &Data, rows: &[&Vec<String>], col: &str) -> Vec<Obs> {
    rows.iter()
        .filter_map(|r| data::obs(&data.runs, r, col))
        .collect()
}

/// Every test of one seed set, the headline the cell with `headline`'s labels.
fn family(
    data: &Data,
    reps: (u64, u64),
    e5_reps: (u64, u64),
    headline: &[(String, String)],
    bar: &indicatif::ProgressBar,
) -> Family {
    let (teams, e5) = rayon::join(
        || {
            let t = teams::analyse(data, Some(reps));
            bar.inc(1);
            t
        },
        || e5::analyse_with(data, Some(e5_reps), &|| bar.inc(1)),
    );
    Family::new(teams, e5, headline)
}

/// Everything the report shows, as numbers.
pub struct Report {
    pub manifest: Option<Manifest>,
    /// Rows of `runs.csv`.
    pub runs: usize,
    /// Every test on both seed sets.
    pub judged: Judged,
    /// Every cell by fidelity on set A, most faithful first.
    pub fidelity: Vec<fidelity::CellFit>,
    /// The headline cell's labels (the most faithful).
    pub headline: Vec<(String, String)>,
    pub time_scale: scale::TimeScale,
    /// Whether too few seeds can resolve any verdict: the warning.
    pub too_few: Option<String>,
}

/// The two disjoint replicate sets of a folder whose largest replicate is
/// `max`: 1..n and n+1..2n with n = max / 2 (set B None below 2).
fn sets(max: u64) -> ((u64, u64), Option<(u64, u64)>) {
    let n = max / 2;
    if n == 0 {
        ((1, max.max(1)), None)
    } else {
        ((1, n), Some((n + 1, 2 * n)))
    }
}

/// Every test of a thesis folder's report.
pub fn analyse(dir: &Path) -> Result<Report, LabError> {
    // Steps: reading, fidelity, then per seed set the E1-E4 tests and one
    // E5 step per cell.
    let bar = crate::engine::exec::analysis_bar(2 + 2 * (1 + cells(false).len()), "analysing");
    let (data, manifest) = rayon::join(|| Data::read(dir), || Manifest::read(dir).ok());
    let data = data?;
    bar.inc(1);
    let max_of = |e5: bool| {
        let (Some(rep), Some(ex)) = (data.runs.col("rep"), data.runs.col("experiment")) else {
            return 0;
        };
        data.runs
            .rows
            .iter()
            .filter(|r| (r[ex] == "E5") == e5)
            .filter_map(|r| r[rep].parse::<u64>().ok())
            .max()
            .unwrap_or(0)
    };
    let (a, b) = sets(max_of(false));
    let (a5, b5) = sets(max_of(true));
    // The headline cell: the most faithful on set A (the rule fixed in the
    // plan), before any verdict is computed.
    let ranking = fidelity::rank(&data, Some(a));
    bar.inc(1);
    let headline = ranking.first().map(|c| c.labels.clone()).unwrap_or_default();
    let (full, half) = rayon::join(
        || family(&data, a, a5, &headline, &bar),
        || b.map(|b| family(&data, b, b5.unwrap_or(a5), &headline, &bar)),
    );
    bar.finish_and_clear();
    let n_cells = full.teams.iter().map(|e| e.cells.len()).max().unwrap_or(0);
    let judged = Judged {
        full,
        half,
        a_reps: a,
        b_reps: b,
        a_e5: a5,
        b_e5: b5,
    };
    Ok(Report {
        manifest,
        runs: data.runs.rows.len(),
        time_scale: scale::time_scale(&judged.full, &headline),
        too_few: too_few_seeds(a.1 - a.0 + 1, n_cells),
        judged,
        fidelity: ranking,
        headline,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_runs_two_disjoint_seed_sets_in_every_cell_on_common_seeds() {
        let p = plan(Options {
            reps: Some(2),
            quick: true,
        })
        .unwrap();
        let cells = cells(true).len();
        assert_eq!(p.groups.len(), cells * (8 + e5_sizes(true).len()));
        assert_eq!(p.analysis_plan, Some(plan::id()));
        let is_e5 = |r: &&crate::engine::plan::Run| {
            p.groups[r.group]
                .labels
                .iter()
                .any(|(k, v)| k == "experiment" && v == "E5")
        };
        let e5: Vec<_> = p.runs.iter().filter(is_e5).collect();
        // Two sets of 2 seeds: replicates 1-4.
        assert_eq!(e5.len(), cells * 3 * 4);
        let seeds: std::collections::BTreeSet<(u64, u64)> = e5.iter().map(|r| (r.rep, r.seed)).collect();
        assert_eq!(seeds.len(), 4, "one seed per replicate");
        assert_eq!(seeds.iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 2, 3, 4]);
        // The default plan: the analysis plan's seeds per set.
        let o = Options::default();
        assert_eq!(o.seeds(), (plan::get().seeds.n, plan::get().seeds.n_e5));
    }

    /// The smallest exact p on n pairs is 2 / 2^n: at 4 seeds (0.125) no
    /// verdict of the 12-test headline family can reach 0.05; at 10 (0.00195
    /// x 12 = 0.023) it can, while the factor family (17 cells x 12 = 204
    /// tests: 0.40) cannot; at 14 both can (1.2e-4 x 204 = 0.025).
    #[test]
    fn too_few_seeds_is_said_with_the_reason() {
        let w = too_few_seeds(4, 17).unwrap();
        assert!(
            w.contains("cannot resolve any verdict") && w.contains("2/2^4 = 0.125"),
            "{w}"
        );
        let w = too_few_seeds(10, 17).unwrap();
        assert!(w.contains("factor tables") && w.contains("204 tests"), "{w}");
        assert_eq!(too_few_seeds(14, 17), None);
    }
}
