//! The thesis report's verdict machinery on constructed results: the
//! stability rule (a verdict stands only when a second, disjoint seed set
//! gives it too), the count of verdicts that differ, and E5's factor table
//! with its G(N) fit and the claim of an optimum near 6.

use forage_lab::engine::data::Data;
use forage_lab::studies::thesis::family::{flips, Family, Judged};
use forage_lab::studies::thesis::verdict::{settle, Verdict};
use forage_lab::studies::thesis::{e5, teams, Labelled};
use std::fmt::Write as _;
use std::path::Path;

const HEADER: &str = "key,experiment,team,layout,sensing,stop,claims,motion,robots.count,rep,completion_time_s,total_foraging_time_s,delivered,end_reason,robots,interference_s,proximity_s,end_time_s";

/// One run row of a constructed `runs.csv` as written before schema
/// version 3 (no `finished` column: `end_reason` says it).
#[allow(clippy::too_many_arguments)]
fn row(
    out: &mut String,
    experiment: &str,
    team: &str,
    cell: [&str; 5],
    robots: u64,
    rep: u64,
    completion: f64,
    total: f64,
    delivered: u64,
) {
    let _ = writeln!(
        out,
        "{experiment}-{team}-{}-{robots}-{rep},{experiment},{team},{},{robots},{rep},{completion:.6},{total:.6},{delivered},all_delivered,{robots},0.0,0.0,{completion:.6}",
        cell.join("-"),
        cell.join(","),
    );
}

const MAIN: [&str; 5] = ["uniform", "15", "global", "global", "forage"];
const CLUSTERED: [&str; 5] = ["clustered", "15", "global", "global", "forage"];

