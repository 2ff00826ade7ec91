//! `forage compare`: common layouts per replicate, the statistics it uses
//! (checked against independent computations), and the analysis of a real
//! small comparison.

use forage_core::Simulation;
use forage_lab::analysis::stats;
use forage_lab::engine::exec::{self, Options as ExecOptions};
use forage_lab::studies::compare::{self, compare_arms, Compare, Measure, Obs, Options};
use forage_lab::studies::report;
use forage_lab::studies::strategies::Strategies;
use proptest::prelude::*;

type Points = Vec<(f64, f64)>;

fn opts(claims: &[&str], teams: &[u64], reps: u64) -> Options {
    Options {
        scenario: "e1-homogeneous".into(),
        strategies: Vec::new(),
        claims: claims
            .iter()
            .map(|c| compare::parse_claims(c).unwrap()[0].clone())
            .collect(),
        teams: teams.to_vec(),
        reps,
    }
}

/// Every configuration of one replicate gets the same seed, hence the same
/// world: the puck layout and the robot start poses depend on the seed and
/// replicate only, never on the allocation settings.
#[test]
fn every_arm_of_a_replicate_sees_the_same_layout() {
    let plan = compare::plan(&opts(&["global", "none", "4"], &[], 3)).unwrap();
    assert_eq!(plan.groups.len(), compare::all_strategies().len() * 3);
    let mut seen_seeds = Vec::new();
    for rep in 1..=3 {
        let runs: Vec<_> = plan.runs.iter().filter(|r| r.rep == rep).collect();
        assert_eq!(runs.len(), plan.groups.len());
        let seed = runs[0].seed;
        seen_seeds.push(seed);
        let mut layout: Option<(Points, Points)> = None;
        for r in runs {
            assert_eq!(r.seed, seed, "{} has another seed", r.key);
            let g = &plan.groups[r.group];
            let mut sc = forage_scenario::parse_str(&g.text, &g.origin).unwrap();
            sc.seed = r.seed;
            let sim = Simulation::new(sc).unwrap();
            let w = sim.world();
            let pucks: Vec<(f64, f64)> = w.pucks.iter().map(|p| (p.pos.x, p.pos.y)).collect();
            let robots: Vec<(f64, f64)> = w.robots.iter().map(|p| (p.pos.x, p.pos.y)).collect();
            match &layout {
                None => layout = Some((pucks, robots)),
                Some((p0, r0)) => {
                    assert_eq!(&pucks, p0, "{}: another puck layout", r.key);
                    assert_eq!(&robots, r0, "{}: other start poses", r.key);
                }
            }
        }
    }
    seen_seeds.dedup();
    assert_eq!(seen_seeds.len(), 3, "replicates must differ");
    // Keys stay distinct, so results are still one row per configuration.
    let keys: std::collections::BTreeSet<_> = plan.runs.iter().map(|r| r.key.clone()).collect();
    assert_eq!(keys.len(), plan.runs.len());
}

#[test]
fn bad_options_get_messages_naming_the_option() {
    let e = compare::parse_teams("4..2").unwrap_err();
    assert!(e.contains("--team `4..2`") && e.contains("empty"), "{e}");
    assert!(compare::parse_teams("0")
        .unwrap_err()
        .contains("at least 1 robot"));
    assert!(compare::parse_teams("2,x")
        .unwrap_err()
        .contains("`x` is not a team size"));
    assert!(compare::parse_teams("2,2").unwrap_err().contains("listed twice"));
    assert_eq!(compare::parse_teams("2..4,8").unwrap(), vec![2, 3, 4, 8]);
    let e = compare::parse_strategies("max_priority,bogus").unwrap_err();
    assert!(
        e.contains("unknown strategy `bogus`") && e.contains("`max_priority`"),
        "{e}"
    );
    assert!(compare::parse_claims("global,far").unwrap_err().contains("`far`"));
    // A value the scenario rejects is reported with the scenario's message.
    let mut o = opts(&["-3"], &[], 2);
    let e = compare::plan(&o).unwrap_err().to_string();
    assert!(e.contains("allocation.claims"), "{e}");
    o.claims.clear();
    o.scenario = "no-such-world".into();
    let e = compare::plan(&o).unwrap_err().to_string();
    assert!(e.contains("no-such-world") && e.contains("forage list"), "{e}");
    o.scenario = "e1-homogeneous".into();
    o.reps = 0;
    assert!(compare::plan(&o).unwrap_err().to_string().contains("--reps"));
}

