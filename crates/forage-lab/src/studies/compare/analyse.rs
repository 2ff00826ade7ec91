//! The analysis of a comparison: every arm of every block (one scenario at
//! one team size) summarised and ranked, every pair of arms tested on
//! their common replicates, Holm's correction over every pair of the
//! report.

use crate::analysis::fmt::LEVEL;
use crate::analysis::paired::{self, Better, Obs, Paired, Side};
use crate::analysis::stats::{self, Summary};
use crate::engine::data;
use crate::engine::results::Manifest;
use crate::engine::table::Table;
use crate::LabError;

/// Which measure ranks the arms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Time of the last delivery; lower is better; runs that did not deliver
    /// every puck are censored.
    Completion,
    /// Deliveries per simulated minute (continuous missions); higher is better.
    Throughput,
}

impl Measure {
    pub fn column(self) -> &'static str {
        match self {
            Measure::Completion => "completion_time_s",
            Measure::Throughput => "throughput_per_min",
        }
    }
    pub fn what(self) -> &'static str {
        match self {
            Measure::Completion => "completion time (s), lower is better",
            Measure::Throughput => "throughput (deliveries per simulated minute), higher is better",
        }
    }
    pub fn unit(self) -> &'static str {
        match self {
            Measure::Completion => "s",
            Measure::Throughput => "/min",
        }
    }
    fn lower_is_better(self) -> bool {
        self == Measure::Completion
    }
    /// The direction the paired policy compares in.
    pub fn better(self) -> Better {
        match self {
            Measure::Completion => Better::Lower,
            Measure::Throughput => Better::Higher,
        }
    }
}

/// An arm's summary within one block.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmResult {
    pub arm: String,
    pub obs: Vec<Obs>,
    pub finished: usize,
    /// Mean and t interval of the measure; for a completion time with
    /// censored runs, of the restricted time min(T, tau) (censored runs
    /// count as tau), a lower bound of the mean.
    pub summary: Summary,
}

/// One pairwise comparison within a block: the two verdicts of the paired
/// policy ([`paired`]) and their Holm-adjusted p-values.
#[derive(Clone, Debug, PartialEq)]
pub struct PairResult {
    pub a: usize,
    pub b: usize,
    pub cmp: Paired,
    /// Holm-adjusted over every test of the report (NaN where there is no test).
    pub finishing_holm: f64,
    pub time_holm: f64,
}

impl PairResult {
    /// The finishing and the time verdict.
    pub fn verdicts(&self) -> (Side, Side) {
        (
            self.cmp.finishing_verdict(self.finishing_holm),
            self.cmp.time_verdict(self.time_holm),
        )
    }

    /// Whether either verdict is significant.
    pub fn significant(&self) -> bool {
        self.verdicts() != (Side::Neither, Side::Neither)
    }
}

/// One block: one scenario at one team size, every arm on common seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub name: String,
    pub robots: Option<u64>,
    pub measure: Measure,
    /// The restriction time tau of censored completion times (NaN if none).
    pub tau: f64,
    pub arms: Vec<ArmResult>,
    /// Arm indices, best first.
    pub ranking: Vec<usize>,
    pub pairs: Vec<PairResult>,
}

/// Every block of a results folder, with Holm applied across all of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    pub blocks: Vec<Block>,
    /// The tests Holm's correction covered: every finishing and every time
    /// test of every pair of every block that could be run.
    pub tests: usize,
    /// The folder's manifest, when it has a readable one.
    pub manifest: Option<Manifest>,
    /// Rows of `runs.csv`.
    pub runs: usize,
}

fn col(t: &Table, name: &str) -> Result<usize, LabError> {
    t.col(name)
        .ok_or_else(|| LabError::new(format!("runs.csv has no `{name}` column")))
}

/// The measure of a results table: throughput when every run is a
/// continuous mission (a `mission` column saying `continuous`), else
/// completion time. A plan may choose per block instead, with a `measure`
/// label column (`completion` or `throughput`).
pub fn measure_of(t: &Table) -> Measure {
    match t.col("mission") {
        Some(m) if !t.rows.is_empty() && t.rows.iter().all(|r| r[m] == "continuous") => Measure::Throughput,
        _ => Measure::Completion,
    }
}

/// A run's throughput: the `throughput_per_min` column when the results
/// have one, else deliveries per simulated minute from `delivered` and
/// `end_time_s`.
fn throughput(t: &Table, r: &[String]) -> Result<f64, LabError> {
    let num = |c: &str| -> Result<f64, LabError> {
        let i = col(t, c)?;
        r[i].parse()
            .map_err(|_| LabError::new(format!("runs.csv: `{}` is not a number in column `{c}`", r[i])))
    };
    if t.col(Measure::Throughput.column()).is_some() {
        return num(Measure::Throughput.column());
    }
    let end = num("end_time_s")?;
    Ok(if end > 0.0 {
        num("delivered")? * 60.0 / end
    } else {
        0.0
    })
}

