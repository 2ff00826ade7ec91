//! A fuzzer for forage's input formats that runs on stable Rust: proptest
//! strategies mutate the shipped scenarios, recorded replays and MissionLab
//! overlays (bytes and structure: values, lines, tables, records, header
//! fields, statements), and each mutant goes through the same code
//! `forage validate` / `forage view` / `forage import` run. A fourth
//! target writes output files over whatever stands at their path
//! ([`output`]).
//!
//! A mutant *fails* when it
//! - panics (anywhere: loader, validator, world building, a few steps, the
//!   replay decoder, drawing);
//! - takes longer than the per-input budget (a hang; far beyond it the
//!   watchdog stops the process, saving the input first);
//! - allocates more than the allocation limit above what was live before
//!   it (with the counting allocator of [`alloc`] installed) -- scenarios
//!   are validated against small limits ([`fuzz_limits`]), so this checks
//!   that validation's cost estimate really bounds what a build costs;
//! - prints a diagnostic that is not one line free of control characters.
//!
//! `cargo run --release -p forage-fuzz -- --mutants 1000000` runs as long as
//! asked; `cargo test -p forage-fuzz` runs a bounded pass and the corpus.

pub mod alloc;
pub mod mutate;
pub mod output;

use forage_scenario::limits::Limits;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Which reader a mutant is fed to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Parse and validate a scenario; if valid, build it and run a few steps.
    Scenario,
    /// Read a replay; if readable, decode every frame and draw one.
    Replay,
    /// Import a MissionLab overlay; if imported, load the scenario, build
    /// it and run a few steps.
    Overlay,
    /// Write an output file over whatever stands at its path (see
    /// [`output`]) and check the disk afterwards.
    Output,
}

impl Target {
    pub fn name(self) -> &'static str {
        match self {
            Target::Scenario => "scenario",
            Target::Replay => "replay",
            Target::Overlay => "overlay",
            Target::Output => "output",
        }
    }
}

/// The size limits scenarios are validated against while fuzzing: small,
/// so that whatever validates builds within the allocation limit and the
/// time budget (on a debug build, on a loaded machine).
pub fn fuzz_limits() -> Limits {
    Limits {
        side: 20_000.0,
        robots: 2_000.0,
        robots_per_start: 2_000.0,
        pucks: 20_000.0,
        homes: 2_000.0,
        obstacles: 200.0,
        steps: 1.0e9,
        memory: 32.0 * 1024.0 * 1024.0,
        replay: 64.0 * 1024.0 * 1024.0,
    }
}

/// Steps a valid scenario is run for.
pub const STEPS: usize = 20;

/// Feeds one input to the scenario loader, as `forage validate` would,
/// then builds it and runs [`STEPS`] steps; whether it was accepted (built).
/// Panics on a broken promise (a diagnostic that is not one safe line).
pub fn scenario_target(bytes: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return false;
    };
    match forage_scenario::parse_str_with(text, "fuzz.toml", &fuzz_limits()) {
        Err(ds) => check_diagnostics(&ds),
        Ok(sc) => match forage_scenario::build_simulation(sc, text, "fuzz.toml") {
            Err(ds) => check_diagnostics(&ds),
            Ok(mut sim) => {
                for _ in 0..STEPS {
                    if sim.ended().is_some() {
                        break;
                    }
                    sim.step();
                }
                let _ = sim.report();
                true
            }
        },
    }
}

fn check_diagnostics(ds: &forage_scenario::Diagnostics) -> bool {
    assert!(!ds.0.is_empty(), "an error without a diagnostic");
    for d in &ds.0 {
        let line = d.to_string();
        assert!(
            !line.contains('\n') && !line.chars().any(forage_core::text::is_unsafe),
            "a diagnostic that is not one safe line: {line:?}"
        );
    }
    false
}

