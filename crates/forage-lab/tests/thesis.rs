//! The thesis report's verdict machinery on constructed results: the
//! stability rule (a verdict stands only when the first half of the seeds
//! gives it too), the flip count, and E5's factor table with its G(N) fit.

use forage_lab::engine::data::Data;
use forage_lab::studies::thesis::family::{flips, Family, Judged};
use forage_lab::studies::thesis::verdict::{settle, Verdict};
use forage_lab::studies::thesis::{e5, teams, Labelled};
use std::fmt::Write as _;
use std::path::Path;

const HEADER: &str = "key,experiment,team,layout,sensing,stop,claims,robots.count,rep,completion_time_s,total_foraging_time_s,delivered,end_reason,robots,interference_s,proximity_s";

/// One run row of a constructed `runs.csv`.
#[allow(clippy::too_many_arguments)]
fn row(
    out: &mut String,
    experiment: &str,
    team: &str,
    cell: [&str; 4],
    robots: u64,
    rep: u64,
    completion: f64,
    total: f64,
    delivered: u64,
) {
    let _ = writeln!(
        out,
        "{experiment}-{team}-{}-{robots}-{rep},{experiment},{team},{},{},{},{},{robots},{rep},{completion:.6},{total:.6},{delivered},all_delivered,{robots},0.0,0.0",
        cell.join("-"),
        cell[0],
        cell[1],
        cell[2],
        cell[3]
    );
}

const MAIN: [&str; 4] = ["uniform", "15", "global", "global"];
const CLUSTERED: [&str; 4] = ["clustered", "15", "global", "global"];

fn write(dir: &Path, body: &str) -> Data {
    std::fs::write(dir.join("runs.csv"), format!("{HEADER}\n{body}")).unwrap();
    Data::read(dir).unwrap()
}

fn family(data: &Data, reps: Option<u64>) -> Family {
    Family::new(teams::analyse(data, reps), e5::analyse(data, reps))
}

fn judged(data: &Data, max_rep: u64) -> Judged {
    Judged {
        full: family(data, None),
        half: Some(family(data, Some(max_rep / 2))),
        max_rep,
        half_reps: max_rep / 2,
    }
}

#[test]
fn settle_keeps_only_verdicts_the_first_half_agrees_with() {
    use Verdict::*;
    for v in [Supported, Contradicted, Inconclusive] {
        assert_eq!(settle(v, Some(v)), v);
        assert_eq!(settle(v, None), v, "no half: shown as computed");
    }
    assert_eq!(settle(Supported, Some(Inconclusive)), Unstable);
    assert_eq!(settle(Inconclusive, Some(Supported)), Unstable);
    assert_eq!(settle(Contradicted, Some(Supported)), Unstable);
}

/// E1 (the dissertation: homogeneous faster) on 40 constructed seeds. In
/// one cell the homogeneous team is 10 s faster in every replicate: every
/// signed rank is on one side at 20 and at 40 seeds (exact Wilcoxon
/// p = 2 / 2^20 and 2 / 2^40, far below 0.05 after Holm over 4 tests),
/// supported both times. In the other it is faster in replicates 1-20 and
/// slower by as much in 21-40: supported at 20 seeds, and at 40 the ranks
/// balance (not resolved), so the rule calls it unstable.
#[test]
fn a_verdict_that_changes_with_more_seeds_is_unstable() {
    let d = tempfile::tempdir().unwrap();
    let mut body = String::new();
    for rep in 1..=40u64 {
        // Distinct magnitudes within each half (no ties at 20 seeds); the
        // second half repeats the first's, so at 40 a cell whose sign
        // flips has W+ = W- exactly.
        let x = 10.0 + ((rep - 1) % 20) as f64 * 0.01;
        for (cell, sign) in [(MAIN, -1.0), (CLUSTERED, if rep <= 20 { -1.0 } else { 1.0 })] {
            let (hom, het) = (200.0 + sign * x, 200.0);
            row(&mut body, "E1", "homogeneous", cell, 2, rep, hom / 2.0, hom, 20);
            row(&mut body, "E1", "heterogeneous", cell, 2, rep, het / 2.0, het, 20);
        }
    }
    let data = write(d.path(), &body);
    let j = judged(&data, 40);
    assert_eq!(j.full.teams.len(), 1);
    let e = &j.full.teams[0];
    assert_eq!(e.p.id, "E1");
    let main = e.main_index().unwrap();
    let other = 1 - main;
    assert_eq!(e.cells[other].labels[0].1, "clustered");
    for m in 0..2 {
        assert_eq!(j.full.verdict(0, main, m), Verdict::Supported);
        assert_eq!(j.verdict(0, main, m), Verdict::Supported);
        assert_eq!(j.half.as_ref().unwrap().verdict(0, other, m), Verdict::Supported);
        assert_eq!(j.full.verdict(0, other, m), Verdict::Inconclusive);
        assert_eq!(j.verdict(0, other, m), Verdict::Unstable);
    }
    // Wilcoxon at 20 pairs, all on one side: exact p = 2 / 2^20; Holm over
    // the 4 tests multiplies the smallest by 4.
    let h = j.half.as_ref().unwrap();
    let p = h.p_holm(0, main, 0);
    assert!((p - 4.0 * 2.0 / f64::powi(2.0, 20)).abs() < 1e-12, "{p}");
    // The flip count: the clustered cell's two verdicts, of 4.
    let (list, total) = flips(h, &j.full);
    assert_eq!(total, 4);
    assert_eq!(list.len(), 2);
    assert!(list.iter().all(|f| f.cell.starts_with("layout=clustered")
        && f.fewer == Verdict::Supported
        && f.more == Verdict::Inconclusive));
}

