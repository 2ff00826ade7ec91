//! `forage compare`: allocation strategies side by side on one scenario,
//! paired by replicate (every strategy sees the same puck layouts and start
//! poses), ranked with confidence intervals, with the significant
//! differences after a Holm correction, and a plot.
//!
//! The plan is an ordinary plan (run by the engine's executor, so it is
//! parallel and resumable); the analysis ([`analyse`]) reads `runs.csv`
//! back, so `forage report DIR` regenerates the report ([`render`]).

pub mod analyse;
pub mod render;

pub use analyse::{measure_of, Analysis, ArmResult, Block, Measure, PairResult};

use super::{Rendered, Study};
use crate::engine::plan::{self, sha256_hex, Group, Plan};
use crate::engine::results::{self, Manifest};
use crate::engine::table::read_table;
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// The comparison study.
pub struct Compare;

impl Study for Compare {
    const NAME: &'static str = "compare";
    type Options = Options;
    type Analysis = Analysis;

    fn plan(o: &Options) -> Result<Plan, LabError> {
        plan(o)
    }

    fn analyse(dir: &Path) -> Result<Analysis, LabError> {
        let runs = read_table(&dir.join(results::RUNS))?
            .ok_or_else(|| LabError::new(format!("{}: no runs.csv", dir.display())))?;
        let mut an = analyse::analyse(&runs)?;
        an.manifest = Manifest::read(dir).ok();
        Ok(an)
    }

    fn render(dir: &Path, an: &Analysis) -> Result<Rendered, LabError> {
        Ok(Rendered {
            markdown: render::report(dir, an)?,
            terminal: render::render_text(an),
        })
    }
}

/// The `allocation.strategy` values a comparison takes by default: every
/// strategy forage knows.
pub fn all_strategies() -> Vec<String> {
    forage_core::scenario::Strategy::ALL
        .iter()
        .map(|s| s.name().to_string())
        .collect()
}

/// What to compare.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// A scenario file or a built-in name.
    pub scenario: String,
    /// `allocation.strategy` values (empty = all of [`all_strategies`]).
    pub strategies: Vec<String>,
    /// `allocation.claims` values to cross with the strategies (empty = the
    /// scenario's own).
    pub claims: Vec<toml::Value>,
    /// Team sizes (empty = the scenario's own).
    pub teams: Vec<u64>,
    /// Replicates per configuration.
    pub reps: u64,
}

