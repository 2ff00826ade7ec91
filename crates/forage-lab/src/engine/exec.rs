//! Running a plan: in parallel, appending results as runs finish,
//! resumable, one shard at a time if asked; and merging shard folders.

use super::plan::{Plan, Run, Shard};
use super::results::{self, Appender, Manifest, Rows};
use crate::LabError;
use forage_core::{Report, Simulation};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct Options {
    pub out: PathBuf,
    pub shard: Option<Shard>,
    /// Finish the results already in `out` instead of refusing to touch them.
    pub resume: bool,
    /// Resume even without a readable `manifest.json` (the plan the results
    /// belong to cannot be checked then).
    pub force: bool,
    /// Show a progress bar (it stays hidden anyway when stderr is not a terminal).
    pub progress: bool,
    /// Worker threads; `None` = one per core.
    pub threads: Option<usize>,
}

/// What a call to [`execute`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Runs in this shard (the whole plan without a shard).
    pub in_shard: usize,
    /// Runs found finished in `out` before starting.
    pub already_done: usize,
    /// Runs carried out now.
    pub ran: usize,
    /// Runs found in `out` whose rows were damaged or incomplete, run again
    /// now: (key, what was wrong).
    pub repaired: Vec<(String, String)>,
    pub elapsed_s: f64,
}

/// Runs one run of a plan.
pub fn run_one(plan: &Plan, run: &Run) -> Result<Report, String> {
    let g = &plan.groups[run.group];
    let mut sc = forage_scenario::parse_str(&g.text, &g.origin).map_err(|d| d.to_string())?;
    sc.seed = run.seed;
    let mut sim = Simulation::new(sc)
        .map_err(|e| forage_scenario::build_diagnostic(&g.text, &g.origin, &e).to_string())?;
    Ok(sim.run())
}

/// Kind names and FSA state names, the time series' columns.
pub type SeriesNames = (Vec<String>, Vec<String>);

/// The kind and FSA state names of the time series when any of the plan's
/// scenarios asks for one (`output.every`): the union over the scenarios,
/// in order of first appearance, so one `series.csv` header fits every run.
pub fn series_names(plan: &Plan) -> Result<Option<SeriesNames>, LabError> {
    let (mut kinds, mut states, mut asked) = (Vec::new(), Vec::new(), false);
    for g in &plan.groups {
        let sc = forage_scenario::parse_str(&g.text, &g.origin)?;
        if sc.output.every.is_some() {
            asked = true;
            let (k, s) = super::series::names(&sc);
            super::series::union(&mut kinds, &k);
            super::series::union(&mut states, &s);
        }
    }
    Ok(asked.then_some((kinds, states)))
}

/// Refuses a folder written with another version of the output formats.
fn check_schema(dir: &Path, m: &Manifest) -> Result<(), LabError> {
    if m.schema_version != results::SCHEMA_VERSION {
        return Err(LabError::new(format!(
            "{} was written by a forage with output format version {}; this one writes version {}: rerun it into a new folder",
            dir.display(),
            m.schema_version,
            results::SCHEMA_VERSION
        )));
    }
    Ok(())
}

