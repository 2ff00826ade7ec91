//! E1-E4's sections: the headline (most faithful) cell in detail (the dissertation's
//! table beside ours, the paired tests, censoring) and the factor table.

use super::{claim, decider_text, levels_list, word, Finding};
use crate::analysis::fmt::{ci, f1, level_pct, pfmt};
use crate::analysis::paired::Side;
use crate::analysis::plot::{self, BarSeries};
use crate::studies::thesis::cells::{Labelled, FACTORS};
use crate::studies::thesis::family::{Judged, FINISHING};
use crate::studies::thesis::teams::{CellResult, Experiment};
use crate::studies::thesis::verdict::{PairedTest, Verdict};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// A comparison's two tests in words: the finishing test on the pairs
/// where one team alone finished, the time test on the pairs where both
/// did, and the Kaplan-Meier medians when some runs did not finish.
fn describe(t: &PairedTest, p_time: f64, p_finishing: f64, order: &str) -> String {
    let c = &t.cmp;
    let f = &c.finishing;
    let mut s = format!(
        "{} pairs ({order}); unfinished runs {} / {}. ",
        c.pairs, c.unfinished_a, c.unfinished_b
    );
    if f.only_a + f.only_b > 0 {
        let _ = write!(
            s,
            "Finishing: only the first finished in {} pairs, only the second in {}; McNemar exact p = {}, Holm-adjusted p = {}. ",
            f.only_a,
            f.only_b,
            pfmt(f.p),
            pfmt(p_finishing)
        );
    } else {
        let _ = write!(s, "Finishing: both teams finished the same runs (no test). ");
    }
    let tt = &c.time;
    if tt.t.n >= 2 {
        let _ = write!(
            s,
            "Time, on the {} pairs where both finished: mean paired difference {} s ({} CI [{}, {}]); first faster in {}, second in {}, {} ties; ",
            tt.n,
            f1(tt.t.diff),
            level_pct(),
            f1(tt.t.ci_lo),
            f1(tt.t.ci_hi),
            tt.a_better,
            tt.b_better,
            tt.ties
        );
    }
    let _ = write!(
        s,
        "Wilcoxon signed-rank W = {}, p = {}, Holm-adjusted p = {}. ",
        f1(tt.wilcoxon.statistic),
        pfmt(tt.p()),
        pfmt(p_time)
    );
    if let Some(w) = c.stalls_in_words("the first team", "the second team") {
        let _ = write!(s, "Note: {w}. ");
    }
    if c.unfinished_a + c.unfinished_b > 0 {
        let m = |k: (f64, f64, f64)| format!("{} s [{}, {}]", f1(k.0), f1(k.1), f1(k.2));
        let _ = write!(s, "Kaplan-Meier medians: {} vs {}", m(t.km_a), m(t.km_b));
    }
    s.trim_end().trim_end_matches('.').to_string()
}

/// The report section of experiment `ei`.
pub fn section(dir: &Path, e: &Experiment, f: &Judged, ei: usize) -> Result<String, LabError> {
    let p = e.p;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## {} (Table {}, Figure {}): {}\n",
        p.id, p.table, p.figure, p.what
    );
    let order = if p.hom_faster {
        "homogeneous − heterogeneous"
    } else {
        "heterogeneous − homogeneous"
    };
    let _ = writeln!(
        md,
        "**Dissertation:** {} (Total {:.1} s vs {:.1} s, one run each).\n",
        claim(p),
        if p.hom_faster { p.hom_total } else { p.het_total },
        if p.hom_faster { p.het_total } else { p.hom_total }
    );
    if let Some(mi) = e.index_of(&f.full.headline) {
        main_cell(dir, &mut md, e, &e.cells[mi], f, ei, order)?;
    }
    factor_table(&mut md, e, f, ei, order);
    Ok(md)
}

