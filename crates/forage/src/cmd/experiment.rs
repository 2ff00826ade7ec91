//! `forage experiment thesis`: the dissertation's chapter 4 with statistics.

use crate::Failure;
use forage_lab::exec::{self, Options};
use forage_lab::plan::Shard;
use forage_lab::thesis::{self, Finding, Verdict};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The experiment: `thesis` (E1-E5 of the dissertation's chapter 4)
    #[arg(value_parser = ["thesis"])]
    name: String,
    /// Seeds per configuration
    #[arg(long, default_value_t = 30)]
    reps: u64,
    /// Results folder
    #[arg(long, default_value = "results/thesis")]
    out: PathBuf,
    /// Finish an interrupted run: only the keys not yet in the folder
    #[arg(long)]
    resume: bool,
    /// Run only shard K of N; `forage merge` the shards, which also writes the report
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads (default: one per core)
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
    /// Testing: a shrunken configuration (max_time 300 s, E5 sizes 1, 3, 6)
    #[arg(long, hide = true)]
    quick: bool,
}

pub fn print_findings(findings: &[Finding]) {
    for f in findings {
        let v = match f.verdict {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "not resolved",
        };
        println!("{}: {v} ({})", f.claim, f.evidence);
    }
}

pub fn run(a: Args) -> Result<(), Failure> {
    let quick = a.quick || std::env::var_os("FORAGE_THESIS_QUICK").is_some_and(|v| v == "1");
    let plan =
        thesis::plan(thesis::Options { reps: a.reps, quick }).map_err(|e| Failure::input(e.to_string()))?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(Failure::input)?;
    let fail = |e: forage_lab::LabError| Failure {
        message: e.to_string(),
        code: 1,
    };
    let o = exec::execute(
        &plan,
        &Options {
            out: a.out.clone(),
            shard,
            resume: a.resume,
            progress: !a.quiet,
            threads: a.threads,
        },
    )
    .map_err(fail)?;
    eprintln!(
        "{}: {} runs ({} already done, {} run now in {:.1} s)",
        a.out.display(),
        o.in_shard,
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    if shard.is_none() {
        let findings = forage_lab::report::regenerate(&a.out).map_err(fail)?;
        print_findings(&findings);
        eprintln!("{}", a.out.join("report.md").display());
    }
    Ok(())
}