/// Runs every run of `plan` in its shard that `opts.out` does not already
/// hold, writing `runs.csv`, `robots.csv`, `robot_states.csv`,
/// `series.csv` (when a scenario sets `output.every`) and `manifest.json`
/// there.
pub fn execute(plan: &Plan, opts: &Options) -> Result<Outcome, LabError> {
    let out = &opts.out;
    std::fs::create_dir_all(out).map_err(|e| LabError::io(out, e))?;
    let threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mine: Vec<&Run> = plan
        .runs
        .iter()
        .filter(|r| opts.shard.is_none_or(|s| s.contains(&r.key)))
        .collect();
    let mut manifest = Manifest::new(plan, opts.shard.map(|s| s.to_string()), mine.len(), threads);
    let header = results::run_header(&plan.label_columns, &plan.param_columns);
    let series = series_names(plan)?;
    let series_header = series
        .as_ref()
        .map_or(Vec::new(), |(k, s)| results::series_header(k, s));
    let (mut rows, repaired) = earlier_rows(opts, &mut manifest, &header, &series_header, &mine)?;
    rows.series_header = series_header.clone();
    // Start from clean files: whole rows only, each key once.
    let order: Vec<String> = plan.runs.iter().map(|r| r.key.clone()).collect();
    results::write_sorted(out, &header, &rows, &order)?;
    manifest.runs_done = rows.runs.len();
    manifest.write(out)?;

    let pending: Vec<&Run> = mine
        .iter()
        .copied()
        .filter(|r| !rows.runs.contains_key(&r.key))
        .collect();
    let already_done = mine.len() - pending.len();
    let start = Instant::now();
    let bar = progress(opts.progress, mine.len(), already_done);
    let ran = run_pending(plan, &pending, out, series.as_ref(), threads, &bar);
    bar.finish_and_clear();
    let (ran, failures) = ran?;
    let elapsed = start.elapsed().as_secs_f64();

    // Final order: the plan's.
    let mut rows = results::read_rows(out)?;
    rows.series_header = series_header;
    for (k, _) in rows.incomplete() {
        rows.forget(&k);
    }
    results::write_sorted(out, &header, &rows, &order)?;
    manifest.runs_done = rows.runs.len();
    manifest.complete = manifest.runs_done == mine.len();
    manifest.elapsed_s += elapsed;
    manifest.write(out)?;
    if !failures.is_empty() {
        return Err(LabError::new(format!(
            "{} run(s) failed (the others are saved):\n{}",
            failures.len(),
            failures.join("\n")
        )));
    }
    Ok(Outcome {
        in_shard: mine.len(),
        already_done,
        ran,
        repaired,
        elapsed_s: elapsed,
    })
}

/// The rows already in `opts.out` that this plan's shard can keep, and the
/// runs whose rows were damaged (to run again). None when the folder holds
/// no results; an error when it holds results and `--resume` was not
/// given, or holds another plan's or another shard's.
fn earlier_rows(
    opts: &Options,
    manifest: &mut Manifest,
    header: &[String],
    series_header: &[String],
    mine: &[&Run],
) -> Result<(Rows, Vec<(String, String)>), LabError> {
    let out = &opts.out;
    let has_results = out.join(results::RUNS).exists()
        || out.join(results::ROBOTS).exists()
        || out.join(results::MANIFEST).exists();
    if !has_results {
        return Ok((Rows::default(), Vec::new()));
    }
    if !opts.resume {
        return Err(LabError::new(format!(
            "{} already holds results; pass --resume to finish them, or choose another --out",
            out.display()
        )));
    }
    let old = match Manifest::read(out) {
        Ok(m) => Some(m),
        Err(_) if opts.force => None,
        Err(e) => {
            return Err(LabError::new(format!(
                "cannot resume: {e}; without it the plan these results belong to cannot be checked (an edited scenario would mix two versions in one result set). Choose another --out, or pass --force to keep the rows whose key and seed match this plan"
            )))
        }
    };
    if let Some(old) = old {
        check_schema(out, &old)?;
        if old.plan_sha256 != manifest.plan_sha256 {
            return Err(LabError::new(format!(
                "{} holds results of a different plan (`{}`); choose another --out",
                out.display(),
                old.name
            )));
        }
        if old.shard != manifest.shard {
            return Err(LabError::new(format!(
                "{} holds shard {} but this is shard {}",
                out.display(),
                old.shard.as_deref().unwrap_or("(none)"),
                manifest.shard.as_deref().unwrap_or("(none)")
            )));
        }
        manifest.elapsed_s = old.elapsed_s;
    }
    let mut rows = results::read_rows(out)?;
    if !rows.runs.is_empty() && rows.run_header != header {
        return Err(LabError::new(format!(
            "{}: its columns differ from this plan's",
            out.join(results::RUNS).display()
        )));
    }
    if !rows.series_header.is_empty() && rows.series_header != series_header {
        return Err(LabError::new(format!(
            "{}: its columns differ from this plan's",
            out.join(results::SERIES).display()
        )));
    }
    // Keep only this plan's keys of this shard, with this plan's seeds.
    let want: HashMap<&str, u64> = mine.iter().map(|r| (r.key.as_str(), r.seed)).collect();
    let seed_col = rows.run_header.iter().position(|h| h == "seed");
    rows.runs.retain(|k, row| {
        want.get(k.as_str()).is_some_and(|&seed| {
            seed_col
                .and_then(|c| row.get(c))
                .and_then(|v| v.parse::<u64>().ok())
                == Some(seed)
        })
    });
    let runs = &rows.runs;
    rows.robots.retain(|k, _| runs.contains_key(k));
    rows.robot_states.retain(|k, _| runs.contains_key(k));
    rows.series.retain(|k, _| runs.contains_key(k));
    // A run counts as done only if all its rows are whole: the others run again.
    let repaired = rows.incomplete();
    for (k, _) in &repaired {
        rows.forget(k);
    }
    Ok((rows, repaired))
}