/// The headline cell in detail: per robot, Total and completion beside
/// the dissertation's numbers, both tests, and the bar chart.
fn main_cell(
    dir: &Path,
    md: &mut String,
    e: &Experiment,
    c: &CellResult,
    f: &Judged,
    ei: usize,
    order: &str,
) -> Result<(), LabError> {
    let p = e.p;
    let _ = writeln!(
        md,
        "### The most faithful cell ({}): pucks delivered {:.1} % (homogeneous), {:.1} % (heterogeneous)\n",
        c.cell_text(),
        100.0 * c.detail[0].delivered,
        100.0 * c.detail[1].delivered
    );
    let _ = writeln!(
        md,
        "| Team | Measure | Dissertation (s) | Mean (s) | SD | 95% CI | n |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|");
    let nrob = p.hom.len();
    let mut cats: Vec<String> = (1..=nrob).map(|i| format!("Robot {i}")).collect();
    cats.push("Total".into());
    let mut series = Vec::new();
    for ((team, publ, ptotal), d) in [
        ("Homogeneous", p.hom, p.hom_total),
        ("Heterogeneous", p.het, p.het_total),
    ]
    .into_iter()
    .zip(c.detail.iter())
    {
        let mut bars = Vec::new();
        for (i, (pv, s)) in publ.iter().zip(&d.robots).enumerate() {
            let _ = writeln!(
                md,
                "| {team} | Robot {} | {pv:.2} | {} | {} | {} | {} |",
                i + 1,
                f1(s.mean),
                f1(s.sd),
                ci(s),
                s.n
            );
            bars.push(*s);
        }
        let s = &d.total;
        let _ = writeln!(
            md,
            "| {team} | **Total** | **{ptotal:.2}** | **{}** | {} | {} | {} |",
            f1(s.mean),
            f1(s.sd),
            ci(s),
            s.n
        );
        bars.push(*s);
        let cs = &d.completion_finished;
        let _ = writeln!(
            md,
            "| {team} | Completion (finished runs) | — | {} | {} | {} | {} |",
            f1(cs.mean),
            f1(cs.sd),
            ci(cs),
            cs.n
        );
        series.push(BarSeries {
            name: team.to_string(),
            values: bars,
        });
    }
    let _ = writeln!(
        md,
        "\nTotal / (robots × completion time), finished runs: homogeneous {:.3}, heterogeneous {:.3} (1 = every robot works until the last delivery; the dissertation's Table {} gives {:.3} and {:.3}).\n",
        c.spread.0,
        c.spread.1,
        p.table,
        p.hom_total / (p.hom.len() as f64 * p.hom.iter().cloned().fold(0.0, f64::max)),
        p.het_total / (p.het.len() as f64 * p.het.iter().cloned().fold(0.0, f64::max)),
    );
    let _ = writeln!(
        md,
        "**Total:** {} → {}.\n",
        describe(
            &c.total,
            f.full.p_headline(ei, 0),
            f.full.p_headline(ei, FINISHING),
            order
        ),
        word(f.headline_verdict(ei, 0))
    );
    let _ = writeln!(
        md,
        "**Completion time:** {} → {}.\n",
        describe(
            &c.completion,
            f.full.p_headline(ei, 1),
            f.full.p_headline(ei, FINISHING),
            order
        ),
        word(f.headline_verdict(ei, 1))
    );
    let stem = dir.join(format!("{}-bars", p.id.to_lowercase()));
    plot::bar_chart(
        &stem,
        &format!(
            "{}: foraging time, homogeneous vs heterogeneous (mean, 95% CI)",
            p.id
        ),
        &cats,
        &series,
        "foraging time (simulated s)",
    )?;
    let _ = writeln!(md, "![{} bars]({}-bars.svg)\n", p.id, p.id.to_lowercase());
    Ok(())
}

