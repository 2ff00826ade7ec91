//! `forage sweep SWEEP.toml`: run a parameter sweep (see docs/experiments.md).

use crate::Failure;
use forage_lab::engine::exec::{self, Options};
use forage_lab::engine::plan::{self, Shard};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The sweep file
    sweep: PathBuf,
    /// Results folder (default: results/NAME, NAME the sweep's name)
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    run: RunArgs,
    /// Print the runs (key and seed) without running them
    #[arg(long)]
    dry_run: bool,
}

/// How a planned set of runs is executed; shared by `sweep` and `experiment`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Finish an interrupted run: only the keys not yet in the folder
    #[arg(long)]
    resume: bool,
    /// With --resume: go on even if manifest.json is missing or damaged
    /// (the results' plan cannot be checked; rows whose key and seed match
    /// this plan are kept)
    #[arg(long, requires = "resume")]
    force: bool,
    /// Run only shard K of N (1 <= K <= N); combine shards with `forage merge`
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads (default: one per core)
    #[arg(long)]
    threads: Option<usize>,
    /// Also write runs, robots, robot_states (and series) as .parquet beside
    /// the CSVs (a build with the `parquet` feature)
    #[arg(long)]
    parquet: bool,
}

/// Refuses, before anything runs, a results folder in which two of the
/// files a study writes lead to one file (say `robots.csv` is a link to
/// `runs.csv`): one would replace the other.
pub fn check_folder(out: &std::path::Path) -> Result<(), Failure> {
    use forage_lab::engine::results::{MANIFEST, ROBOTS, ROBOT_STATES, RUNS, SERIES};
    let tables = [RUNS, ROBOTS, ROBOT_STATES, SERIES];
    let mut names: Vec<String> = tables.iter().map(|t| t.to_string()).collect();
    names.extend(tables.iter().map(|t| t.replace(".csv", ".parquet")));
    names.extend([MANIFEST.to_string(), "report.md".to_string()]);
    let paths: Vec<std::path::PathBuf> = names.iter().map(|n| out.join(n)).collect();
    let outputs: Vec<(&str, Option<&std::path::Path>, bool)> = names
        .iter()
        .zip(&paths)
        .map(|(n, p)| (n.as_str(), Some(p.as_path()), false))
        .collect();
    crate::out::distinct(&outputs)
}

/// Takes the lock of results folder `out` (making the folder) for this
/// command, so no second forage writes there while it runs; another
/// holder is a run-time failure naming the folder and its pid. A lock left
/// by a process that was killed is taken over with a warning.
pub fn lock_folder(out: &std::path::Path) -> Result<forage_lab::engine::lock::FolderLock, Failure> {
    let lock =
        forage_lab::engine::lock::FolderLock::take(out).map_err(|e| Failure::runtime(e.to_string()))?;
    if let Some(holder) = lock.took_over() {
        warn!(
            "{}: took over the lock left by {holder}, which ended without releasing it; its unfinished runs are run again with --resume",
            out.display()
        );
    }
    Ok(lock)
}

/// Refuses Parquet output, asked for by `option` (`--parquet`, `--series
/// FILE.parquet`), in a forage built without it.
pub fn check_parquet(asked: bool, option: &str) -> Result<(), Failure> {
    if asked && !forage_lab::engine::table::PARQUET {
        return Err(Failure::input(format!(
            "{option}: this forage was built without Parquet support; rebuild it with `--features parquet` (e.g. `cargo install --path crates/forage --features parquet`)"
        )));
    }
    Ok(())
}

/// Writes the folder's tables as Parquet when asked.
pub fn write_parquet(asked: bool, out: &std::path::Path) -> Result<(), Failure> {
    if asked {
        let written = forage_lab::engine::export::folder_to_parquet(out).map_err(|e| Failure {
            message: e.to_string(),
            code: 1,
        })?;
        note!("{}: wrote {} Parquet file(s)", out.display(), written.len());
    }
    Ok(())
}

impl RunArgs {
    pub fn shard(&self) -> Result<Option<Shard>, Failure> {
        self.shard
            .as_deref()
            .map(Shard::parse)
            .transpose()
            .map_err(Failure::input)
    }

    /// Executes `plan` into `out` (and writes its Parquet files if asked).
    pub fn execute(&self, plan: &plan::Plan, out: &std::path::Path) -> Result<exec::Outcome, Failure> {
        self.execute_with(out, |opts| exec::execute(plan, opts))
    }

    /// Runs `run` with these options into `out`: warns about the runs it
    /// had to repeat, and writes the Parquet files if asked.
    pub fn execute_with(
        &self,
        out: &std::path::Path,
        run: impl FnOnce(&Options) -> Result<exec::Outcome, forage_lab::LabError>,
    ) -> Result<exec::Outcome, Failure> {
        check_parquet(self.parquet, "--parquet")?;
        check_folder(out)?;
        let options = Options {
            out: out.to_path_buf(),
            shard: self.shard()?,
            resume: self.resume,
            force: self.force,
            progress: !crate::out::quiet(),
            threads: self.threads,
        };
        let o = run(&options).map_err(|e| Failure {
            message: e.to_string(),
            code: 1,
        })?;
        if !o.repaired.is_empty() {
            let (k, why) = &o.repaired[0];
            warn!(
                "{}: {} run(s) had damaged or missing rows and were run again (first: {k}: {why})",
                out.display(),
                o.repaired.len()
            );
        }
        write_parquet(self.parquet, out)?;
        Ok(o)
    }
}

pub fn run(a: Args) -> Result<(), Failure> {
    let plan = forage_lab::studies::sweep::load_sweep(&a.sweep).map_err(|d| Failure::input(d.to_string()))?;
    let shard = a.run.shard()?;
    if a.dry_run {
        for r in plan
            .runs
            .iter()
            .filter(|r| shard.is_none_or(|s| s.contains(&r.key)))
        {
            outln!("{}\t{}", r.key, r.seed)?;
        }
        return Ok(());
    }
    let out = a.out.unwrap_or_else(|| PathBuf::from("results").join(&plan.name));
    let _lock = lock_folder(&out)?;
    let o = a.run.execute(&plan, &out)?;
    note!(
        "{}: {} runs in this {} ({} already done, {} run now in {:.1} s)",
        out.display(),
        o.in_shard,
        if shard.is_some() { "shard" } else { "sweep" },
        o.already_done,
        o.ran,
        o.elapsed_s
    );
    Ok(())
}