static ANALYSIS_PROGRESS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Whether a report's analysis may draw a progress bar on stderr (it stays
/// hidden anyway when stderr is not a terminal); the CLI's `-q` turns it off.
pub fn set_analysis_progress(show: bool) {
    ANALYSIS_PROGRESS.store(show, std::sync::atomic::Ordering::Relaxed);
}

/// A progress bar of `steps` analysis steps on stderr, hidden when
/// switched off or when stderr is not a terminal.
pub fn analysis_bar(steps: usize, what: &str) -> ProgressBar {
    if !ANALYSIS_PROGRESS.load(std::sync::atomic::Ordering::Relaxed) {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(steps as u64), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b.set_message(what.to_string());
    b
}

/// A progress bar over the shard's runs (hidden unless asked for).
fn progress(show: bool, runs: usize, done: usize) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(runs as u64), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b.set_position(done as u64);
    b
}

/// Runs `pending` on `threads` workers, appending each finished run's rows
/// to the folder's files as it comes in. Returns how many ran and the
/// failures (key: message); a write error stops the appending and is
/// returned.
fn run_pending(
    plan: &Plan,
    pending: &[&Run],
    out: &Path,
    series: Option<&SeriesNames>,
    threads: usize,
    bar: &ProgressBar,
) -> Result<(usize, Vec<String>), LabError> {
    let mut runs_out = Appender::open(&out.join(results::RUNS))?;
    let mut robots_out = Appender::open(&out.join(results::ROBOTS))?;
    let mut states_out = Appender::open(&out.join(results::ROBOT_STATES))?;
    let mut series_out = match series {
        Some(_) => Some(Appender::open(&out.join(results::SERIES))?),
        None => None,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| LabError::new(format!("cannot start worker threads: {e}")))?;
    let (tx, rx) = std::sync::mpsc::channel::<(&Run, Result<Report, String>)>();
    let mut failures: Vec<String> = Vec::new();
    let mut write_error: Option<LabError> = None;
    let mut ran = 0usize;
    std::thread::scope(|s| {
        s.spawn(move || {
            pool.install(|| {
                pending.par_iter().for_each_with(tx, |tx, r| {
                    let _ = tx.send((r, run_one(plan, r)));
                })
            })
        });
        for (run, res) in rx {
            match res {
                Ok(report) => {
                    if write_error.is_some() {
                        continue;
                    }
                    // Per-run rows first: a run counts as done once its run row is in.
                    let w = match (&mut series_out, series) {
                        (Some(f), Some((k, s))) => f.append(&results::series_rows(run, &report, k, s)),
                        _ => Ok(()),
                    }
                    .and_then(|_| states_out.append(&results::robot_state_rows(run, &report)))
                    .and_then(|_| robots_out.append(&results::robot_rows(run, &report)))
                    .and_then(|_| runs_out.append(&results::run_row(plan, run, &report)));
                    if let Err(e) = w {
                        write_error = Some(e);
                    }
                    ran += 1;
                }
                Err(m) => failures.push(format!("{}: {m}", run.key)),
            }
            bar.inc(1);
        }
    });
    match write_error {
        Some(e) => Err(e),
        None => Ok((ran, failures)),
    }
}