fn obs(rep: u64, value: f64, finished: bool) -> Obs {
    Obs { rep, value, finished }
}

/// Censored runs are never counted as finished: a run that did not
/// deliver every puck loses to any that did, two unfinished runs decide
/// nothing, and the test is then the sign test over the decided pairs.
#[test]
fn censored_pairs_are_scored_by_what_is_certain() {
    let a = vec![
        obs(1, 100.0, true),
        obs(2, 300.0, false),
        obs(3, 300.0, false),
        obs(4, 120.0, true),
        obs(5, 90.0, true),
    ];
    let b = vec![
        obs(1, 300.0, false),
        obs(2, 200.0, true),
        obs(3, 300.0, false),
        obs(4, 150.0, true),
        obs(5, 80.0, true),
    ];
    let p = compare_arms(&a, &b, Measure::Completion, 300.0);
    assert_eq!(p.test, "paired sign (censoring-aware)");
    assert_eq!((p.a_better, p.b_better, p.undecided), (2, 2, 1));
    assert!((p.p - stats::sign_test_p(2, 4)).abs() < 1e-12);
    // Restricted differences: -200, +100, 0, -30, +10.
    assert!((p.diff - (-120.0 / 5.0)).abs() < 1e-9);
    // Replicates only one arm ran are not paired.
    let p = compare_arms(&a[..2], &b, Measure::Completion, 300.0);
    assert_eq!(p.pairs, 2);
    // For throughput higher is better.
    let hi = vec![obs(1, 5.0, true), obs(2, 6.0, true), obs(3, 7.0, true)];
    let lo = vec![obs(1, 4.0, true), obs(2, 4.5, true), obs(3, 6.0, true)];
    let p = compare_arms(&hi, &lo, Measure::Throughput, f64::NAN);
    assert_eq!((p.a_better, p.b_better, p.test), (3, 0, "paired t"));
    assert!(p.diff > 0.0);
}

proptest! {
    /// Without censoring the comparison is the paired t-test of the
    /// differences, antisymmetric in its arms, and its counts of better pairs mirror each other.
    #[test]
    fn uncensored_comparison_is_the_paired_t_test(
        xs in proptest::collection::vec((1.0f64..1000.0, 1.0f64..1000.0), 2..30)
    ) {
        let a: Vec<Obs> = xs.iter().enumerate().map(|(i, x)| obs(i as u64, x.0, true)).collect();
        let b: Vec<Obs> = xs.iter().enumerate().map(|(i, x)| obs(i as u64, x.1, true)).collect();
        let ab = compare_arms(&a, &b, Measure::Completion, f64::NAN);
        let ba = compare_arms(&b, &a, Measure::Completion, f64::NAN);
        let (xa, xb): (Vec<f64>, Vec<f64>) = xs.iter().copied().unzip();
        let p = stats::paired_t(&xa, &xb).p;
        prop_assert_eq!(ab.test, "paired t");
        prop_assert!((ab.p - p).abs() < 1e-12 || (ab.p.is_nan() && p.is_nan()));
        prop_assert!((ab.p - ba.p).abs() < 1e-12 || ab.p.is_nan());
        prop_assert!((ab.diff + ba.diff).abs() < 1e-9);
        prop_assert_eq!(ab.a_better, ba.b_better);
    }
}

