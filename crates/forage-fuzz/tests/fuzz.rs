//! The fuzzer as part of the test suite: every corpus file through its
//! reader, then a bounded run of mutants (10,000 scenarios and replays,
//! 5,000 overlays, 500 output paths) with the counting allocator
//! installed. The long run is
//! `cargo run --release -p forage-fuzz -- --mutants 1000000`.

use forage_fuzz::{alloc, run_one, Config, Corpus, Target};
use std::time::Duration;

#[global_allocator]
static ALLOC: alloc::Counting = alloc::Counting;

/// Generous for a debug build on a shared two-core machine.
const BUDGET: Duration = Duration::from_secs(5);
const ALLOC_LIMIT: usize = 256 << 20;

fn bounded(target: Target, mutants: u64, seed: u64) {
    alloc::set_ceiling(alloc::live() + (2usize << 30));
    let corpus = Corpus::shipped();
    let cfg = Config {
        target,
        mutants,
        seed,
        budget: BUDGET,
        alloc_limit: ALLOC_LIMIT,
        failures: Some(std::env::temp_dir().join("forage-fuzz-failures")),
        report_every: 0,
    };
    let s = forage_fuzz::run(&cfg, &corpus);
    eprintln!(
        "{}: {} mutants, {} accepted, slowest {:?}, largest allocation {} bytes, {:.1} s",
        target.name(),
        s.inputs,
        s.accepted,
        s.slowest,
        s.peak_alloc,
        s.elapsed.as_secs_f64()
    );
    assert_eq!(s.inputs, mutants);
    // The mutants reach past the refusals: some are accepted and built.
    assert!(s.accepted > 0, "no mutant was accepted");
    let failures: Vec<String> = s
        .failures
        .iter()
        .map(|f| {
            format!(
                "{} {} (case {}, from {}): {}",
                f.target.name(),
                f.kind,
                f.case,
                f.seed_file,
                f.detail
            )
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn scenario_mutants() {
    bounded(Target::Scenario, 10_000, 11);
}

#[test]
fn replay_mutants() {
    bounded(Target::Replay, 10_000, 12);
}

#[test]
fn overlay_mutants() {
    bounded(Target::Overlay, 5_000, 13);
}

#[test]
fn output_mutants() {
    bounded(Target::Output, 500, 14);
}

/// The output target's setups end as `forage_scenario::output` promises:
/// a file, a link to a file and a dangling link are written (through the
/// link); a folder, a link to one, a missing or non-folder parent and a
/// link loop are refused; a producer that fails is refused everywhere.
#[cfg(unix)]
#[test]
fn each_output_setup_is_written_or_refused_as_promised() {
    use forage_fuzz::output::SETUPS;
    let written = ["nothing", "a file", "a link to a file", "a dangling link"];
    // A read-only file is written by root and refused to anyone else: the
    // fuzz promises hold either way, so it is left out here.
    for (s, setup) in SETUPS
        .iter()
        .enumerate()
        .filter(|(_, s)| **s != "a read-only file")
    {
        for writer in 0..3u8 {
            let input = [s as u8, writer, 0, b'a', b'b', b'c', b'\n'];
            let (r, _, _) = run_one(Target::Output, &input);
            let expected = writer < 2 && written.contains(setup);
            assert_eq!(r, Ok(expected), "{setup}, writer {writer}");
        }
    }
}

/// Each corpus file (seeds and saved regressions) through its reader, as
/// an ordinary test: no panic, within budget and allocation limit.
#[test]
fn the_corpus_runs_clean() {
    let corpus = Corpus::shipped();
    for target in [Target::Scenario, Target::Replay, Target::Overlay, Target::Output] {
        for (name, bytes) in corpus.seeds(target) {
            let (r, took, grew) = run_one(target, bytes);
            assert!(r.is_ok(), "{name}: {r:?}");
            assert!(took < BUDGET, "{name}: took {took:?}");
            assert!(grew < ALLOC_LIMIT, "{name}: allocated {grew} bytes");
        }
    }
}
