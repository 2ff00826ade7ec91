//! `forage-fuzz`: mutate the shipped scenarios and recorded replays and feed
//! them to forage's readers for as long as asked.
//!
//! ```text
//! cargo run --release -p forage-fuzz -- --mutants 1000000
//! cargo run --release -p forage-fuzz -- --target replay --mutants 50000 --seed 7
//! ```
//!
//! Failing inputs are written to `--failures` (default `fuzz-failures/`);
//! copy one into `crates/forage-fuzz/corpus/TARGET/` once fixed, and the
//! test suite runs it from then on. Exit status: 0 no failure, 1 failures.

use clap::Parser;
use forage_fuzz::{alloc, Config, Corpus, Target};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[global_allocator]
static ALLOC: alloc::Counting = alloc::Counting;

#[derive(Parser)]
#[command(
    name = "forage-fuzz",
    about = "Fuzz forage's scenario loader and replay reader"
)]
struct Args {
    /// Mutants to run per target
    #[arg(long, default_value_t = 100_000)]
    mutants: u64,
    /// `scenario`, `replay`, `overlay`, `output` (output files written over
    /// whatever stands at their path) or `all`
    #[arg(long, default_value = "all")]
    target: String,
    /// Seed of the mutation stream (the same seed makes the same mutants)
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Per-input time budget in milliseconds; over it is a hang (ten times
    /// over, the process stops)
    #[arg(long, default_value_t = 2000)]
    budget_ms: u64,
    /// Bytes one input may allocate above what was live before it
    #[arg(long, default_value_t = 256 << 20)]
    alloc_limit: usize,
    /// Where failing inputs are written
    #[arg(long, default_value = "fuzz-failures")]
    failures: PathBuf,
}

fn main() -> ExitCode {
    let a = Args::parse();
    let targets = match a.target.as_str() {
        "scenario" => vec![Target::Scenario],
        "replay" => vec![Target::Replay],
        "overlay" => vec![Target::Overlay],
        "output" => vec![Target::Output],
        "all" => vec![Target::Scenario, Target::Replay, Target::Overlay, Target::Output],
        other => {
            eprintln!("error: --target {other:?}: expected scenario, replay, overlay, output or all");
            return ExitCode::from(2);
        }
    };
    // Past four times the limit, refuse to allocate at all (the process
    // aborts with a message) rather than exhaust the machine.
    alloc::set_ceiling(alloc::live() + a.alloc_limit.saturating_mul(4).max(1 << 30));
    let corpus = Corpus::shipped();
    let mut failed = 0;
    for target in targets {
        let cfg = Config {
            target,
            mutants: a.mutants,
            seed: a.seed,
            budget: Duration::from_millis(a.budget_ms),
            alloc_limit: a.alloc_limit,
            failures: Some(a.failures.clone()),
            report_every: 10_000,
        };
        let s = forage_fuzz::run(&cfg, &corpus);
        println!(
            "{}: {} mutants of {} seeds, {} accepted, {} failures; slowest {:?}, largest allocation {:.1} MiB, {:.1} s",
            target.name(),
            s.inputs,
            corpus.seeds(target).len(),
            s.accepted,
            s.failures.len(),
            s.slowest,
            s.peak_alloc as f64 / (1 << 20) as f64,
            s.elapsed.as_secs_f64()
        );
        for f in &s.failures {
            println!(
                "  {} {} (case {}, from {}): {}",
                f.target.name(),
                f.kind,
                f.case,
                f.seed_file,
                forage_core::text::escape(&f.detail)
            );
        }
        failed += s.failures.len();
    }
    if failed > 0 {
        println!("failing inputs are in {}", a.failures.display());
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