fn labels(cell: [&str; 5]) -> Vec<(String, String)> {
    ["layout", "sensing", "stop", "claims", "motion"]
        .iter()
        .zip(cell)
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn write(dir: &Path, body: &str) -> Data {
    std::fs::write(dir.join("runs.csv"), format!("{HEADER}\n{body}")).unwrap();
    Data::read(dir).unwrap()
}

fn family(data: &Data, reps: (u64, u64)) -> Family {
    Family::new(
        teams::analyse(data, Some(reps)),
        e5::analyse(data, Some(reps)),
        &labels(MAIN),
    )
}

/// Set A = 1..n, set B = n+1..2n, the headline cell MAIN.
fn judged(data: &Data, n: u64) -> Judged {
    Judged {
        full: family(data, (1, n)),
        half: Some(family(data, (n + 1, 2 * n))),
        a_reps: (1, n),
        b_reps: Some((n + 1, 2 * n)),
        a_e5: (1, n),
        b_e5: Some((n + 1, 2 * n)),
    }
}

#[test]
fn settle_keeps_only_verdicts_the_second_set_agrees_with() {
    use Verdict::*;
    for v in [Supported, Contradicted, Inconclusive] {
        assert_eq!(settle(v, Some(v)), v);
        assert_eq!(settle(v, None), v, "no half: shown as computed");
    }
    assert_eq!(settle(Supported, Some(Inconclusive)), Unstable);
    assert_eq!(settle(Inconclusive, Some(Supported)), Unstable);
    assert_eq!(settle(Contradicted, Some(Supported)), Unstable);
}

/// E1 (the dissertation: homogeneous faster) on two disjoint sets of 20
/// constructed seeds. In one cell the homogeneous team is 10 s faster in
/// every replicate: every signed rank is on one side in both sets (exact
/// Wilcoxon p = 2 / 2^20, far below 0.05 after Holm), supported both
/// times. In the other it is faster in set A (replicates 1-20) and slower
/// by as much in set B (21-40): supported on A, contradicted on B, so the
/// rule calls it unstable.
#[test]
fn a_verdict_the_second_seed_set_does_not_repeat_is_unstable() {
    let d = tempfile::tempdir().unwrap();
    let mut body = String::new();
    for rep in 1..=40u64 {
        // Distinct magnitudes within each set (no ties).
        let x = 10.0 + ((rep - 1) % 20) as f64 * 0.01;
        for (cell, sign) in [(MAIN, -1.0), (CLUSTERED, if rep <= 20 { -1.0 } else { 1.0 })] {
            let (hom, het) = (200.0 + sign * x, 200.0);
            row(&mut body, "E1", "homogeneous", cell, 2, rep, hom / 2.0, hom, 20);
            row(&mut body, "E1", "heterogeneous", cell, 2, rep, het / 2.0, het, 20);
        }
    }
    let data = write(d.path(), &body);
    let j = judged(&data, 20);
    assert_eq!(j.full.teams.len(), 1);
    let e = &j.full.teams[0];
    assert_eq!(e.p.id, "E1");
    let main = e.index_of(&labels(MAIN)).unwrap();
    let other = 1 - main;
    assert_eq!(e.cells[other].labels[0].1, "clustered");
    let b = j.half.as_ref().unwrap();
    for m in 0..2 {
        assert_eq!(j.full.verdict(0, main, m), Verdict::Supported);
        assert_eq!(j.verdict(0, main, m), Verdict::Supported);
        assert_eq!(j.headline_verdict(0, m), Verdict::Supported);
        assert_eq!(j.full.verdict(0, other, m), Verdict::Supported);
        assert_eq!(b.verdict(0, other, m), Verdict::Contradicted);
        assert_eq!(j.verdict(0, other, m), Verdict::Unstable);
    }
    // Wilcoxon at 20 pairs, all on one side: exact p = 2 / 2^20; Holm over
    // the factor family's 4 tests multiplies the smallest by 4, over the
    // headline family's 2 (E1's Total and completion in MAIN) by 2.
    let one = 2.0 / f64::powi(2.0, 20);
    assert!((j.full.p_holm(0, main, 0) - 4.0 * one).abs() < 1e-12);
    assert!((j.full.p_headline(0, 0) - 2.0 * one).abs() < 1e-12);
    assert_eq!((j.full.m, j.full.headline_m), (4, 2));
    // The verdicts that differ: the clustered cell's two, of 4.
    let (list, total) = flips(&j.full, b);
    assert_eq!(total, 4);
    assert_eq!(list.len(), 2);
    assert!(list.iter().all(|f| f.cell.starts_with("layout=clustered")
        && f.fewer == Verdict::Supported
        && f.more == Verdict::Contradicted));
}

/// The G(N) of Lerman & Galstyan's model, pucks per second.
fn g(n: f64, a: f64, b: f64, c: f64) -> f64 {
    a * n / (1.0 + b * (n - 1.0) + c * (n - 1.0) * (n - 1.0))
}

/// E5 in three cells on 1-10 robots: one whose throughput follows a G(N)
/// with its optimum at 6 (b = 0.1, c = 0.9 / 35: N_opt = sqrt(1 + 0.9 / c)
/// = 6), one whose throughput grows linearly (no optimum), and the first's
/// curve with one stalled run per seed set. The fit recovers 6 within 0.1 robot and its
/// bootstrap interval holds 6 within 3-8: the dissertation's claim is
/// supported; the linear cell's optimum excludes 6: contradicted; the
/// stalled cell gets no verdict; the table names layout as the deciding
/// factor.
#[test]
fn e5_factor_table_fits_each_cell() {
    let c6 = 0.9 / 35.0;
    let d = tempfile::tempdir().unwrap();
    let mut body = String::new();
    for rep in 1..=40u64 {
        for n in 1..=10u64 {
            // ±1 % noise, a different pattern at each size.
            let noise = 1.0 + 0.01 * (((rep * 7919 + n * 104_729) % 21) as f64 - 10.0) / 10.0;
            let nf = n as f64;
            for (cell, rate) in [
                (CLUSTERED, g(nf, 0.05, 0.1, c6) * noise),
                (MAIN, g(nf, 0.05, 0.0, 0.0) * noise),
            ] {
                let completion = 54.0 / rate;
                row(
                    &mut body,
                    "E5",
                    "homogeneous",
                    cell,
                    n,
                    rep,
                    completion,
                    nf * completion,
                    54,
                );
            }
        }
    }
    // A third cell: the same optimum, but one run per set stalled.
    let stalled: [&str; 5] = ["clustered", "8", "global", "global", "forage"];
    for rep in 1..=40u64 {
        for n in 1..=10u64 {
            let nf = n as f64;
            let completion = 54.0 / g(nf, 0.05, 0.1, c6);
            row(
                &mut body,
                "E5",
                "homogeneous",
                stalled,
                n,
                rep,
                completion,
                nf * completion,
                54,
            );
        }
    }
    let body: String = body
        .lines()
        .map(|l| {
            // Replicate 7 (set A) and 27 (set B) at 3 robots.
            if l.starts_with("E5-homogeneous-clustered-8-global-global-forage-3-7,")
                || l.starts_with("E5-homogeneous-clustered-8-global-global-forage-3-27,")
            {
                l.replace(",all_delivered,", ",stalled,")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    let data = write(d.path(), &body);
    let j = judged(&data, 20);
    assert_eq!(j.full.e5.len(), 3);
    let si = j.full.e5.iter().position(|e| e.labels[1].1 == "8").unwrap();
    assert_eq!(j.full.e5[si].unfinished(), (1, 200));
    assert_eq!(
        j.e5_verdict(si),
        Verdict::Inconclusive,
        "a stalled run: no verdict"
    );
    let mi = j.full.e5.iter().position(|e| e.is_cell(&labels(MAIN))).unwrap();
    let ci = j
        .full
        .e5
        .iter()
        .position(|e| e.is_cell(&labels(CLUSTERED)))
        .unwrap();
    let opt = j.full.e5[ci].fit.unwrap();
    assert!((opt.fit.n_opt - 6.0).abs() < 0.1, "{:?}", opt.fit);
    assert!(
        opt.n_opt_lo >= 3.0 && opt.n_opt_lo < 6.0 && 6.0 < opt.n_opt_hi && opt.n_opt_hi <= 8.0,
        "{opt:?}"
    );
    assert_eq!(j.e5_verdict(ci), Verdict::Supported);
    assert!(j.full.e5[mi].fit.unwrap().n_opt_lo > 6.0);
    assert_eq!(j.e5_verdict(mi), Verdict::Contradicted);
    let a = j.full.e5[ci].argmin.as_ref().unwrap();
    assert_eq!(j.full.e5[ci].sizes[a.best], 6);
    // One run per size 3-8: the exact chance that size 6's draw is the
    // smallest, sum over its runs x of 1/20 x prod over the other sizes of
    // P(their draw > x), against the report's 20 000 draws (3 standard
    // errors ~ 0.008).
    let e = &j.full.e5[ci];
    let at = |n: u64| e.sizes.iter().position(|&s| s == n).unwrap();
    let times = |n: u64| -> Vec<f64> { e.completion[at(n)].iter().map(|o| o.value).collect() };
    let exact: f64 = times(6)
        .iter()
        .map(|&x| {
            let others: f64 = [3, 4, 5, 7, 8]
                .iter()
                .map(|&n| times(n).iter().filter(|&&y| y > x).count() as f64 / 20.0)
                .product();
            others / 20.0
        })
        .sum();
    let got = e.single_run_at_claim.unwrap().0;
    assert!((got - exact).abs() < 0.008, "{got} vs exact {exact}");
    let md = forage_lab::studies::thesis::render::e5::factor_table(&j);
    let line = |cell: [&str; 5]| {
        md.lines()
            .find(|l| l.starts_with(&format!("| {} |", cell.join(" | "))))
            .unwrap_or_else(|| panic!("no row for {cell:?} in\n{md}"))
            .to_string()
    };
    let c = line(CLUSTERED);
    assert!(
        c.contains("| 0/200 |") && c.contains("| 6 (") && c.ends_with("| supported |"),
        "{c}"
    );
    assert!(c.contains("| 0.100 |"), "b in {c}");
    assert!(line(MAIN).ends_with("| contradicted |"));
    let st = line(stalled);
    assert!(
        st.contains("| 1/200 |") && st.ends_with("| not resolved |"),
        "{st}"
    );
    assert!(
        md.contains("is **layout**: cells supported per level uniform 0/1, clustered 1/2"),
        "{md}"
    );
}
