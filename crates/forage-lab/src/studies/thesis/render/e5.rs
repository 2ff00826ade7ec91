//! E5's section: the headline cell in detail (per team size, the
//! optimum, the fitted curve, the plots) and the factor table.

use super::{levels_list, word, Finding};
use crate::analysis::fmt::{ci, count, f1, level_pct};
use crate::analysis::plot::{self, Curve};
use crate::analysis::stats::{self, Summary};
use crate::studies::thesis::cells::{Labelled, FACTORS};
use crate::studies::thesis::e5::{E5, SINGLE_RUN_DRAWS};
use crate::studies::thesis::family::Judged;
use crate::studies::thesis::verdict::{deciding_factor, Verdict};
use crate::studies::thesis::{e5_max_time, plan, PUBLISHED_E5};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// A team size from the fit, in words past 1000 robots (c ≈ 0: the
/// curve still rises) or when it never turns down.
fn big(n: f64) -> String {
    if n.is_infinite() {
        "never (c = 0)".into()
    } else if n > 1000.0 {
        "beyond 1000".into()
    } else {
        format!("{n:.1}")
    }
}

/// The fitted optimum with its interval.
fn n_opt_text(e: &E5) -> String {
    match &e.fit {
        Some(f) => format!("{} [{}, {}]", big(f.fit.n_opt), big(f.n_opt_lo), big(f.n_opt_hi)),
        None => "no fit".into(),
    }
}

/// Where a bootstrap puts the minimum: `6 robots (95% interval 5-7)`,
/// `1 robot (...)`.
fn interval(e: &E5, a: &Option<stats::ArgminCi>) -> String {
    a.as_ref().map_or("—".into(), |a| {
        format!(
            "{} ({} interval {}-{})",
            count(e.sizes[a.best] as usize, "robot"),
            level_pct(),
            e.sizes[a.lo],
            e.sizes[a.hi]
        )
    })
}

/// `v` (the settled verdict) with the fitted optimum and its interval.
pub fn verdict_text(e: &E5, v: Verdict) -> String {
    match &e.fit {
        Some(_) => format!("{} (N_opt {})", word(v), n_opt_text(e)),
        None => format!("{} (no fit)", word(v)),
    }
}

/// Where Total is smallest.
pub fn verdict_text_total(e: &E5) -> String {
    format!("smallest at {}", interval(e, &e.argmin_total))
}

/// The E5 section: the headline cell in detail, then the factor table
/// over every cell.
pub fn section(dir: &Path, j: &Judged) -> Result<String, LabError> {
    let Some(mi) = j.full.e5.iter().position(|e| e.is_cell(&j.full.headline)) else {
        return Ok(String::new());
    };
    let mut md = main_cell(dir, &j.full.e5[mi], j.e5_verdict(mi))?;
    md.push_str(&factor_table(j));
    Ok(md)
}