/// The experiment over every factor cell, and the factor that decides.
fn factor_table(md: &mut String, e: &Experiment, f: &Judged, ei: usize, order: &str) {
    let p = e.p;
    let _ = writeln!(md, "### {} over the unstated factors\n", p.id);
    let _ = writeln!(
        md,
        "Every cell, in plan order (the factor tables' Holm family: p here is adjusted over every test of every cell). Mean Total per team over every run (a run whose robots stopped with pucks left has a short Total: read it with the unfinished count); Δ = mean paired difference ({order}) over pairs where both finished; verdicts settled by the stability rule (a time verdict comes from the pairs where both finished only); unfinished = runs (hom/het) that did not deliver every puck; finishes more = the team that finished significantly more runs (McNemar's exact test, Holm-adjusted), `—` when neither.\n"
    );
    let _ = writeln!(md, "| layout | sensing (m) | stop | claims | motion | Total hom (s) | Total het (s) | Δ Total (s) | p | Total verdict | Δ completion (s) | p | Completion verdict | unfinished | finishes more |");
    let _ = writeln!(
        md,
        "|---|---:|---|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|---|"
    );
    for (ci_, c) in e.cells.iter().enumerate() {
        let l: Vec<&str> = FACTORS.iter().map(|k| c.label(k)).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {} |",
            l[0],
            l[1],
            l[2],
            l[3],
            l[4],
            f1(c.mean_total.0),
            f1(c.mean_total.1),
            f1(c.total.cmp.time.t.diff),
            pfmt(f.p_holm(ei, ci_, 0)),
            f.verdict(ei, ci_, 0).plain(),
            f1(c.completion.cmp.time.t.diff),
            pfmt(f.p_holm(ei, ci_, 1)),
            f.verdict(ei, ci_, 1).plain(),
            if p.hom_faster {
                c.completion.cmp.unfinished_a
            } else {
                c.completion.cmp.unfinished_b
            },
            if p.hom_faster {
                c.completion.cmp.unfinished_b
            } else {
                c.completion.cmp.unfinished_a
            },
            finisher(p.hom_faster, f.full.finishing(ei, ci_)),
        );
    }
    let _ = writeln!(md);
    for (m, what) in [(0, "Total"), (1, "completion time")] {
        match f.decider(ei, m) {
            Some(d) => {
                let _ = writeln!(
                    md,
                    "On {what}, the factor that decides the verdict is **{}**: cells supported per level {}.\n",
                    d.factor,
                    levels_list(&d)
                );
            }
            None => {
                let _ = writeln!(md, "On {what}, no single factor changes the verdict.\n");
            }
        }
    }
}

/// The team a finishing verdict names (the comparison's first team is the
/// dissertation's faster one), or `—`.
fn finisher(hom_first: bool, s: Side) -> &'static str {
    match (s, hom_first) {
        (Side::Neither, _) => "—",
        (Side::A, true) | (Side::B, false) => "homogeneous",
        _ => "heterogeneous",
    }
}

/// The CLI's findings for one experiment (the headline cell).
pub fn findings(e: &Experiment, f: &Judged, ei: usize) -> Vec<Finding> {
    let Some(mi) = e.index_of(&f.full.headline) else {
        return Vec::new();
    };
    let c = &e.cells[mi];
    let sup = (0..e.cells.len())
        .filter(|&i| f.verdict(ei, i, 0) == Verdict::Supported)
        .count();
    vec![Finding {
        claim: format!("{}: {}", e.p.id, claim(e.p)),
        verdict: f.headline_verdict(ei, 0),
        evidence: format!(
            "Total: Wilcoxon on the {} pairs where both finished, Holm p = {}; completion: {} (Holm p = {}); finishes more: {}; supported on Total in {sup} of {} factor cells{}",
            c.total.cmp.time.n,
            pfmt(f.full.p_headline(ei, 0)),
            f.headline_verdict(ei, 1).plain(),
            pfmt(f.full.p_headline(ei, 1)),
            finisher(e.p.hom_faster, f.full.headline_finishing(ei)),
            e.cells.len(),
            f.decider(ei, 0).map_or(String::new(), |d| format!("; decided by {}", decider_text(&d)))
        ),
    }]
}
