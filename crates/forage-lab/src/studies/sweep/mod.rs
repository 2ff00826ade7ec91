//! `forage sweep SWEEP.toml`: a sweep file's grid of configurations, each
//! run on its replicates ([`file`] reads the file). Its report is a table
//! of every configuration and, when one numeric parameter is varied,
//! completion time against it.

pub mod file;

pub use file::{load_sweep, parse_sweep, sweep_schema};

use super::{Rendered, Study};
use crate::analysis::fmt::{ci, f1, LEVEL};
use crate::analysis::plot::{self, Curve};
use crate::analysis::stats::{self, Summary};
use crate::engine::data::Data;
use crate::engine::plan::Plan;
use crate::engine::results::Manifest;
use crate::LabError;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sweep study.
pub struct Sweep;

/// One configuration's numbers.
pub struct Config {
    /// Its labels, scenario and parameter values, in column order.
    pub values: Vec<String>,
    /// Completion time of the runs that finished: n, mean, SD and the t
    /// interval (a run that did not finish has no completion time).
    pub completion: Summary,
    /// Runs of the configuration, finished or not.
    pub runs: usize,
    pub total: f64,
    pub interference: f64,
    pub delivered: f64,
}

/// A sweep's report in numbers.
pub struct Analysis {
    pub manifest: Manifest,
    pub runs: usize,
    /// The label, scenario and parameter columns.
    pub columns: Vec<String>,
    /// Every configuration, in plan order.
    pub configs: Vec<Config>,
    /// Completion time against the one numeric parameter, sorted by it:
    /// when exactly one parameter is varied, is numeric in every
    /// configuration, and takes at least two values.
    pub curve: Option<Vec<(f64, Summary)>>,
}

impl Study for Sweep {
    const NAME: &'static str = "sweep";
    const REPORT_ON_RUN: bool = false;
    /// The sweep file.
    type Options = PathBuf;
    type Analysis = Analysis;

    fn plan(path: &PathBuf) -> Result<Plan, LabError> {
        Ok(load_sweep(path)?)
    }

    fn analyse(dir: &Path) -> Result<Analysis, LabError> {
        let m = Manifest::read(dir)?;
        let data = Data::read(dir)?;
        let mut columns: Vec<String> = m.label_columns.clone();
        columns.push("scenario".into());
        columns.extend(m.param_columns.iter().cloned());
        let idx: Vec<usize> = columns.iter().filter_map(|c| data.runs.col(c)).collect();
        // Configurations in first-seen (= plan) order.
        let mut order: Vec<Vec<String>> = Vec::new();
        let mut groups: BTreeMap<Vec<String>, Vec<&Vec<String>>> = BTreeMap::new();
        for r in &data.runs.rows {
            let k: Vec<String> = idx.iter().map(|&i| r[i].clone()).collect();
            if !groups.contains_key(&k) {
                order.push(k.clone());
            }
            groups.entry(k).or_default().push(r);
        }
        let numeric_param = if m.param_columns.len() == 1 {
            data.runs.col(&m.param_columns[0])
        } else {
            None
        };
        let mut configs = Vec::new();
        let mut series: Vec<(f64, Summary)> = Vec::new();
        for k in order {
            let rows = &groups[&k];
            let c = stats::summary(&data.values(rows, "completion_time_s"), LEVEL);
            if let Some(pc) = numeric_param {
                if let Ok(x) = rows[0][pc].parse::<f64>() {
                    series.push((x, c));
                }
            }
            configs.push(Config {
                completion: c,
                runs: rows.len(),
                total: stats::mean(&data.values(rows, "total_foraging_time_s")),
                interference: stats::mean(&data.values(rows, "interference_s")),
                delivered: stats::mean(&data.values(rows, "delivered")),
                values: k,
            });
        }
        let curve =
            (numeric_param.is_some() && series.len() == configs.len() && series.len() >= 2).then(|| {
                series.sort_by(|a, b| a.0.total_cmp(&b.0));
                series
            });
        Ok(Analysis {
            runs: data.runs.rows.len(),
            manifest: m,
            columns,
            configs,
            curve,
        })
    }

    fn render(dir: &Path, a: &Analysis) -> Result<Rendered, LabError> {
        let m = &a.manifest;
        let mut md = String::new();
        let _ = writeln!(md, "# Sweep `{}`\n", m.name);
        if !m.description.is_empty() {
            let _ = writeln!(md, "{}\n", m.description);
        }
        let _ = writeln!(
            md,
            "{} runs of {} ({}), forage {}, {:.0} s of wall-clock time. Mean, SD and t-based 95% CI per configuration.\n",
            a.runs,
            m.runs_total,
            if m.complete { "complete" } else { "incomplete" },
            m.version,
            m.elapsed_s
        );
        let _ = write!(md, "|");
        for c in &a.columns {
            let _ = write!(md, " {c} |");
        }
        let _ = writeln!(
            md,
            " finished / runs | Completion mean (s, finished runs) | SD | 95% CI | Total mean (s) | Interference mean (s) | Delivered mean |"
        );
        let _ = writeln!(md, "|{}", "---|".repeat(a.columns.len() + 7));
        for k in &a.configs {
            let _ = write!(md, "|");
            for v in &k.values {
                let _ = write!(md, " {v} |");
            }
            let c = &k.completion;
            let _ = writeln!(
                md,
                " {} / {} | {} | {} | {} | {} | {} | {} |",
                c.n,
                k.runs,
                f1(c.mean),
                f1(c.sd),
                ci(c),
                f1(k.total),
                f1(k.interference),
                f1(k.delivered)
            );
        }
        let _ = writeln!(md);
        if let Some(series) = &a.curve {
            let p = &m.param_columns[0];
            plot::curve_chart(
                &dir.join("completion"),
                &format!("{}: completion time against {p}", m.name),
                &[Curve {
                    name: "completion time".into(),
                    xs: series.iter().map(|s| s.0).collect(),
                    ys: series.iter().map(|s| s.1).collect(),
                }],
                None,
                p,
                "completion time (s)",
            )?;
            let _ = writeln!(md, "![completion](completion.svg)\n");
        }
        Ok(Rendered {
            markdown: md,
            terminal: String::new(),
        })
    }
}
