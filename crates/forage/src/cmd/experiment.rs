//! `forage experiment NAME`: the experiments of forage-lab's registry --
//! `thesis` (the dissertation's chapter 4 with statistics), `strategies`
//! (every allocation strategy on E1-E5 and at scale) and `lerman` (Lerman
//! et al. 2006's claims on the `lerman` strategy).

use crate::Failure;
use forage_lab::studies::{registry, Settings};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The experiment: `thesis` (E1-E5 of the dissertation's chapter 4),
    /// `strategies` (every allocation strategy on E1-E5 and at scale) or
    /// `lerman` (Lerman et al. 2006: kind fractions, history length h)
    #[arg(value_parser = clap::builder::PossibleValuesParser::new(registry::experiment_names()))]
    name: String,
    /// Seeds per configuration (default: thesis: its analysis plan's, per
    /// each of two disjoint seed sets; strategies 20; lerman 20 per history
    /// length, its report checking its verdicts at half of them)
    #[arg(long)]
    reps: Option<u64>,
    /// Print the plan (cells, runs, a time estimate) without running it
    #[arg(long)]
    dry_run: bool,
    /// strategies: seeds of the 1 000-robot scale mission (20 resolve its
    /// ranking; each run is about 2 s of CPU)
    #[arg(long, default_value_t = 20)]
    scale_reps: u64,
    /// strategies: which strategies, comma-separated (default: every strategy)
    #[arg(long, value_name = "A,B,...")]
    strategies: Option<String>,
    /// Results folder (default: results/NAME)
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    run: super::sweep::RunArgs,
    /// Testing: a shrunken configuration (e.g. the thesis: max_time 300 s,
    /// two factor cells, E5 sizes 1, 3, 6); also FORAGE_NAME_QUICK=1
    #[arg(long, hide = true)]
    quick: bool,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let study = registry::find(&a.name).map_err(|e| Failure::input(e.to_string()))?;
    let env = format!("FORAGE_{}_QUICK", a.name.to_uppercase());
    let settings = Settings {
        reps: a.reps,
        scale_reps: Some(a.scale_reps),
        strategies: match &a.strategies {
            Some(s) => forage_lab::studies::compare::parse_strategies(s).map_err(Failure::input)?,
            None => Vec::new(),
        },
        quick: a.quick || std::env::var_os(env).is_some_and(|v| v == "1"),
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&a.name));
    let prepared = study
        .prepare(&settings)
        .map_err(|e| Failure::input(e.to_string()))?;
    if a.dry_run {
        crate::out::print(&prepared.description)?;
        return Ok(());
    }
    for w in &prepared.warnings {
        warn!("{w}");
    }
    // Held through the report: it writes into the folder too.
    let _lock = super::sweep::lock_folder(&out)?;
    let o = a.run.execute_with(&out, |opts| prepared.execute(opts))?;
    note!(
        "{}: {} runs ({} already done, {} run now in {:.1} s)",
        out.display(),
        o.in_shard,
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    if a.run.shard()?.is_none() {
        let r = study.report(&out).map_err(|e| Failure::runtime(e.to_string()))?;
        crate::out::print(&r.terminal)?;
        note!("{}", out.join("report.md").display());
    }
    Ok(())
}
