//! `forage compare SCENARIO`: allocation strategies side by side on one
//! world, paired by replicate, ranked with confidence intervals and tested
//! (see docs/experiments.md).

use crate::Failure;
use forage_lab::studies::compare::{self, Compare, Options};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file or a built-in name
    scenario: String,
    /// Strategies to compare, comma-separated (default: every strategy)
    #[arg(long, value_name = "A,B,...")]
    strategies: Option<String>,
    /// Claims settings to cross with the strategies: `global`, `none` or a
    /// range in metres, comma-separated (default: the scenario's)
    #[arg(long, value_name = "C,...")]
    claims: Option<String>,
    /// Team sizes: e.g. `6`, `2..16`, `2,4,8` (default: the scenario's)
    #[arg(long, value_name = "SIZES")]
    team: Option<String>,
    /// Replicates (layouts) per configuration; every strategy gets the same ones
    #[arg(long, default_value_t = 10)]
    reps: u64,
    /// Keep runs.csv, robots.csv, report.md and the plots in this folder
    /// (resumable with --resume); without it they go to a temporary folder
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    run: super::sweep::RunArgs,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let opts = Options {
        scenario: a.scenario.clone(),
        strategies: match &a.strategies {
            Some(s) => compare::parse_strategies(s).map_err(Failure::input)?,
            None => Vec::new(),
        },
        claims: match &a.claims {
            Some(s) => compare::parse_claims(s).map_err(Failure::input)?,
            None => Vec::new(),
        },
        teams: match &a.team {
            Some(s) => compare::parse_teams(s).map_err(Failure::input)?,
            None => Vec::new(),
        },
        reps: a.reps,
    };
    let plan = compare::plan(&opts).map_err(|e| Failure::input(e.to_string()))?;
    if a.run.shard()?.is_some() && a.out.is_none() {
        return Err(Failure::input(
            "--shard needs --out (a shard's results are merged later)",
        ));
    }
    let fail = |e: forage_lab::LabError| Failure::runtime(e.to_string());
    let (dir, temporary) = match &a.out {
        Some(d) => (d.clone(), None),
        None => {
            let t = std::env::temp_dir().join(format!("forage-compare-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&t);
            (t.clone(), Some(t))
        }
    };
    let result = (|| {
        let _lock = super::sweep::lock_folder(&dir)?;
        let o = a.run.execute(&plan, &dir)?;
        if a.run.shard()?.is_some() {
            eprintln!(
                "{}: {} runs in this shard ({} run now)",
                dir.display(),
                o.in_shard,
                o.ran
            );
            return Ok(());
        }
        let (_, r) = forage_lab::studies::report::<Compare>(&dir).map_err(fail)?;
        crate::out::print(&r.terminal)?;
        note!(
            "{} runs ({} already done, {} run now in {:.1} s)",
            o.in_shard,
            o.already_done,
            o.ran,
            o.elapsed_s
        );
        if a.out.is_some() {
            note!("{}", dir.join("report.md").display());
        }
        Ok(())
    })();
    if let Some(t) = temporary {
        let _ = std::fs::remove_dir_all(t);
    }
    result
}