/// Reads `--team`: sizes and inclusive ranges separated by commas, e.g.
/// `6`, `2..16`, `2,4,8..10`.
pub fn parse_teams(s: &str) -> Result<Vec<u64>, String> {
    let mut out: Vec<u64> = Vec::new();
    let num = |t: &str| -> Result<u64, String> {
        let n: u64 = t.trim().parse().map_err(|_| {
            format!(
                "--team `{s}`: `{}` is not a team size (write e.g. 6, 2..16 or 2,4,8)",
                t.trim()
            )
        })?;
        if n == 0 {
            return Err(format!("--team `{s}`: a team needs at least 1 robot"));
        }
        Ok(n)
    };
    for part in s.split(',') {
        if let Some((a, b)) = part.split_once("..") {
            let (a, b) = (num(a)?, num(b.trim_start_matches('='))?);
            if a > b {
                return Err(format!(
                    "--team `{s}`: the range {a}..{b} is empty (write the smaller size first)"
                ));
            }
            if b - a > 10_000 {
                return Err(format!("--team `{s}`: more than 10 000 team sizes"));
            }
            out.extend(a..=b);
        } else {
            out.push(num(part)?);
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    if let Some(d) = out.iter().find(|n| !seen.insert(**n)) {
        return Err(format!("--team `{s}`: team size {d} is listed twice"));
    }
    Ok(out)
}

/// Reads `--strategies a,b,...`, checking each name.
pub fn parse_strategies(s: &str) -> Result<Vec<String>, String> {
    let known = all_strategies();
    let mut out: Vec<String> = Vec::new();
    for name in s.split(',').map(str::trim) {
        if !known.iter().any(|k| k == name) {
            return Err(format!(
                "--strategies: unknown strategy `{name}`; expected one of {}",
                known
                    .iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if out.iter().any(|o| o == name) {
            return Err(format!("--strategies: `{name}` is listed twice"));
        }
        out.push(name.to_string());
    }
    Ok(out)
}

/// Reads `--claims global,none,10`: each a claims setting.
pub fn parse_claims(s: &str) -> Result<Vec<toml::Value>, String> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim) {
        let v = match part {
            "global" | "none" => toml::Value::String(part.to_string()),
            other => match other.parse::<f64>() {
                Ok(x) => toml::Value::Float(x),
                Err(_) => {
                    return Err(format!(
                        "--claims: `{other}` is not a claims setting; write `global`, `none` or a range in metres"
                    ))
                }
            },
        };
        if out.contains(&v) {
            return Err(format!("--claims: `{part}` is listed twice"));
        }
        out.push(v);
    }
    Ok(out)
}

/// The label of an arm (one strategy, one claims setting) from its
/// parameters other than the team size.
fn arm_label(params: &[(String, toml::Value)]) -> String {
    let parts: Vec<String> = params
        .iter()
        .filter(|(p, _)| p != "robots.count")
        .map(|(p, v)| {
            if p == "allocation.strategy" {
                plan::cell(v)
            } else {
                format!("{}={}", p.rsplit('.').next().unwrap_or(p), plan::cell(v))
            }
        })
        .collect();
    if parts.is_empty() {
        "as written".into()
    } else {
        parts.join(", ")
    }
}

/// One configuration of a comparison plan: a base scenario with overrides,
/// labelled with its block (scenario and team) and arm.
pub fn group(
    name: &str,
    origin: &str,
    text: &str,
    block: &str,
    params: Vec<(String, toml::Value)>,
    set: &[(String, toml::Value)],
) -> Result<Group, LabError> {
    let mut ov = set.to_vec();
    ov.extend(params.iter().cloned());
    let (_, text) = forage_scenario::parse_with_overrides(text, origin, &ov)?;
    Ok(Group {
        scenario: name.to_string(),
        labels: vec![
            ("block".into(), block.to_string()),
            ("arm".into(), arm_label(&params)),
        ],
        params,
        sha256: sha256_hex(text.as_bytes()),
        text,
        origin: origin.to_string(),
    })
}

/// The plan of `forage compare`: team sizes x strategies x claims, each
/// with `reps` replicates on common seeds (see [`Plan::expand_paired`]).
pub fn plan(opts: &Options) -> Result<Plan, LabError> {
    if opts.reps == 0 {
        return Err(LabError::new("--reps must be at least 1"));
    }
    let (name, origin, text) = plan::resolve_base(&opts.scenario, None).map_err(LabError::new)?;
    let strategies = if opts.strategies.is_empty() {
        all_strategies()
    } else {
        opts.strategies.clone()
    };
    let teams: Vec<Option<u64>> = if opts.teams.is_empty() {
        vec![None]
    } else {
        opts.teams.iter().map(|&n| Some(n)).collect()
    };
    let claims: Vec<Option<&toml::Value>> = if opts.claims.is_empty() {
        vec![None]
    } else {
        opts.claims.iter().map(Some).collect()
    };
    let mut param_columns = Vec::new();
    if !opts.teams.is_empty() {
        param_columns.push("robots.count".to_string());
    }
    param_columns.push("allocation.strategy".to_string());
    if !opts.claims.is_empty() {
        param_columns.push("allocation.claims".to_string());
    }
    let mut groups = Vec::new();
    for team in &teams {
        let block = match team {
            Some(n) => format!("{name}, {n} robot{}", if *n == 1 { "" } else { "s" }),
            None => name.clone(),
        };
        for s in &strategies {
            for c in &claims {
                let mut params = Vec::new();
                if let Some(n) = team {
                    params.push(("robots.count".to_string(), toml::Value::Integer(*n as i64)));
                }
                params.push(("allocation.strategy".to_string(), toml::Value::String(s.clone())));
                if let Some(c) = c {
                    params.push(("allocation.claims".to_string(), (*c).clone()));
                }
                groups.push(group(&name, &origin, &text, &block, params, &[])?);
            }
        }
    }
    let mut source = format!("forage compare {}", opts.scenario);
    if !opts.strategies.is_empty() {
        let _ = write!(source, " --strategies {}", opts.strategies.join(","));
    }
    if !opts.claims.is_empty() {
        let c: Vec<String> = opts.claims.iter().map(plan::cell).collect();
        let _ = write!(source, " --claims {}", c.join(","));
    }
    if !opts.teams.is_empty() {
        let t: Vec<String> = opts.teams.iter().map(|n| n.to_string()).collect();
        let _ = write!(source, " --team {}", t.join(","));
    }
    let _ = write!(source, " --reps {}", opts.reps);
    let reps: Vec<u64> = (1..=opts.reps).collect();
    Ok(Plan {
        kind: Compare::NAME.to_string(),
        name: format!("compare-{name}"),
        description: format!("allocation strategies compared on {name}, paired by replicate"),
        source,
        label_columns: vec!["block".into(), "arm".into()],
        param_columns,
        groups,
        runs: Vec::new(),
        analysis_plan: None,
    }
    .expand_paired(&reps))
}
