//! `forage experiment thesis`: the dissertation's chapter 4 with statistics;
//! `forage experiment strategies`: every allocation strategy on E1-E5 and
//! at scale; `forage experiment lerman`: Lerman et al. 2006's claims on
//! the `lerman` strategy.

use crate::Failure;
use forage_lab::strategies;
use forage_lab::thesis::{self, Finding};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The experiment: `thesis` (E1-E5 of the dissertation's chapter 4),
    /// `strategies` (every allocation strategy on E1-E5 and at scale) or
    /// `lerman` (Lerman et al. 2006: kind fractions, history length h)
    #[arg(value_parser = ["thesis", "strategies", "lerman"])]
    name: String,
    /// Seeds per configuration (default: thesis 400, strategies 20, lerman
    /// 20 per history length; the thesis and lerman reports check their
    /// verdicts at half of them)
    #[arg(long)]
    reps: Option<u64>,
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
    /// Testing: a shrunken configuration (max_time 300 s, two factor cells, E5 sizes 1, 3, 6)
    #[arg(long, hide = true)]
    quick: bool,
}

pub fn print_findings(findings: &[Finding]) -> Result<(), Failure> {
    for f in findings {
        outln!("{}: {} ({})", f.claim, f.verdict.plain(), f.evidence)?;
    }
    Ok(())
}

pub fn run(a: Args) -> Result<(), Failure> {
    if a.name == "strategies" {
        return run_strategies(a);
    }
    if a.name == "lerman" {
        return run_lerman(a);
    }
    let quick = a.quick || std::env::var_os("FORAGE_THESIS_QUICK").is_some_and(|v| v == "1");
    let reps = a.reps.unwrap_or(thesis::DEFAULT_REPS);
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("results/thesis"));
    let plan = thesis::plan(thesis::Options { reps, quick }).map_err(|e| Failure::input(e.to_string()))?;
    let shard = a.run.shard()?;
    let fail = |e: forage_lab::LabError| Failure {
        message: e.to_string(),
        code: 1,
    };
    let o = a.run.execute(&plan, &out)?;
    note!(
        "{}: {} runs ({} already done, {} run now in {:.1} s)",
        out.display(),
        o.in_shard,
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    if shard.is_none() {
        let findings = forage_lab::report::regenerate(&out).map_err(fail)?;
        print_findings(&findings)?;
        note!("{}", out.join("report.md").display());
    }
    Ok(())
}

fn run_strategies(a: Args) -> Result<(), Failure> {
    let quick = a.quick || std::env::var_os("FORAGE_STRATEGIES_QUICK").is_some_and(|v| v == "1");
    let opts = strategies::Options {
        reps: a.reps.unwrap_or(20),
        scale_reps: a.scale_reps,
        strategies: match &a.strategies {
            Some(s) => forage_lab::compare::parse_strategies(s).map_err(Failure::input)?,
            None => Vec::new(),
        },
        quick,
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results/strategies"));
    let plan = strategies::plan(&opts).map_err(|e| Failure::input(e.to_string()))?;
    let o = a.run.execute(&plan, &out)?;
    note!(
        "{}: {} runs ({} already done, {} run now in {:.1} s)",
        out.display(),
        o.in_shard,
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    if a.run.shard()?.is_none() {
        let (_, lines) = strategies::write_report(&out).map_err(|e| Failure::runtime(e.to_string()))?;
        for l in lines {
            outln!("{l}")?;
        }
        note!("{}", out.join("report.md").display());
    }
    Ok(())
}

fn run_lerman(a: Args) -> Result<(), Failure> {
    let mut opts = if a.quick {
        forage_lab::lerman::Options::quick()
    } else {
        forage_lab::lerman::Options::full()
    };
    if let Some(r) = a.reps {
        opts.reps = r;
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("results/lerman"));
    super::sweep::check_folder(&out)?;
    let plan = forage_lab::lerman::plan(&opts).map_err(|e| Failure::input(e.to_string()))?;
    let fail = |e: forage_lab::LabError| Failure::runtime(e.to_string());
    let elapsed = forage_lab::lerman::execute(&plan, &opts, &out, None).map_err(fail)?;
    note!("{}: {} runs in {elapsed:.1} s", out.display(), plan.runs.len());
    for c in forage_lab::lerman::write_report(&out).map_err(fail)? {
        outln!("{}: {} ({})", c.claim, c.verdict, c.evidence)?;
    }
    note!("{}", out.join("report.md").display());
    Ok(())
}