/// Reads a comparison's runs into blocks (in plan order), ranks each and
/// tests every pair of arms, with Holm's correction over all pairs of all
/// blocks.
pub fn analyse(runs: &Table) -> Result<Analysis, LabError> {
    let default_measure = measure_of(runs);
    let cmeasure = runs.col("measure");
    let (cb, ca, crep) = (col(runs, "block")?, col(runs, "arm")?, col(runs, "rep")?);
    let crobots = runs.col("robots");
    let mut blocks: Vec<Block> = Vec::new();
    for r in &runs.rows {
        let measure = match cmeasure.map(|c| r[c].as_str()) {
            Some("throughput") => Measure::Throughput,
            Some("completion") => Measure::Completion,
            _ => default_measure,
        };
        let bi = match blocks.iter().position(|b| b.name == r[cb]) {
            Some(i) => i,
            None => {
                blocks.push(Block {
                    name: r[cb].clone(),
                    robots: crobots.and_then(|c| r[c].parse().ok()),
                    measure,
                    tau: f64::NAN,
                    arms: Vec::new(),
                    ranking: Vec::new(),
                    pairs: Vec::new(),
                });
                blocks.len() - 1
            }
        };
        let b = &mut blocks[bi];
        let ai = match b.arms.iter().position(|a| a.arm == r[ca]) {
            Some(i) => i,
            None => {
                b.arms.push(ArmResult {
                    arm: r[ca].clone(),
                    obs: Vec::new(),
                    finished: 0,
                    summary: stats::summary(&[], LEVEL),
                });
                b.arms.len() - 1
            }
        };
        let (value, finished) = match measure {
            Measure::Throughput => (throughput(runs, r)?, true),
            Measure::Completion => {
                // A run that did not finish is censored at its end time.
                let c = data::completion(runs, r).ok_or_else(|| {
                    LabError::new(format!(
                        "runs.csv: run `{}` has no `finished` flag with a number in `completion_time_s` (finished) or `end_time_s` (not finished)",
                        r[0]
                    ))
                })?;
                (c.value, c.finished)
            }
        };
        let rep: u64 = r[crep]
            .parse()
            .map_err(|_| LabError::new(format!("runs.csv: `{}` is not a replicate number", r[crep])))?;
        b.arms[ai].obs.push(Obs { rep, value, finished });
    }
    let mut all_p = Vec::new();
    for b in &mut blocks {
        let measure = b.measure;
        let any_censored = b.arms.iter().any(|a| a.obs.iter().any(|o| !o.finished));
        b.tau = if any_censored {
            b.arms
                .iter()
                .flat_map(|a| a.obs.iter().map(|o| o.value))
                .fold(f64::NEG_INFINITY, f64::max)
        } else {
            f64::NAN
        };
        for a in &mut b.arms {
            a.finished = a.obs.iter().filter(|o| o.finished).count();
            let vals: Vec<f64> = a
                .obs
                .iter()
                .map(|o| if o.finished { o.value } else { b.tau })
                .collect();
            a.summary = stats::summary(&vals, LEVEL);
        }
        let mut rank: Vec<usize> = (0..b.arms.len()).collect();
        let lower = measure.lower_is_better();
        rank.sort_by(|&x, &y| {
            let (mx, my) = (b.arms[x].summary.mean, b.arms[y].summary.mean);
            let c = if lower {
                mx.total_cmp(&my)
            } else {
                my.total_cmp(&mx)
            };
            c.then(x.cmp(&y))
        });
        b.ranking = rank.clone();
        for i in 0..rank.len() {
            for j in i + 1..rank.len() {
                let (x, y) = (rank[i], rank[j]);
                let cmp = paired::compare(&b.arms[x].obs, &b.arms[y].obs, measure.better());
                all_p.push(cmp.finishing.p);
                all_p.push(cmp.time.p());
                b.pairs.push(PairResult {
                    a: x,
                    b: y,
                    cmp,
                    finishing_holm: f64::NAN,
                    time_holm: f64::NAN,
                });
            }
        }
    }
    let adj = stats::holm(&all_p);
    let mut k = 0;
    for b in &mut blocks {
        for p in &mut b.pairs {
            p.finishing_holm = adj[k];
            p.time_holm = adj[k + 1];
            k += 2;
        }
    }
    Ok(Analysis {
        blocks,
        tests: all_p.iter().filter(|p| !p.is_nan()).count(),
        manifest: None,
        runs: runs.rows.len(),
    })
}

impl Block {
    /// Whether some run of the block did not finish.
    pub fn censored(&self) -> bool {
        self.tau.is_finite()
    }
}