/// The G(N) of Lerman & Galstyan's model, pucks per second.
fn g(n: f64, a: f64, b: f64, c: f64) -> f64 {
    a * n / (1.0 + b * (n - 1.0) + c * (n - 1.0) * (n - 1.0))
}

/// E5 in two cells on 1-8 robots: one whose throughput follows a G(N) with
/// an interior optimum (b = 0.1, c = 0.05: N_opt = sqrt(1 + 0.9 / 0.05) =
/// sqrt(19) = 4.36), one whose throughput grows linearly (no optimum). The
/// fit recovers the first within 0.1 robot and its bootstrap interval lies
/// inside 1-8: supported; the second's optimum lies beyond 8: contradicted;
/// a third with the first's curve but one stalled run gets no verdict; the
/// table names layout as the deciding factor.
#[test]
fn e5_factor_table_fits_each_cell() {
    let d = tempfile::tempdir().unwrap();
    let mut body = String::new();
    for rep in 1..=20u64 {
        // ±1 % noise, the same pattern at every size.
        let noise = 1.0 + 0.01 * (((rep * 7919) % 21) as f64 - 10.0) / 10.0;
        for n in 1..=8u64 {
            let nf = n as f64;
            for (cell, rate) in [
                (CLUSTERED, g(nf, 0.05, 0.1, 0.05) * noise),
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
    // A third cell: the same optimum, but one run stalled.
    let stalled: [&str; 4] = ["clustered", "8", "global", "global"];
    for rep in 1..=20u64 {
        for n in 1..=8u64 {
            let nf = n as f64;
            let completion = 54.0 / g(nf, 0.05, 0.1, 0.05);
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
            if l.starts_with("E5-homogeneous-clustered-8-global-global-3-7,") {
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
    assert_eq!(j.full.e5[si].unfinished(), (1, 160));
    assert!(j.full.e5[si].fit.unwrap().n_opt_hi < 8.0);
    assert_eq!(
        j.e5_verdict(si),
        Verdict::Inconclusive,
        "a stalled run: no verdict"
    );
    let mi = j.full.e5.iter().position(|e| e.is_main()).unwrap();
    let ci = j
        .full
        .e5
        .iter()
        .position(|e| e.labels[0].1 == "clustered" && e.labels[1].1 == "15")
        .unwrap();
    let opt = j.full.e5[ci].fit.unwrap();
    assert!((opt.fit.n_opt - 19f64.sqrt()).abs() < 0.1, "{:?}", opt.fit);
    assert!(opt.n_opt_lo > 1.0 && opt.n_opt_hi < 8.0, "{opt:?}");
    assert_eq!(j.e5_verdict(ci), Verdict::Supported);
    assert!(j.full.e5[mi].fit.unwrap().n_opt_lo >= 8.0);
    assert_eq!(j.e5_verdict(mi), Verdict::Contradicted);
    // Completion is shortest at 4 robots (G(4) = 0.1212 > G(5) = 0.1190).
    let a = j.full.e5[ci].argmin.as_ref().unwrap();
    assert_eq!(j.full.e5[ci].sizes[a.best], 4);
    let md = forage_lab::studies::thesis::render::e5::factor_table(&j);
    let line = |cell: [&str; 4]| {
        md.lines()
            .find(|l| {
                l.starts_with(&format!(
                    "| {} | {} | {} | {} |",
                    cell[0], cell[1], cell[2], cell[3]
                ))
            })
            .unwrap_or_else(|| panic!("no row for {cell:?} in\n{md}"))
            .to_string()
    };
    let c = line(CLUSTERED);
    assert!(
        c.contains("| 0/160 |") && c.contains("| 4 (") && c.ends_with("| supported |"),
        "{c}"
    );
    assert!(c.contains("| 0.1000 |") || c.contains("| 0.100 |"), "b in {c}");
    assert!(line(MAIN).ends_with("| contradicted |"));
    let st = line(stalled);
    assert!(
        st.contains("| 1/160 |") && st.ends_with("| not resolved |"),
        "{st}"
    );
    assert!(
        md.contains("is **layout**: cells supported per level uniform 0/1, clustered 1/2"),
        "{md}"
    );
}
