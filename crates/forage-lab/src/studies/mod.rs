//! The studies: each a kind of experiment with its own options, plan,
//! analysis and report, behind one trait ([`Study`]), and one registry
//! ([`registry`]) that maps a results folder's `kind` to its study.
//!
//! A study's [`Study::analyse`] computes numbers only; its
//! [`Study::render`] turns them into Markdown and plots and computes no
//! statistics. Adding a study is one module here plus one line in the
//! registry.

pub mod compare;
pub mod lerman;
pub mod registry;
pub mod strategies;
pub mod sweep;
pub mod thesis;

use crate::engine::exec;
use crate::engine::plan::Plan;
use crate::engine::results::Manifest;
use crate::LabError;
use forage_scenario::output;
use std::fmt::Write as _;
use std::path::Path;

pub use registry::{regenerate, Entry, STUDIES};

/// A report: `report.md`'s text, and what the command prints on the
/// terminal (a ranking, the verdicts; may be empty).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rendered {
    pub markdown: String,
    pub terminal: String,
}

/// One kind of experiment.
pub trait Study {
    /// The study's name: the `kind` in `manifest.json`, and the name of
    /// `forage experiment NAME` for an [`Experiment`].
    const NAME: &'static str;
    /// Whether running the study writes its report (a sweep writes only
    /// its CSVs; `forage report DIR` writes its table).
    const REPORT_ON_RUN: bool = true;
    /// What a run of the study is asked for.
    type Options;
    /// Everything its report shows, as numbers.
    type Analysis;

    /// Every run of the study, in canonical order.
    fn plan(o: &Self::Options) -> Result<Plan, LabError>;

    /// Runs the plan into `run.out`: the engine's executor, unless the
    /// study records more of each run than the engine does.
    fn execute(plan: &Plan, _o: &Self::Options, run: &exec::Options) -> Result<exec::Outcome, LabError> {
        exec::execute(plan, run)
    }

    /// The numbers of the report, from a results folder.
    fn analyse(dir: &Path) -> Result<Self::Analysis, LabError>;

    /// `report.md`'s text and the terminal's lines from the numbers,
    /// writing the plots into `dir`.
    fn render(dir: &Path, a: &Self::Analysis) -> Result<Rendered, LabError>;
}

/// A study that `forage experiment NAME` runs, its options from the
/// command's shared flags.
pub trait Experiment: Study {
    fn options(s: &Settings) -> Result<Self::Options, LabError>;

    /// `--dry-run`'s text: what would run (by default, how many runs).
    fn describe(_o: &Self::Options, plan: &Plan) -> Result<String, LabError> {
        Ok(format!(
            "{} runs ({} configurations)\n",
            plan.runs.len(),
            plan.groups.len()
        ))
    }

    /// Warnings to give before anything runs (say, too few seeds for any
    /// verdict).
    fn warnings(_o: &Self::Options) -> Vec<String> {
        Vec::new()
    }
}

/// The flags `forage experiment NAME` shares between its experiments; each
/// experiment reads the ones it has and its own defaults for the rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// Seeds per configuration.
    pub reps: Option<u64>,
    /// Seeds of a scale mission.
    pub scale_reps: Option<u64>,
    /// Strategies to run (empty: every strategy).
    pub strategies: Vec<String>,
    /// A tiny configuration for tests.
    pub quick: bool,
}

/// Analyses the results in `dir`, writes the plots and `report.md`, and
/// returns the numbers and the report.
pub fn report<S: Study>(dir: &Path) -> Result<(S::Analysis, Rendered), LabError> {
    let a = S::analyse(dir)?;
    let r = S::render(dir, &a)?;
    output::write(&dir.join("report.md"), r.markdown.as_bytes())?;
    Ok((a, r))
}

/// A report's provenance line: the command, forage's version, how many
/// runs of how many, the wall-clock time and the plan's hash.
pub fn produced_by(md: &mut String, manifest: Option<&Manifest>, rows: usize) {
    if let Some(m) = manifest {
        let _ = writeln!(
            md,
            "Produced by `{}` (forage {}), {} runs of {} ({}), {:.0} s of wall-clock time on {} thread(s); plan {}.\n",
            m.source,
            m.version,
            rows,
            m.runs_total,
            if m.complete { "complete" } else { "incomplete" },
            m.elapsed_s,
            m.threads,
            &m.plan_sha256[..12.min(m.plan_sha256.len())]
        );
    }
}