/// E5 over the unstated factors: per cell the unfinished runs, where
/// completion time and Total are smallest (bootstrap intervals), the fit
/// and the settled verdict.
pub fn factor_table(j: &Judged) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "### E5 over the unstated factors\n");
    let _ = writeln!(md, "Every cell in plan order. Per cell: runs (over every team size) that did not deliver every puck; the team size with the smallest mean completion time and the smallest mean Total, each with its bootstrap 95% interval (an unfinished run enters at its end time, a lower bound); the fitted G(N) and its optimum N_opt with the bootstrap 95% CI; the verdict (settled by the stability rule). A cell with unfinished runs is *not resolved* whatever its fit: a run that stalled or expired did not forage the whole mission, so its throughput is not the team's G(N).\n");
    let _ = writeln!(md, "| layout | sensing (m) | stop | claims | motion | unfinished | fastest completion | smallest Total | a | b | c | N_opt [95% CI] | verdict |");
    let _ = writeln!(md, "|---|---:|---|---|---|---:|---|---|---:|---:|---:|---|---|");
    for (i, e) in j.full.e5.iter().enumerate() {
        let l: Vec<&str> = FACTORS.iter().map(|k| e.label(k)).collect();
        let (un, all) = e.unfinished();
        let short = |a: &Option<stats::ArgminCi>| {
            a.as_ref().map_or("—".to_string(), |a| {
                format!("{} ({}-{})", e.sizes[a.best], e.sizes[a.lo], e.sizes[a.hi])
            })
        };
        let (fa, fb, fc) = e.fit.as_ref().map_or(("—".into(), "—".into(), "—".into()), |f| {
            (
                format!("{:.4}", f.fit.a),
                format!("{:.3}", f.fit.b),
                format!("{:.6}", f.fit.c),
            )
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {un}/{all} | {} | {} | {fa} | {fb} | {fc} | {} | {} |",
            l[0],
            l[1],
            l[2],
            l[3],
            l[4],
            short(&e.argmin),
            short(&e.argmin_total),
            n_opt_text(e),
            j.e5_verdict(i).plain()
        );
    }
    let _ = writeln!(md);
    let cells: Vec<(&[(String, String)], Verdict)> = (0..j.full.e5.len())
        .map(|c| (j.full.e5[c].labels.as_slice(), j.e5_verdict(c)))
        .collect();
    match deciding_factor(&cells) {
        Some(d) => {
            let _ = writeln!(
                md,
                "The factor that decides whether E5 supports an optimum near 6 is **{}**: cells supported per level {}.\n",
                d.factor,
                levels_list(&d)
            );
        }
        None => {
            let _ = writeln!(md, "No single factor changes the E5 verdict.\n");
        }
    }
    md
}

