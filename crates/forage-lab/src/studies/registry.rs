//! The registry: every study, by name. The only place that lists them.

use super::{compare::Compare, lerman::Lerman, strategies::Strategies, sweep::Sweep, thesis::Thesis};
use super::{Experiment, Rendered, Settings, Study};
use crate::engine::exec;
use crate::engine::plan::Plan;
use crate::engine::results::Manifest;
use crate::LabError;
use std::path::Path;

/// Every study forage knows.
pub static STUDIES: [Entry; 5] = [
    Entry::study::<Sweep>(),
    Entry::study::<Compare>(),
    Entry::experiment::<Strategies>(),
    Entry::experiment::<Lerman>(),
    Entry::experiment::<Thesis>(),
];

/// A study as the command line sees it, whatever its options.
pub struct Entry {
    pub name: &'static str,
    /// Whether running it writes its report (see [`Study::REPORT_ON_RUN`]).
    pub report_on_run: bool,
    prepare: Option<PrepareFn>,
    report: fn(&Path) -> Result<Rendered, LabError>,
}

/// Builds an experiment's plan from the command's flags.
type PrepareFn = fn(&Settings) -> Result<Prepared, LabError>;

/// Runs a plan with the experiment's own options.
type ExecuteFn = dyn Fn(&Plan, &exec::Options) -> Result<exec::Outcome, LabError>;

/// An experiment's plan, ready to run.
pub struct Prepared {
    pub plan: Plan,
    /// `--dry-run`'s text (see [`Experiment::describe`]).
    pub description: String,
    /// Warnings to give before the runs (see [`Experiment::warnings`]).
    pub warnings: Vec<String>,
    execute: Box<ExecuteFn>,
}

impl Prepared {
    /// Runs the plan (see [`Study::execute`]).
    pub fn execute(&self, run: &exec::Options) -> Result<exec::Outcome, LabError> {
        (self.execute)(&self.plan, run)
    }
}

fn report_of<S: Study>(dir: &Path) -> Result<Rendered, LabError> {
    super::report::<S>(dir).map(|(_, r)| r)
}

fn prepare_of<S: Experiment>(s: &Settings) -> Result<Prepared, LabError>
where
    S::Options: 'static,
{
    let o = S::options(s)?;
    let plan = S::plan(&o)?;
    Ok(Prepared {
        description: S::describe(&o, &plan)?,
        warnings: S::warnings(&o),
        plan,
        execute: Box::new(move |plan, run| S::execute(plan, &o, run)),
    })
}

impl Entry {
    const fn study<S: Study>() -> Entry {
        Entry {
            name: S::NAME,
            report_on_run: S::REPORT_ON_RUN,
            prepare: None,
            report: report_of::<S>,
        }
    }

    const fn experiment<S: Experiment>() -> Entry
    where
        S::Options: 'static,
    {
        Entry {
            prepare: Some(prepare_of::<S>),
            ..Entry::study::<S>()
        }
    }

    /// Whether `forage experiment NAME` runs it.
    pub fn is_experiment(&self) -> bool {
        self.prepare.is_some()
    }

    /// The experiment's plan from the command's flags.
    pub fn prepare(&self, s: &Settings) -> Result<Prepared, LabError> {
        match self.prepare {
            Some(p) => p(s),
            None => Err(LabError::new(format!(
                "`{}` is not an experiment; expected one of {}",
                self.name,
                quoted(experiment_names())
            ))),
        }
    }

    /// Writes `report.md` and the plots of a results folder of this study.
    pub fn report(&self, dir: &Path) -> Result<Rendered, LabError> {
        (self.report)(dir)
    }
}

fn quoted<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names.map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// The study called `name`.
pub fn find(name: &str) -> Result<&'static Entry, LabError> {
    STUDIES.iter().find(|e| e.name == name).ok_or_else(|| {
        LabError::new(format!(
            "no study called `{name}`; this forage knows {}",
            quoted(STUDIES.iter().map(|e| e.name))
        ))
    })
}

/// The names `forage experiment NAME` takes.
pub fn experiment_names() -> impl Iterator<Item = &'static str> {
    STUDIES.iter().filter(|e| e.is_experiment()).map(|e| e.name)
}

/// Regenerates the report of a results folder, by the study its manifest
/// names.
pub fn regenerate(dir: &Path) -> Result<Rendered, LabError> {
    let m = Manifest::read(dir)?;
    find(&m.kind)
        .map_err(|e| {
            LabError::new(format!(
                "{}: {e}",
                dir.join(crate::engine::results::MANIFEST).display()
            ))
        })?
        .report(dir)
}