/// A real comparison on E1 (claims global vs none, 2 team sizes, 3
/// replicates): one row per run, each block ranked by its means, every
/// pair tested once, the report and plot written.
#[test]
fn a_small_comparison_runs_ranks_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let plan = compare::plan(&opts(&["global", "none"], &[2, 3], 3)).unwrap();
    let out = dir.path().join("c");
    exec::execute(
        &plan,
        &ExecOptions {
            out: out.clone(),
            shard: None,
            resume: false,
            force: false,
            progress: false,
            threads: Some(2),
        },
    )
    .unwrap();
    let (an, rendered) = report::<Compare>(&out).unwrap();
    assert_eq!(an.blocks.len(), 2);
    let arms = compare::all_strategies().len() * 2;
    for b in &an.blocks {
        assert_eq!(b.arms.len(), arms);
        assert_eq!(b.pairs.len(), arms * (arms - 1) / 2);
        for w in b.ranking.windows(2) {
            assert!(b.arms[w[0]].summary.mean <= b.arms[w[1]].summary.mean);
        }
        for a in &b.arms {
            assert_eq!(a.obs.len(), 3);
            // The mean is the runs' mean (all E1 runs finish well inside max_time).
            assert_eq!(a.finished, 3);
            let m = a.obs.iter().map(|o| o.value).sum::<f64>() / 3.0;
            assert!((a.summary.mean - m).abs() < 1e-9);
        }
    }
    assert_eq!(an.blocks[0].robots, Some(2));
    assert_eq!(
        an.comparisons,
        an.blocks.iter().map(|b| b.pairs.len()).sum::<usize>()
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## e1-homogeneous, 2 robots") && md.contains("common random numbers"),
        "{md}"
    );
    assert!(out.join("compare-e1-homogeneous.svg").is_file());
    assert!(out.join("compare-e1-homogeneous.png").is_file());
    let text = rendered.terminal;
    assert!(
        text.contains("e1-homogeneous, 3 robots — completion time"),
        "{text}"
    );
    assert!(text.contains("claims=none") && text.contains("3/3"), "{text}");
}

/// The strategies experiment, tiny: every block of the plan comes back as
/// a ranked block, seeds are shared within each replicate across
/// strategies and team sizes, and the report has every section and plot.
#[test]
fn strategies_quick_plan_runs_and_reports() {
    use forage_lab::studies::strategies;
    let opts = strategies::Options {
        reps: 2,
        scale_reps: 1,
        strategies: Vec::new(),
        quick: true,
    };
    let plan = strategies::plan(&opts).unwrap();
    let s = compare::all_strategies().len();
    // E1, E4 (homogeneous) + E5 at 1-3 robots, 2 reps; scale-100, 1 rep.
    assert_eq!(plan.runs.len(), (2 + 3) * s * 2 + s);
    for r in &plan.runs {
        let same: Vec<_> = plan
            .runs
            .iter()
            .filter(|q| q.rep == r.rep && plan.groups[q.group].scenario == plan.groups[r.group].scenario)
            .collect();
        assert!(same.iter().all(|q| q.seed == r.seed), "{}", r.key);
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    exec::execute(
        &plan,
        &ExecOptions {
            out: out.clone(),
            shard: None,
            resume: false,
            progress: false,
            threads: Some(2),
            force: false,
        },
    )
    .unwrap();
    let (a, rendered) = report::<Strategies>(&out).unwrap();
    let an = a.comparison;
    let lines: Vec<&str> = rendered.terminal.lines().collect();
    let names: Vec<&str> = an.blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "E1 homogeneous",
            "E4 homogeneous",
            "E5, 1 robot",
            "E5, 2 robots",
            "E5, 3 robots",
            "scale-100"
        ]
    );
    let scale = an.blocks.last().unwrap();
    assert_eq!(scale.measure, Measure::Completion);
    assert_eq!(scale.robots, Some(100));
    // 20 s cannot finish 864 pucks: every scale run is censored, none
    // counted as finished, and no pair can be decided.
    for a in &scale.arms {
        assert_eq!(a.finished, 0, "{}", a.arm);
    }
    for p in &scale.pairs {
        assert_eq!((p.a_better, p.b_better, p.p), (0, 0, 1.0));
    }
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("interference, max_priority: per-robot rate")),
        "{lines:?}"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for want in [
        "## Summary: rankings",
        "## Interference (Lerman & Galstyan 2002)",
        "## Other measures",
        "| E5, 3 robots |",
    ] {
        assert!(md.contains(want), "missing {want}");
    }
    for f in [
        "strategies-e1-e4.svg",
        "strategies-e5.svg",
        "strategies-gn.svg",
        "strategies-scale-100.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
}