/// Feeds one input to the replay reader, as `forage view` would, then
/// decodes every frame and draws the first and the last; whether it was
/// accepted (read).
pub fn replay_target(bytes: &[u8]) -> bool {
    match forage_view::replay::Replay::from_bytes(bytes.to_vec(), "fuzz.frg") {
        Err(e) => {
            let line = e.to_string();
            assert!(
                !line.contains('\n') && !line.chars().any(forage_core::text::is_unsafe),
                "a replay error that is not one safe line: {line:?}"
            );
            false
        }
        Ok(r) => {
            let mut states = r.states();
            let mut first = None;
            let mut last = None;
            while let Some(s) = states.next_state() {
                if first.is_none() {
                    first = Some(s.clone());
                }
                last = Some(s.clone());
            }
            for f in [first, last].into_iter().flatten() {
                let scene = forage_view::draw::scene(&r.header, &f, &[]);
                let _ = forage_view::draw::to_svg(&scene, 64, "fuzz");
            }
            true
        }
    }
}

/// Feeds one input to the overlay importer, as `forage import` would
/// (bytes that are not UTF-8 read lossily), then loads what it wrote,
/// builds it and runs [`STEPS`] steps; whether it was accepted (imported).
/// Panics on a broken promise: a refusal or warning that is not one safe
/// line naming the file, or an imported scenario that does not load.
pub fn overlay_target(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let opts = forage_scenario::overlay::ImportOptions::new("fuzz", 3);
    let one_line = |l: &str| {
        assert!(
            l.starts_with("fuzz.ovl:") && !l.contains('\n') && !l.chars().any(forage_core::text::is_unsafe),
            "an overlay message that is not one safe line naming the file: {l:?}"
        );
    };
    match forage_scenario::overlay::import_with(&text, "fuzz.ovl", &opts, &fuzz_limits()) {
        Err(es) => {
            assert!(!es.is_empty(), "a refusal without a message");
            es.iter().for_each(|e| one_line(e));
            false
        }
        Ok(i) => {
            i.warnings.iter().for_each(|w| one_line(w));
            let sc = forage_scenario::parse_str_with(&i.toml, "fuzz.toml", &fuzz_limits())
                .unwrap_or_else(|d| panic!("an imported scenario that does not load: {d}"));
            let mut sim = forage_scenario::build_simulation(sc, &i.toml, "fuzz.toml")
                .unwrap_or_else(|d| panic!("an imported scenario that does not build: {d}"));
            for _ in 0..STEPS {
                if sim.ended().is_some() {
                    break;
                }
                sim.step();
            }
            true
        }
    }
}

/// The seeds mutants are made from.
pub struct Corpus {
    pub scenarios: Vec<(String, Vec<u8>)>,
    pub replays: Vec<(String, Vec<u8>)>,
    pub overlays: Vec<(String, Vec<u8>)>,
    pub outputs: Vec<(String, Vec<u8>)>,
}

impl Corpus {
    /// Every shipped scenario, the deliberately bad scenarios of the
    /// scenario crate's tests, this crate's regression inputs, replays
    /// (short recordings made now, version 2, and the committed version-1
    /// references), and overlays: the shipped ones, the scenario crate's
    /// test overlays and this crate's.
    pub fn shipped() -> Corpus {
        let mut scenarios: Vec<(String, Vec<u8>)> = forage_scenario::builtins()
            .iter()
            .map(|b| (format!("{}.toml", b.name), b.text.as_bytes().to_vec()))
            .collect();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        scenarios.extend(read_dir(&root.join("../forage-scenario/tests/bad")));
        scenarios.extend(read_dir(&root.join("corpus/scenario")));
        let mut replays = Vec::new();
        for (name, every, until) in [("e1-homogeneous", 10, 120.0), ("example-events", 25, 400.0)] {
            replays.push((format!("{name}.frg"), record(name, every, until)));
        }
        replays.extend(
            read_dir(&root.join("../forage-view/tests/reference")).filter(|(n, _)| n.ends_with(".frg")),
        );
        replays.extend(read_dir(&root.join("corpus/replay")));
        let mut overlays: Vec<(String, Vec<u8>)> = read_dir(&root.join("../../scenarios/overlays")).collect();
        overlays.extend(read_dir(&root.join("../forage-scenario/tests/overlays")));
        overlays.extend(read_dir(&root.join("corpus/overlay")));
        let mut outputs = output::seeds();
        outputs.extend(read_dir(&root.join("corpus/output")));
        Corpus {
            scenarios,
            replays,
            overlays,
            outputs,
        }
    }