/// Combines shard folders into `out`: every key of the plan present exactly
/// once, or an error naming the missing and duplicated keys.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Manifest, LabError> {
    if dirs.is_empty() {
        return Err(LabError::new("name at least one results folder to merge"));
    }
    let first = Manifest::read(&dirs[0])?;
    let mut all = Rows::default();
    let mut from: std::collections::HashMap<String, PathBuf> = Default::default();
    let mut dups: Vec<String> = Vec::new();
    let mut elapsed = 0.0;
    for d in dirs {
        let m = Manifest::read(d)?;
        if m.plan_sha256 != first.plan_sha256 {
            return Err(LabError::new(format!(
                "{} holds a different plan (`{}`, {}) from {} (`{}`, {})",
                d.display(),
                m.name,
                &m.plan_sha256[..12],
                dirs[0].display(),
                first.name,
                &first.plan_sha256[..12]
            )));
        }
        check_schema(d, &m)?;
        elapsed += m.elapsed_s;
        let rows = results::read_rows(d)?;
        let broken = rows.incomplete();
        if !broken.is_empty() {
            let (k, why) = &broken[0];
            return Err(LabError::new(format!(
                "{}: {} run(s) have damaged or missing rows (first: {k}: {why}); finish that folder with --resume first",
                d.display(),
                broken.len()
            )));
        }
        if all.run_header.is_empty() {
            all.run_header = rows.run_header.clone();
        } else if !rows.run_header.is_empty() && rows.run_header != all.run_header {
            return Err(LabError::new(format!("{}: runs.csv columns differ", d.display())));
        }
        if all.series_header.is_empty() {
            all.series_header = rows.series_header.clone();
        } else if !rows.series_header.is_empty() && rows.series_header != all.series_header {
            return Err(LabError::new(format!(
                "{}: series.csv columns differ",
                d.display()
            )));
        }
        for (k, row) in rows.runs {
            if let Some(prev) = from.get(&k) {
                dups.push(format!("{k} (in {} and {})", prev.display(), d.display()));
                continue;
            }
            from.insert(k.clone(), d.clone());
            if let Some(r) = rows.robots.get(&k) {
                all.robots.insert(k.clone(), r.clone());
            }
            if let Some(r) = rows.robot_states.get(&k) {
                all.robot_states.insert(k.clone(), r.clone());
            }
            if let Some(r) = rows.series.get(&k) {
                all.series.insert(k.clone(), r.clone());
            }
            all.runs.insert(k, row);
        }
    }
    let known: HashSet<&str> = first.keys.iter().map(|k| k.as_str()).collect();
    let strays: Vec<&String> = all.runs.keys().filter(|k| !known.contains(k.as_str())).collect();
    let missing: Vec<&String> = first.keys.iter().filter(|k| !all.runs.contains_key(*k)).collect();
    let mut problems = Vec::new();
    let list = |v: Vec<String>| {
        let n = v.len();
        let mut s: Vec<String> = v.into_iter().take(10).collect();
        if n > 10 {
            s.push(format!("... and {} more", n - 10));
        }
        s.join("\n  ")
    };
    if !dups.is_empty() {
        dups.sort();
        problems.push(format!(
            "{} key(s) present more than once:\n  {}",
            dups.len(),
            list(dups)
        ));
    }
    if !missing.is_empty() {
        problems.push(format!(
            "{} key(s) missing:\n  {}",
            missing.len(),
            list(missing.iter().map(|s| s.to_string()).collect())
        ));
    }
    if !strays.is_empty() {
        problems.push(format!(
            "{} key(s) not in the plan:\n  {}",
            strays.len(),
            list(strays.iter().map(|s| s.to_string()).collect())
        ));
    }
    if !problems.is_empty() {
        return Err(LabError::new(format!("cannot merge: {}", problems.join("\n"))));
    }
    std::fs::create_dir_all(out).map_err(|e| LabError::io(out, e))?;
    results::write_sorted(out, &all.run_header, &all, &first.keys)?;
    let mut m = first.clone();
    m.shard = None;
    m.runs_in_shard = m.runs_total;
    m.runs_done = all.runs.len();
    m.complete = true;
    m.elapsed_s = elapsed;
    m.merged_from = dirs.iter().map(|d| d.display().to_string()).collect();
    m.write(out)?;
    Ok(m)
}