fn main_cell(dir: &Path, e: &E5, verdict: Verdict) -> Result<String, LabError> {
    let mut md = String::new();
    let sz = &e.sizes;
    let _ = writeln!(
        md,
        "## E5 (Table 4.10, Figure 4.18): team size, homogeneous, 54 pucks, one home per colour\n"
    );
    let _ = writeln!(
        md,
        "The dissertation ran team sizes 3-8, one run each; we run {:?} in every cell, every size on the same seeds (time limit {} s so that even one robot can finish). The headline cell ({}) in detail:\n",
        sz,
        e5_max_time(),
        e.cell_text()
    );
    let _ = writeln!(md, "| Robots | Dissertation (s) | Completion mean (s) | 95% CI | KM median (s) | Total mean (s) | 95% CI | Interference (s) | Proximity (s) | Throughput (pucks/min) | unfinished | n |");
    let _ = writeln!(
        md,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (n, r) in sz.iter().zip(&e.rows) {
        let publ = PUBLISHED_E5
            .iter()
            .find(|(s, _)| s == n)
            .map_or("—".to_string(), |(_, t)| format!("{t:.2}"));
        let _ = writeln!(
            md,
            "| {n} | {publ} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} | {} |",
            f1(r.completion.mean),
            ci(&r.completion),
            f1(r.km_median),
            f1(r.total.mean),
            ci(&r.total),
            f1(r.interference.mean),
            f1(r.proximity),
            r.throughput_per_min,
            r.unfinished,
            r.completion.n
        );
    }
    let cs: Vec<Summary> = e.rows.iter().map(|r| r.completion).collect();
    let is: Vec<Summary> = e.rows.iter().map(|r| r.interference).collect();
    let ts: Vec<Summary> = e.rows.iter().map(|r| r.total).collect();
    let _ = writeln!(md);
    let _ = writeln!(md, "**Dissertation:** completion time falls from 3 to 6 robots and rises after: an interior optimum at 6, caused by interference.\n");
    let _ = writeln!(
        md,
        "**Where is the optimum?** Completion time is smallest at {}; Total (the sum of foraging times) at {} (bootstrap over seeds, {} resamples, resampling the shared seeds jointly across sizes).\n",
        interval(e, &e.argmin),
        interval(e, &e.argmin_total),
        plan::get().e5.resamples
    );
    if let Some((c, t)) = e.single_run_at_claim {
        let _ = writeln!(
            md,
            "**One run per size, as Table 4.10 had.** Drawing one of our runs at each of the sizes 3-8 ({SINGLE_RUN_DRAWS} draws), the smallest completion time falls at 6 robots in {:.1} % of the draws and the smallest Total in {:.1} % (1 in 6 = 16.7 % if the sizes were alike): a single run per size says little about where the optimum lies.\n",
            100.0 * c,
            100.0 * t
        );
    }
    if let Some(f) = &e.fit {
        let _ = writeln!(
            md,
            "**Fitted curve.** Team throughput G(N) (pucks per second) fitted by least squares to G(N) = aN / (1 + b(N−1) + c(N−1)²): a = {:.4}, b = {:.3}, c = {:.4}; the optimum N_opt = sqrt(1 + (1 − b)/c) = {}, bootstrap 95% CI [{}, {}] ({} resamples refitted, the seeds resampled jointly across sizes). The dissertation's claim, an optimum near 6 among its 3-8, is *supported* when that interval holds 6 and lies within 3-8, *contradicted* when it excludes 6 → {}. The points fitted are in `e5-fit-points.csv` (team size, throughput per run) for an independent fit.\n",
            f.fit.a,
            f.fit.b,
            f.fit.c,
            big(f.fit.n_opt),
            big(f.n_opt_lo),
            big(f.n_opt_hi),
            f.resamples,
            word(verdict)
        );
    } else {
        let _ = writeln!(
            md,
            "**Fitted curve:** too few team sizes to fit G(N) → {}.\n",
            word(verdict)
        );
    }
    let _ = writeln!(
        md,
        "**Interference** (robot-seconds lost to other robots: the shortfall of each step against the step a robot would have made alone) and *proximity* (robot-seconds with another robot within avoidance range, the old measure) are team totals.\n"
    );
    let mut points = String::from("robots,throughput_per_s\n");
    for (n, g) in sz.iter().zip(&e.throughput) {
        for y in g {
            let _ = writeln!(points, "{n},{y}");
        }
    }
    forage_scenario::output::write(&dir.join("e5-fit-points.csv"), points.as_bytes())?;
    let xs: Vec<f64> = sz.iter().map(|&n| n as f64).collect();
    let publ: Vec<(f64, f64)> = PUBLISHED_E5.iter().map(|&(n, t)| (n as f64, t)).collect();
    plot::curve_chart(
        &dir.join("e5-team-size"),
        "E5: completion time against team size (mean, 95% CI band)",
        &[Curve {
            name: "forage, completion time".into(),
            xs: xs.clone(),
            ys: cs,
        }],
        Some(("dissertation, Table 4.10 (its own clock)", &publ)),
        "robots",
        "completion time (s)",
    )?;
    plot::curve_chart(
        &dir.join("e5-interference"),
        "E5: interference (time lost) against team size (mean, 95% CI band)",
        &[Curve {
            name: "interference, team total".into(),
            xs: xs.clone(),
            ys: is,
        }],
        None,
        "robots",
        "interference (simulated s)",
    )?;
    plot::curve_chart(
        &dir.join("e5-total"),
        "E5: Total (sum of foraging times) against team size",
        &[Curve {
            name: "Total".into(),
            xs,
            ys: ts,
        }],
        None,
        "robots",
        "sum of foraging times (s)",
    )?;
    let _ = writeln!(md, "![E5 team size](e5-team-size.svg)\n\n![E5 interference](e5-interference.svg)\n\n![E5 Total](e5-total.svg)\n");
    Ok(md)
}

/// The CLI's finding for E5 (the headline cell).
pub fn finding(j: &Judged) -> Option<Finding> {
    let mi = j.full.e5.iter().position(|e| e.is_cell(&j.full.headline))?;
    let e = &j.full.e5[mi];
    let v = j.e5_verdict(mi);
    let sup = (0..j.full.e5.len())
        .filter(|&c| j.e5_verdict(c) == Verdict::Supported)
        .count();
    Some(Finding {
        claim: "E5: an optimum team size near 6".into(),
        verdict: v,
        evidence: format!(
            "fitted G(N): {}; completion smallest at {}; supported in {sup} of {} factor cells",
            verdict_text(e, v).replace("**", ""),
            interval(e, &e.argmin),
            j.full.e5.len()
        ),
    })
}