    pub fn seeds(&self, t: Target) -> &[(String, Vec<u8>)] {
        match t {
            Target::Scenario => &self.scenarios,
            Target::Replay => &self.replays,
            Target::Overlay => &self.overlays,
            Target::Output => &self.outputs,
        }
    }
}

/// A recording of a built-in scenario up to `until` seconds.
pub fn record(name: &str, every: u32, until: f64) -> Vec<u8> {
    let b = forage_scenario::builtin(name).expect("a built-in scenario");
    let sc = forage_scenario::parse_str(b.text, name).expect("it validates");
    let mut sim = forage_core::Simulation::new(sc).expect("it builds");
    let mut rec = forage_view::replay::Recorder::new(&sim, forage_view::replay::RecordOptions { every });
    while sim.ended().is_none() && sim.time() < until {
        sim.step();
        rec.observe(&sim);
    }
    rec.finish(&sim)
}

fn read_dir(dir: &Path) -> impl Iterator<Item = (String, Vec<u8>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.sort();
    files.into_iter().filter(|p| p.is_file()).filter_map(|p| {
        Some((
            p.file_name()?.to_string_lossy().into_owned(),
            std::fs::read(&p).ok()?,
        ))
    })
}

/// How a run is done.
#[derive(Clone, Debug)]
pub struct Config {
    pub target: Target,
    pub mutants: u64,
    /// Seeds the mutation stream: the same seed makes the same mutants.
    pub seed: u64,
    /// An input taking longer than this is a hang; ten times this, the
    /// watchdog stops the process.
    pub budget: Duration,
    /// Bytes an input may allocate above what was live before it (checked
    /// only when [`alloc::Counting`] is the global allocator).
    pub alloc_limit: usize,
    /// Where failing inputs are written (none: not written).
    pub failures: Option<PathBuf>,
    /// Print a line every this many mutants (0: never).
    pub report_every: u64,
}

/// One failing input.
#[derive(Clone, Debug)]
pub struct Failure {
    pub target: Target,
    /// Which seed file it was made from, and its number in the run.
    pub seed_file: String,
    pub case: u64,
    pub kind: &'static str,
    pub detail: String,
    pub input: Vec<u8>,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub inputs: u64,
    /// Inputs the reader accepted (valid scenarios built and stepped,
    /// replays decoded), as opposed to refused with a message.
    pub accepted: u64,
    pub failures: Vec<Failure>,
    pub slowest: Duration,
    pub peak_alloc: usize,
    pub elapsed: Duration,
}

/// Runs one input through `target`, catching a panic; what it cost.
pub fn run_one(target: Target, input: &[u8]) -> (Result<bool, String>, Duration, usize) {
    let before = alloc::live();
    alloc::reset_peak();
    let t = Instant::now();
    let r = panic::catch_unwind(AssertUnwindSafe(|| match target {
        Target::Scenario => scenario_target(input),
        Target::Replay => replay_target(input),
        Target::Overlay => overlay_target(input),
        Target::Output => output::target(input),
    }));
    let took = t.elapsed();
    let grew = alloc::peak().saturating_sub(before);
    let r = r.map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())
    });
    (r, took, grew)
}

