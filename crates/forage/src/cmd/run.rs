//! `forage run`: one mission, printed as a table or as JSON.

use crate::{table, Failure};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in (see `forage list`)
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Override the scenario's seed
    #[arg(long)]
    seed: Option<u64>,
    /// Print the full report as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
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
}

pub fn run(a: Args) -> Result<(), Failure> {
    let mut sc = super::load(&a.scenario)?;
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    let mut sim = super::build(&a.scenario, sc)?;
    super::set_threads(&mut sim, a.threads)?;
    let report = if a.record.is_some() || a.html.is_some() {
        if a.record_every == 0 {
            return Err(Failure::input("--record-every must be at least 1"));
        }
        forage_scenario::limits::Cost::of(sim.scenario())
            .check_replay(a.record_every, &forage_scenario::limits::Limits::current())
            .map_err(|m| Failure::input(format!("{}: {m}", a.scenario)))?;
        let opts = forage_view::replay::RecordOptions {
            every: a.record_every,
        };
        let bytes = forage_view::replay::record_run(&mut sim, opts);
        let written = |m: String| Failure { message: m, code: 1 };
        if let Some(p) = &a.record {
            forage_view::write_atomic(p, &bytes).map_err(written)?;
            eprintln!("wrote replay {} ({} bytes)", p.display(), bytes.len());
        }
        if let Some(p) = &a.html {
            let title = format!("{} (seed {})", sim.scenario().name, sim.scenario().seed);
            let page = forage_view::html::replay_page(&bytes, &title);
            forage_view::write_atomic(p, page.as_bytes()).map_err(written)?;
            eprintln!("wrote HTML replay {} ({} bytes)", p.display(), page.len());
        }
        sim.report()
    } else {
        sim.run()
    };
    let text = if a.json {
        let mut s = serde_json::to_string_pretty(&report).map_err(|e| Failure {
            message: format!("cannot encode the report: {e}"),
            code: 1,
        })?;
        s.push('\n');
        s
    } else {
        table::report(sim.scenario(), &report)
    };
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let mut out = std::io::stdout().lock();
    // A closed pipe (e.g. `| head`) is not an error worth a message.
    let _ = out.write_all(text.as_bytes());
    Ok(())
}
