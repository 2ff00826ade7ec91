//! `forage experiment strategies`: every allocation strategy on the
//! dissertation's E1-E5 and on a scale scenario, on common layouts per
//! replicate; a ranking with confidence intervals per mission, the other
//! measures (Total, throughput, interference, conflicts, messages), and the
//! interference curve of Lerman & Galstyan (2002): the per-robot delivery
//! rate against team size, with G(N) = aN / (1 + b(N-1) + c(N-1)^2) fitted
//! and its optimum N_opt given with a bootstrap interval.

pub mod analyse;
pub mod render;

pub use analyse::{Analysis, Interference};
pub use render::ranking_line;

use super::compare;
use super::{Experiment, Rendered, Settings, Study};
use crate::engine::plan::Plan;
use crate::engine::results::{self, Manifest};
use crate::engine::table::read_table;
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// The strategies study.
pub struct Strategies;

impl Study for Strategies {
    const NAME: &'static str = "strategies";
    type Options = Options;
    type Analysis = Analysis;

    fn plan(o: &Options) -> Result<Plan, LabError> {
        plan(o)
    }

    fn analyse(dir: &Path) -> Result<Analysis, LabError> {
        let runs = read_table(&dir.join(results::RUNS))?
            .ok_or_else(|| LabError::new(format!("{}: no runs.csv", dir.display())))?;
        let mut comparison = compare::analyse::analyse(&runs)?;
        comparison.manifest = Manifest::read(dir).ok();
        Ok(analyse::analyse(&runs, comparison))
    }

    fn render(dir: &Path, a: &Analysis) -> Result<Rendered, LabError> {
        let (markdown, lines) = render::report(dir, a)?;
        Ok(Rendered {
            markdown,
            terminal: lines.iter().map(|l| format!("{l}\n")).collect(),
        })
    }
}

impl Experiment for Strategies {
    fn options(s: &Settings) -> Result<Options, LabError> {
        Ok(Options {
            reps: s.reps.unwrap_or(20),
            scale_reps: s.scale_reps.unwrap_or(20),
            strategies: s.strategies.clone(),
            quick: s.quick,
        })
    }
}

/// Options of `forage experiment strategies`.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Replicates of each E1-E5 configuration.
    pub reps: u64,
    /// Replicates of the scale scenario (each run is 1 000 robots; 3 left
    /// every difference but alliance's unresolved, 20 resolve it).
    pub scale_reps: u64,
    /// Strategies (empty = every strategy).
    pub strategies: Vec<String>,
    /// A tiny configuration for tests: E1 and E4 only (homogeneous), E5
    /// sizes 1-3, scale-100 for 20 s.
    pub quick: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            reps: 20,
            scale_reps: 20,
            strategies: Vec::new(),
            quick: false,
        }
    }
}

/// E5's team sizes and time limit: the thesis plan's (one set of facts,
/// owned by the thesis study).
pub use crate::studies::thesis::{e5_max_time, e5_sizes};

/// The scale scenario and its time limit: 1 000 robots on E4's world grown
/// 169 times, to completion (its own 3 000 s limit).
pub const SCALE: (&str, f64) = ("scale-1000", 3000.0);
/// In the quick configuration 100 robots for 20 s: every run is censored.
const SCALE_QUICK: (&str, f64) = ("scale-100", 20.0);

/// The plan of `forage experiment strategies`.
pub fn plan(opts: &Options) -> Result<Plan, LabError> {
    if opts.reps == 0 || opts.scale_reps == 0 {
        return Err(LabError::new("--reps and --scale-reps must be at least 1"));
    }
    let strategies = if opts.strategies.is_empty() {
        compare::all_strategies()
    } else {
        opts.strategies.clone()
    };
    let builtin = |name: &str| -> Result<(String, String), LabError> {
        let b = forage_scenario::builtin(name)
            .ok_or_else(|| LabError::new(format!("no built-in scenario `{name}`")))?;
        Ok((format!("{name}.toml"), b.text.to_string()))
    };
    let strategy = |s: &str| {
        (
            "allocation.strategy".to_string(),
            toml::Value::String(s.to_string()),
        )
    };
    let mut groups = Vec::new();
    let mut e14 = vec!["e1", "e2", "e3", "e4"];
    let mut teams = vec!["homogeneous", "heterogeneous"];
    if opts.quick {
        e14 = vec!["e1", "e4"];
        teams = vec!["homogeneous"];
    }
    for e in &e14 {
        for team in &teams {
            let name = format!("{e}-{team}");
            let (origin, text) = builtin(&name)?;
            let block = format!("{} {team}", e.to_uppercase());
            for s in &strategies {
                let mut g = compare::group(&name, &origin, &text, &block, vec![strategy(s)], &[])?;
                g.labels.push(("measure".into(), "completion".into()));
                groups.push(g);
            }
        }
    }
    let (origin, text) = builtin("e5-team-6")?;
    let e5_set = vec![(
        "max_time".to_string(),
        toml::Value::Float(if opts.quick { 600.0 } else { e5_max_time() }),
    )];
    for n in e5_sizes(opts.quick) {
        let block = format!("E5, {n} robot{}", if n == 1 { "" } else { "s" });
        for s in &strategies {
            let params = vec![
                ("robots.count".to_string(), toml::Value::Integer(n as i64)),
                strategy(s),
            ];
            let mut g = compare::group("e5-team-6", &origin, &text, &block, params, &e5_set)?;
            g.labels.push(("measure".into(), "completion".into()));
            groups.push(g);
        }
    }
    let (scale, scale_time) = if opts.quick { SCALE_QUICK } else { SCALE };
    let (origin, text) = builtin(scale)?;
    let set = vec![("max_time".to_string(), toml::Value::Float(scale_time))];
    let scale_groups: Vec<_> = strategies
        .iter()
        .map(|s| {
            let mut g = compare::group(scale, &origin, &text, scale, vec![strategy(s)], &set)?;
            g.labels.push(("measure".into(), "completion".into()));
            Ok(g)
        })
        .collect::<Result<_, LabError>>()?;
    let mut source = format!(
        "forage experiment strategies --reps {} --scale-reps {}",
        opts.reps, opts.scale_reps
    );
    if !opts.strategies.is_empty() {
        let _ = write!(source, " --strategies {}", opts.strategies.join(","));
    }
    if opts.quick {
        source.push_str(" --quick");
    }
    let reps: Vec<u64> = (1..=opts.reps).collect();
    let main = Plan {
        kind: Strategies::NAME.to_string(),
        name: "strategies".into(),
        description: "every allocation strategy on E1-E5 and a scale scenario, paired by replicate".into(),
        source,
        label_columns: vec!["block".into(), "arm".into(), "measure".into()],
        param_columns: vec!["robots.count".into(), "allocation.strategy".into()],
        groups,
        runs: Vec::new(),
        analysis_plan: None,
    }
    .expand_paired(&reps);
    // The scale block has its own (smaller) number of replicates.
    let scale_plan = Plan {
        groups: scale_groups,
        runs: Vec::new(),
        analysis_plan: None,
        ..main.clone()
    }
    .expand_paired(&(1..=opts.scale_reps).collect::<Vec<_>>());
    let offset = main.groups.len();
    let mut plan = main;
    plan.groups.extend(scale_plan.groups);
    plan.runs.extend(scale_plan.runs.into_iter().map(|mut r| {
        r.group += offset;
        r
    }));
    Ok(plan)
}
