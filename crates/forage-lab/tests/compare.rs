//! `forage compare`: common layouts per replicate, the statistics it uses
//! (checked against independent computations), and the analysis of a real
//! small comparison.

use forage_core::Simulation;
use forage_lab::analysis::fmt::LEVEL;
use forage_lab::analysis::paired::{self, Better, Obs, Side};
use forage_lab::analysis::stats;
use forage_lab::engine::exec::{self, Options as ExecOptions};
use forage_lab::engine::table::Table;
use forage_lab::studies::compare::{self, Compare, Measure, Options};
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

/// A runs table of one block as runs.csv writes it: (arm, rep, completion
/// time or, for a run that did not finish, its end time, finished).
fn runs_table(runs: &[(&str, u64, f64, bool)]) -> Table {
    Table {
        header: [
            "block",
            "arm",
            "rep",
            "end_reason",
            "finished",
            "completion_time_s",
            "end_time_s",
        ]
        .map(String::from)
        .to_vec(),
        rows: runs
            .iter()
            .map(|(arm, rep, t, fin)| {
                vec![
                    "E1".to_string(),
                    arm.to_string(),
                    rep.to_string(),
                    if *fin { "all_delivered" } else { "stalled" }.to_string(),
                    fin.to_string(),
                    if *fin { t.to_string() } else { String::new() },
                    t.to_string(),
                ]
            })
            .collect(),
        damaged: Vec::new(),
    }
}

/// The comparison reads each pair by the lab's paired policy: a strategy
/// that stalls in most runs and is faster in the rest loses on finishing
/// and wins on time, both verdicts in one Holm family, and the report says
/// in words that the time verdict rests on few pairs.
#[test]
fn compare_judges_failure_apart_from_speed() {
    let mut runs = Vec::new();
    for rep in 1..=12u64 {
        let r = rep as f64;
        if rep <= 7 {
            runs.push(("fast", rep, 100.0 + r, true));
            runs.push(("steady", rep, 130.0 + 2.0 * r, true));
        } else {
            runs.push(("fast", rep, 40.0 + r, false));
            runs.push(("steady", rep, 150.0 + r, true));
        }
    }
    // 12 pairs: 5 where only `steady` finished, 7 where both did and `fast`
    // was faster in every one.
    let an = compare::analyse::analyse(&runs_table(&runs)).unwrap();
    let b = &an.blocks[0];
    assert_eq!(b.pairs.len(), 1);
    let p = &b.pairs[0];
    let (fast, steady) = (&b.arms[p.a].arm, &b.arms[p.b].arm);
    // The ranking by restricted means puts `fast` first here.
    assert_eq!((fast.as_str(), steady.as_str()), ("fast", "steady"));
    let f = p.cmp.finishing;
    assert_eq!((f.only_a, f.only_b, f.both), (0, 5, 7));
    // McNemar exact: scipy.stats.binomtest(0, 5).pvalue = 0.0625; Wilcoxon
    // exact on 7 one-sided distinct differences: 2 / 2^7 = 0.015625
    // (scipy.stats.wilcoxon). Holm over the two: 0.03125 and 0.0625.
    assert!((f.p - 0.0625).abs() < 1e-15);
    assert!((p.cmp.time.p() - 0.015625).abs() < 1e-15);
    assert_eq!(an.tests, 2);
    assert!((p.time_holm - 0.03125).abs() < 1e-15 && (p.finishing_holm - 0.0625).abs() < 1e-15);
    assert_eq!(p.verdicts(), (Side::Neither, Side::A));
    let text = compare::render::render_text(&an);
    assert!(
        text.contains("fast faster than steady: on the 7 pairs where both finished"),
        "{text}"
    );
    assert!(
        !text.contains("finishes more"),
        "the finishing test is not significant here: {text}"
    );
    // 5 of 12 is not most runs: no note. With 7 stalls of 12 it is.
    assert!(!text.contains("note:"), "{text}");
    let mut more = runs.clone();
    for r in more
        .iter_mut()
        .filter(|r| r.0 == "fast" && (r.1 == 6 || r.1 == 7))
    {
        r.3 = false;
    }
    let an = compare::analyse::analyse(&runs_table(&more)).unwrap();
    let text = compare::render::render_text(&an);
    assert!(
        text.contains(
            "note: fast did not finish 7 of 12 runs; time is compared on the 5 pairs where both finished"
        ),
        "{text}"
    );
    let mut md = String::new();
    compare::render::write_blocks_md(&mut md, &an);
    assert!(
        md.contains("| Only first / only second finished | Finishing p |"),
        "{md}"
    );
    assert!(
        md.contains("- fast − steady: fast did not finish 7 of 12 runs"),
        "{md}"
    );
}

proptest! {
    /// Without censoring a comparison is the Wilcoxon test of the paired
    /// differences with the paired t interval, the same p whichever arm
    /// comes first, its counts mirrored; no finishing test exists.
    #[test]
    fn uncensored_comparison_is_the_wilcoxon_test(
        xs in proptest::collection::vec((1u32..1000, 1u32..1000), 2..30)
    ) {
        let arm = |f: fn(&(u32, u32)) -> u32| -> Vec<Obs> {
            xs.iter().enumerate().map(|(i, x)| Obs::finished(i as u64, f(x) as f64)).collect()
        };
        let (a, b) = (arm(|x| x.0), arm(|x| x.1));
        let ab = paired::compare(&a, &b, Better::Lower);
        let ba = paired::compare(&b, &a, Better::Lower);
        let (xa, xb): (Vec<f64>, Vec<f64>) = xs.iter().map(|x| (x.0 as f64, x.1 as f64)).unzip();
        let w = stats::wilcoxon(&xa, &xb).p;
        prop_assert!(ab.finishing.p.is_nan());
        prop_assert!(ab.time.p() == w || (ab.time.p().is_nan() && w.is_nan()));
        prop_assert!((ab.time.p() - ba.time.p()).abs() < 1e-12 || ab.time.p().is_nan());
        prop_assert!((ab.time.t.diff - stats::paired_t(&xa, &xb, LEVEL).diff).abs() < 1e-9);
        prop_assert!((ab.time.t.diff + ba.time.t.diff).abs() < 1e-9);
        prop_assert_eq!(ab.time.a_better, ba.time.b_better);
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
    // Every E1 run finishes: no finishing test exists, and a time test
    // wherever two strategies' times differ in some replicate.
    let pairs: Vec<_> = an.blocks.iter().flat_map(|b| &b.pairs).collect();
    assert!(pairs.iter().all(|p| p.cmp.finishing.p.is_nan()));
    assert_eq!(
        an.tests,
        pairs.iter().filter(|p| !p.cmp.time.p().is_nan()).count()
    );
    assert!(an.tests > pairs.len() / 2, "{} of {}", an.tests, pairs.len());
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
            "E5, 3 robots",
            "E5, 6 robots",
            "scale-100"
        ]
    );
    let scale = an.blocks.last().unwrap();
    assert_eq!(scale.measure, Measure::Completion);
    assert_eq!(scale.robots, Some(100));
    // 20 s cannot finish 864 pucks: every scale run is censored, none
    // counted as finished, and no pair can be tested at all.
    for a in &scale.arms {
        assert_eq!(a.finished, 0, "{}", a.arm);
    }
    for p in &scale.pairs {
        assert_eq!((p.cmp.finishing.neither, p.cmp.time.n), (1, 0));
        assert!(p.cmp.finishing.p.is_nan() && p.cmp.time.p().is_nan());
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
