//! `forage experiment thesis`: the dissertation's chapter 4 with statistics.

use crate::Failure;
use forage_lab::thesis::{self, Finding, Verdict};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The experiment: `thesis` (E1-E5 of the dissertation's chapter 4)
    #[arg(value_parser = ["thesis"])]
    name: String,
    /// Seeds per configuration (the report checks its verdicts at half of them)
    #[arg(long, default_value_t = thesis::DEFAULT_REPS)]
    reps: u64,
    /// Results folder
    #[arg(long, default_value = "results/thesis")]
    out: PathBuf,
    #[command(flatten)]
    run: super::sweep::RunArgs,
    /// Testing: a shrunken configuration (max_time 300 s, two factor cells, E5 sizes 1, 3, 6)
    #[arg(long, hide = true)]
    quick: bool,
}

pub fn print_findings(findings: &[Finding]) -> Result<(), Failure> {
    for f in findings {
        let v = match f.verdict {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "not resolved",
        };
        outln!("{}: {v} ({})", f.claim, f.evidence)?;
    }
    Ok(())
}

pub fn run(a: Args) -> Result<(), Failure> {
    let quick = a.quick || std::env::var_os("FORAGE_THESIS_QUICK").is_some_and(|v| v == "1");
    let plan =
        thesis::plan(thesis::Options { reps: a.reps, quick }).map_err(|e| Failure::input(e.to_string()))?;
    let shard = a.run.shard()?;
    let fail = |e: forage_lab::LabError| Failure {
        message: e.to_string(),
        code: 1,
    };
    let o = a.run.execute(&plan, &a.out)?;
    note!(
        "{}: {} runs ({} already done, {} run now in {:.1} s)",
        a.out.display(),
        o.in_shard,
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    if shard.is_none() {
        let findings = forage_lab::report::regenerate(&a.out).map_err(fail)?;
        print_findings(&findings)?;
        note!("{}", a.out.join("report.md").display());
    }
    Ok(())
}
