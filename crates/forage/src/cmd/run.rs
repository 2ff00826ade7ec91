//! `forage run`: one mission, printed as a table or as JSON.

use crate::{table, Failure};
use forage_core::world::PuckState;
use forage_core::Simulation;
use forage_view::replay::{RecordOptions, Recorder};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in (see `forage list`)
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Override the scenario's seed
    #[arg(long)]
    seed: Option<u64>,
    /// Set a scenario field, e.g. `--set robots.count=8 --set max_time=900`
    /// (repeatable; the path and value are checked like a sweep's)
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<String>,
    /// Print the full report as JSON on stdout instead of the table
    #[arg(long, conflicts_with = "summary")]
    json: bool,
    /// Print only the mission lines (no per-robot table)
    #[arg(long)]
    summary: bool,
    /// Threads for the per-robot pass (default: every core); results are
    /// identical for any count, and teams under 1024 robots use one
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Write a replay of the run to FILE (docs/replay-format.md)
    #[arg(long, value_name = "FILE")]
    record: Option<std::path::PathBuf>,
    /// Record a frame every K steps (with --record and --html)
    #[arg(long, value_name = "K", default_value_t = 1)]
    record_every: u32,
    /// Write a self-contained HTML replay to FILE (opens in any browser)
    #[arg(long, value_name = "FILE")]
    html: Option<std::path::PathBuf>,
    /// Write the time series to FILE (CSV, or Parquet if it ends in .parquet):
    /// a row every `[output] every` seconds of the scenario (10 s if it sets
    /// none), see docs/data.md
    #[arg(long, value_name = "FILE")]
    series: Option<std::path::PathBuf>,
}

/// Seconds between time-series samples when `--series` is given and the
/// scenario has no `[output] every`.
pub const DEFAULT_SERIES_EVERY: f64 = 10.0;

pub fn run(a: Args) -> Result<(), Failure> {
    crate::out::distinct(&[
        ("--record", a.record.as_deref(), false),
        ("--html", a.html.as_deref(), false),
        ("--series", a.series.as_deref(), false),
    ])?;
    if let Some(p) = &a.series {
        super::sweep::check_parquet(
            forage_lab::engine::table::is_parquet(p),
            &format!("--series {}", p.display()),
        )?;
    }
    let mut loaded = super::load_with_sets(&a.scenario, &a.set)?;
    let sc = &mut loaded.scenario;
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    if a.series.is_some() && sc.output.every.is_none() {
        sc.output.every = Some(DEFAULT_SERIES_EVERY.max(sc.dt));
    }
    let mut sim = loaded.build()?;
    super::set_threads(&mut sim, a.threads)?;
    let recording = a.record.is_some() || a.html.is_some();
    if recording && a.record_every == 0 {
        return Err(Failure::input("--record-every must be at least 1"));
    }
    if recording {
        forage_scenario::limits::Cost::of(sim.scenario())
            .check_replay(a.record_every, &forage_scenario::limits::Limits::current())
            .map_err(|m| Failure::input(format!("{}: {m}", a.scenario)))?;
    }
    let mut recorder = recording.then(|| {
        Recorder::new(
            &sim,
            RecordOptions {
                every: a.record_every,
            },
        )
    });
    run_with_progress(&mut sim, recorder.as_mut());
    let report = sim.report();
    if let Some(rec) = recorder {
        let bytes = rec.finish(&sim);
        if let Some(p) = &a.record {
            crate::out::write_file(p, &bytes)?;
            note!("wrote replay {} ({} bytes)", p.display(), bytes.len());
        }
        if let Some(p) = &a.html {
            let title = format!("{} (seed {})", sim.scenario().name, sim.scenario().seed);
            let page = forage_view::html::replay_page(&bytes, &title);
            crate::out::write_file(p, page.as_bytes())?;
            note!("wrote HTML replay {} ({} bytes)", p.display(), page.len());
        }
    }
    let text = if a.json {
        let mut s = serde_json::to_string_pretty(&report)
            .map_err(|e| Failure::runtime(format!("cannot encode the report: {e}")))?;
        s.push('\n');
        s
    } else {
        let homes = sim.world().homes.len();
        let mut s = table::header(&report, homes);
        if !a.summary {
            s.push_str(&table::robots(&report));
        }
        s.push_str(&table::summary(sim.scenario(), &report));
        s
    };
    if let (Some(p), Some(series)) = (&a.series, &report.series) {
        forage_lab::engine::series::table(series)
            .write(p)
            .map_err(|e| Failure {
                message: e.to_string(),
                code: 1,
            })?;
        note!(
            "wrote time series {} ({} rows)",
            p.display(),
            series.samples.len()
        );
    }
    for w in &report.warnings {
        warn!("{w}");
    }
    crate::out::print(&text)
}

/// Runs the mission to its end (feeding the recorder every step when there
/// is one). A progress bar of simulated time appears on stderr once the run
/// has taken a second, if stderr is a terminal and `-q` is not given; the
/// steps taken are the same either way.
fn run_with_progress(sim: &mut Simulation, mut recorder: Option<&mut Recorder>) {
    let started = Instant::now();
    // FORAGE_PROGRESS_AFTER_MS changes the one-second delay (the tests use 0).
    let delay = std::env::var("FORAGE_PROGRESS_AFTER_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map_or(Duration::from_secs(1), Duration::from_millis);
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    let mut shown = false;
    let max_time = sim.scenario().max_time;
    // About 0.2 M robot-steps between looks at the clock.
    let chunk = (200_000 / sim.world().robots.len().max(1)).max(1) as u64;
    while sim.ended().is_none() {
        match recorder.as_deref_mut() {
            Some(rec) => {
                for _ in 0..chunk {
                    if sim.ended().is_some() {
                        break;
                    }
                    sim.step();
                    rec.observe(sim);
                }
            }
            None => {
                sim.advance(chunk);
            }
        }
        if !shown && started.elapsed() >= delay && crate::out::progress_wanted() {
            shown = true;
            bar.set_length((max_time * 10.0).round() as u64);
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {msg}, ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        if shown {
            let w = sim.world();
            let delivered = w
                .pucks
                .iter()
                .filter(|p| matches!(p.state, PuckState::Delivered(_)))
                .count();
            bar.set_message(format!(
                "t = {:.1} / {max_time} s, {delivered}/{} pucks delivered",
                sim.time(),
                w.pucks.len()
            ));
            bar.set_position((sim.time() * 10.0).round() as u64);
        }
    }
    bar.finish_and_clear();
}