/// Runs `cfg.mutants` mutants of `corpus`'s seeds through the target.
pub fn run(cfg: &Config, corpus: &Corpus) -> Stats {
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};

    let seeds = corpus.seeds(cfg.target);
    assert!(!seeds.is_empty(), "no seeds for {}", cfg.target.name());
    let plans = mutate::plans(cfg.target, seeds);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&cfg.seed.to_le_bytes());
    seed_bytes[8] = cfg.target as u8;
    let mut runner = TestRunner::new_with_rng(
        PtConfig {
            failure_persistence: None,
            ..PtConfig::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let strategy = mutate::strategy(cfg.target, seeds.len());

    // The watchdog: an input far past its budget is stopped with the process.
    let current: Arc<Mutex<(u64, Vec<u8>)>> = Arc::new(Mutex::new((0, Vec::new())));
    let started_ms = Arc::new(AtomicU64::new(u64::MAX));
    let done = Arc::new(AtomicBool::new(false));
    let origin = Instant::now();
    let dog = {
        let (current, started_ms, done) = (current.clone(), started_ms.clone(), done.clone());
        let (hard, failures, target) = (cfg.budget * 10, cfg.failures.clone(), cfg.target);
        std::thread::spawn(move || {
            while !done.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(50));
                let s = started_ms.load(Ordering::Relaxed);
                if s != u64::MAX && origin.elapsed().as_millis() as u64 > s + hard.as_millis() as u64 {
                    let (case, input) = current.lock().map(|c| c.clone()).unwrap_or_default();
                    let saved = failures
                        .as_ref()
                        .and_then(|d| save(d, target, "hang", case, &input).ok())
                        .map_or(String::new(), |p| format!(", saved as {}", p.display()));
                    eprintln!(
                        "forage-fuzz: {} input {case} has run over {:?}: a hang{saved}",
                        target.name(),
                        hard
                    );
                    std::process::exit(70);
                }
            }
        })
    };
    alloc::set_running(match cfg.target {
        Target::Scenario => "a scenario mutant",
        Target::Replay => "a replay mutant",
        Target::Overlay => "an overlay mutant",
        Target::Output => "an output mutant",
    });

    let quiet = panic::take_hook();
    panic::set_hook(Box::new(|_| {}));
    let t0 = Instant::now();
    let mut stats = Stats::default();
    for case in 0..cfg.mutants {
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let m = tree.current();
        let input = mutate::apply(&plans, &m);
        if let Ok(mut c) = current.lock() {
            *c = (case, input.clone());
        }
        started_ms.store(origin.elapsed().as_millis() as u64, Ordering::Relaxed);
        let (r, took, grew) = run_one(cfg.target, &input);
        started_ms.store(u64::MAX, Ordering::Relaxed);
        stats.inputs += 1;
        stats.slowest = stats.slowest.max(took);
        stats.peak_alloc = stats.peak_alloc.max(grew);
        let mut fail = |kind: &'static str, detail: String| {
            stats.failures.push(Failure {
                target: cfg.target,
                seed_file: seeds[m.seed % seeds.len()].0.clone(),
                case,
                kind,
                detail,
                input: input.clone(),
            })
        };
        match r {
            Ok(true) => stats.accepted += 1,
            Ok(false) => {}
            Err(msg) => fail("panic", msg),
        }
        if took > cfg.budget {
            fail(
                "hang",
                format!("took {took:?}, over the budget of {:?}", cfg.budget),
            );
        }
        if alloc::installed() && grew > cfg.alloc_limit {
            fail(
                "allocation",
                format!("allocated {} bytes, over the limit of {}", grew, cfg.alloc_limit),
            );
        }
        if cfg.report_every > 0 && (case + 1) % cfg.report_every == 0 {
            eprintln!(
                "forage-fuzz: {}: {} mutants, {} accepted, {} failures, slowest {:?}, {:.0} s",
                cfg.target.name(),
                case + 1,
                stats.accepted,
                stats.failures.len(),
                stats.slowest,
                t0.elapsed().as_secs_f64()
            );
        }
    }
    panic::set_hook(quiet);
    done.store(true, Ordering::Relaxed);
    let _ = dog.join();
    if let Some(dir) = &cfg.failures {
        for f in &stats.failures {
            let _ = save(dir, f.target, f.kind, f.case, &f.input);
        }
    }
    stats.elapsed = t0.elapsed();
    stats
}

/// Writes a failing input to `dir/TARGET-KIND-CASE`.
pub fn save(dir: &Path, target: Target, kind: &str, case: u64, input: &[u8]) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let ext = match target {
        Target::Scenario => "toml",
        Target::Replay => "frg",
        Target::Overlay => "ovl",
        Target::Output => "bin",
    };
    let p = dir.join(format!("{}-{kind}-{case}.{ext}", target.name()));
    forage_scenario::output::write(&p, input).map_err(|e| std::io::Error::new(e.kind, e.to_string()))?;
    Ok(p)
}
