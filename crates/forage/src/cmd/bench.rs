//! `forage bench`: step throughput of the scale scenarios, one child
//! process per (scenario, threads) so each peak-memory figure is its own.

use crate::Failure;
use forage_core::scenario::{AuctionKind, Strategy};
use serde::{Deserialize, Serialize};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The fixed set, smallest first.
const CASES: [&str; 5] = [
    "scale-100",
    "scale-1000",
    "scale-10000",
    "scale-dense-10000",
    "scale-100000",
];

#[derive(clap::Args)]
pub struct Args {
    /// Steps to time per case (after building the world)
    #[arg(long, default_value_t = 1000)]
    steps: u64,
    /// Thread counts to compare, e.g. `1,2`
    #[arg(long, value_delimiter = ',', default_values_t = [1, 2])]
    threads: Vec<usize>,
    /// Scenarios to run instead of the fixed scale set (names or paths)
    #[arg(long, value_delimiter = ',')]
    cases: Vec<String>,
    /// Allocation strategies to time each case with (`allocation.strategy`
    /// values, e.g. `max_priority,auction`; default: each case's own)
    #[arg(long, value_delimiter = ',')]
    strategies: Vec<String>,
    /// Set a scenario field in every case, as `forage run --set` does, e.g.
    /// `--set allocation.auction.method="bertsekas"` to time Bertsekas's
    /// auction (the strategy column then reads `auction-bertsekas`)
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<String>,
    /// Run this many copies of each case at the same time, each in its own
    /// process (one row each). `--threads 1 --concurrent 2` runs two
    /// single-thread missions side by side: what they lose against one
    /// alone is the machine's limit (shared cores, caches, memory), not the code's
    #[arg(long, default_value_t = 1, value_name = "N")]
    concurrent: usize,
    /// Print the results as JSON instead of a table
    #[arg(long)]
    json: bool,
    /// Run one case in this process and print its JSON line (used by the parent)
    #[arg(long, hide = true)]
    one: Option<String>,
}

#[derive(Serialize, Deserialize)]
struct Row {
    scenario: String,
    strategy: String,
    robots: usize,
    pucks: usize,
    threads: usize,
    steps: u64,
    build_s: f64,
    step_s: f64,
    robot_steps_per_s: f64,
    steps_per_s: f64,
    ns_per_robot_step: f64,
    /// Peak resident memory of the process (VmHWM), KiB.
    peak_rss_kib: Option<u64>,
    /// How many copies of the case ran at the same time (`--concurrent`).
    #[serde(default = "one_at_a_time")]
    concurrent: usize,
}

fn one_at_a_time() -> usize {
    1
}

pub fn run(a: Args) -> Result<(), Failure> {
    if let Some(case) = &a.one {
        let threads = a.threads.first().copied().unwrap_or(1);
        let row = one(
            case,
            a.strategies.first().map(String::as_str),
            &a.set,
            threads,
            a.steps,
        )?;
        let line = serde_json::to_string(&row).map_err(|e| Failure::runtime(e.to_string()))?;
        return outln!("{line}");
    }
    if a.threads.contains(&0) {
        return Err(Failure::input("--threads: thread counts must be at least 1"));
    }
    if !(1..=64).contains(&a.concurrent) {
        return Err(Failure::input(format!(
            "--concurrent: must be 1 to 64 copies at once, not {}",
            a.concurrent
        )));
    }
    if let Some(bad) = a.strategies.iter().find(|s| Strategy::from_name(s).is_none()) {
        let names: Vec<&str> = Strategy::ALL.iter().map(|s| s.name()).collect();
        return Err(Failure::input(format!(
            "--strategies: unknown strategy `{bad}`; expected one of {}",
            names.join(", ")
        )));
    }
    // `None`: the case's own strategy.
    let strategies: Vec<Option<&str>> = match a.strategies.is_empty() {
        true => vec![None],
        false => a.strategies.iter().map(|s| Some(s.as_str())).collect(),
    };
    let cases: Vec<String> = if a.cases.is_empty() {
        CASES.iter().map(|s| s.to_string()).collect()
    } else {
        a.cases.clone()
    };
    if let (false, Some(first)) = (a.set.is_empty(), cases.first()) {
        // A wrong --set fails here, once, with the loader's message.
        super::load_with_sets(first, &a.set)?;
    }
    let myself = crate::myself()?;
    let exe = std::path::PathBuf::from(&myself[0]);
    let mut rows = Vec::new();
    for case in &cases {
        for (&strategy, &t) in strategies
            .iter()
            .flat_map(|s| a.threads.iter().map(move |t| (s, t)))
        {
            note!(
                "bench: {case}{} on {t} thread(s), {} steps{} ...",
                strategy.map_or(String::new(), |s| format!(" with {s}")),
                a.steps,
                match a.concurrent {
                    1 => String::new(),
                    k => format!(", {k} copies at once"),
                }
            );
            let mut cmd = Command::new(&exe);
            cmd.args(&myself[1..]);
            cmd.args([
                "bench",
                "--one",
                case,
                "--threads",
                &t.to_string(),
                "--steps",
                &a.steps.to_string(),
            ]);
            if let Some(s) = strategy {
                cmd.args(["--strategies", s]);
            }
            for s in &a.set {
                cmd.args(["--set", s]);
            }
            cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
            // Start every copy, then wait for each in turn.
            let children = (0..a.concurrent)
                .map(|_| cmd.spawn())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| Failure {
                    message: format!("cannot run {}: {e}", exe.display()),
                    code: 1,
                })?;
            for child in children {
                let out = child.wait_with_output().map_err(|e| Failure {
                    message: format!("cannot run {}: {e}", exe.display()),
                    code: 1,
                })?;
                if !out.status.success() {
                    // The child's own `error: ` prefixes go: ours is added once.
                    let child = String::from_utf8_lossy(&out.stderr);
                    let child: Vec<&str> = child
                        .lines()
                        .map(|l| l.strip_prefix("error: ").unwrap_or(l))
                        .collect();
                    return Err(Failure {
                        message: format!("bench case {case} failed:\n{}", child.join("\n")),
                        code: out.status.code().unwrap_or(1).clamp(1, 255) as u8,
                    });
                }
                let mut row: Row = serde_json::from_slice(&out.stdout).map_err(|e| Failure {
                    message: format!("bench case {case}: bad child output: {e}"),
                    code: 1,
                })?;
                row.concurrent = a.concurrent;
                rows.push(row);
            }
        }
    }
    if a.json {
        let s = serde_json::to_string_pretty(&rows).map_err(|e| Failure {
            message: e.to_string(),
            code: 1,
        })?;
        outln!("{s}")
    } else {
        crate::out::print(&table(&rows))
    }
}

fn one(
    case: &str,
    strategy: Option<&str>,
    sets: &[String],
    threads: usize,
    steps: u64,
) -> Result<Row, Failure> {
    let mut loaded = super::load_with_sets(case, sets)?;
    if let Some(s) = strategy.and_then(Strategy::from_name) {
        // Only the strategy changes: claims and parameters stay the case's.
        loaded.scenario.allocation.strategy = s;
    }
    let strategy = strategy_label(&loaded.scenario.allocation);
    let t0 = Instant::now();
    let mut sim = loaded.build()?;
    sim.set_threads(threads)
        .map_err(|e| Failure { message: e, code: 1 })?;
    let build_s = t0.elapsed().as_secs_f64();
    let robots = sim.world().robots.len();
    let pucks = sim.world().pucks.len();
    let t1 = Instant::now();
    let done = sim.advance(steps);
    let step_s = t1.elapsed().as_secs_f64().max(1e-9);
    let robot_steps = (robots as u64 * done) as f64;
    Ok(Row {
        scenario: case.to_string(),
        strategy,
        robots,
        pucks,
        threads,
        steps: done,
        build_s,
        step_s,
        robot_steps_per_s: robot_steps / step_s,
        steps_per_s: done as f64 / step_s,
        ns_per_robot_step: step_s * 1e9 / robot_steps.max(1.0),
        peak_rss_kib: peak_rss_kib(),
        concurrent: 1,
    })
}

/// The strategy column: the strategy's name, with the auction's method
/// when it is Bertsekas's.
fn strategy_label(a: &forage_core::scenario::AllocationSpec) -> String {
    match (a.strategy, a.auction.kind) {
        (Strategy::Auction, AuctionKind::Bertsekas) => "auction-bertsekas".to_string(),
        (s, _) => s.name().to_string(),
    }
}

/// VmHWM from /proc (Linux); `None` elsewhere.
fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn table(rows: &[Row]) -> String {
    let mut s = format!(
        "{:<18} {:<17} {:>7} {:>8} {:>7} {:>7} {:>6} {:>14} {:>9} {:>9} {:>10} {:>9}\n",
        "scenario",
        "strategy",
        "robots",
        "pucks",
        "threads",
        "at once",
        "steps",
        "robot-steps/s",
        "steps/s",
        "ns/r-step",
        "peak MiB",
        "build s"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<18} {:<17} {:>7} {:>8} {:>7} {:>7} {:>6} {:>14.3e} {:>9.1} {:>9.1} {:>10} {:>9.2}\n",
            r.scenario,
            r.strategy,
            r.robots,
            r.pucks,
            r.threads,
            r.concurrent,
            r.steps,
            r.robot_steps_per_s,
            r.steps_per_s,
            r.ns_per_robot_step,
            r.peak_rss_kib
                .map_or("n/a".to_string(), |k| format!("{:.1}", k as f64 / 1024.0)),
            r.build_s
        ));
    }
    s
}
