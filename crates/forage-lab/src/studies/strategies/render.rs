//! `forage experiment strategies` in words and pictures.

use super::analyse::{Analysis, ArmMeans, Interference};
use super::{e5_max_time, SCALE};
use crate::analysis::fmt::{fixed as f, level_pct, pfmt};
use crate::analysis::paired::Side;
use crate::analysis::plot::{self, Curve};
use crate::analysis::stats::Summary;
use crate::studies::compare::{render as compare, Block, Measure, PairResult};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// `report.md` (the plots written into `dir`) and one summary line per
/// mission for the terminal.
pub fn report(dir: &Path, a: &Analysis) -> Result<(String, Vec<String>), LabError> {
    let an = &a.comparison;
    let mut md = String::new();
    let _ = writeln!(md, "# forage: every allocation strategy on E1-E5 and at scale\n");
    crate::studies::produced_by(&mut md, an.manifest.as_ref(), an.runs);
    let _ = writeln!(
        md,
        "Missions: E1-E4 as the dissertation's built-in scenarios (homogeneous and heterogeneous teams), E5 (`e5-team-6`, \
54 pucks, one home per colour) at every team size with a {} s limit, and `{}` (1 000 robots, E4's world copied 169 times) with a limit of {} simulated \
seconds (its completion time is its slowest copy's). Strategies are described in docs/allocation.md.\n",
        e5_max_time(),
        SCALE.0,
        SCALE.1
    );
    let _ = writeln!(md, "{}", compare::method_text(an.tests));
    let mut lines = rankings(&mut md, a);
    compare::write_blocks_md(&mut md, an);
    let _ = writeln!(md, "## Other measures (means per strategy)\n");
    for (b, rows) in an.blocks.iter().zip(&a.other) {
        let _ = writeln!(md, "### {}\n", b.name);
        if let Some(rows) = rows {
            other_measures(&mut md, a, rows);
        }
    }
    plots(dir, a, &mut md)?;
    if !a.interference.is_empty() {
        interference(dir, &a.interference, &mut md, &mut lines)?;
    }
    let _ = writeln!(md, "Files: `runs.csv`, `robots.csv`, `manifest.json`, plots as SVG and PNG. Regenerate with `forage report DIR`.");
    Ok((md, lines))
}

/// The summary: the ranking of every mission on one line; returns the
/// lines for the terminal.
fn rankings(md: &mut String, a: &Analysis) -> Vec<String> {
    let an = &a.comparison;
    let mut lines = Vec::new();
    let _ = writeln!(md, "## Summary: rankings\n");
    let _ = writeln!(
        md,
        "| Mission | Measure | Ranking (best first; `<` significant, `~` not, `≷` split, `>` reversed) |"
    );
    let _ = writeln!(md, "|---|---|---|");
    for b in &an.blocks {
        let r = ranking_line(b);
        let _ = writeln!(md, "| {} | {} | {r} |", b.name, short(b.measure));
        lines.push(format!("{}: {r}", b.name));
    }
    let _ = writeln!(md, "\n`<` between neighbours: a verdict (finishing or time; paired tests, Holm-corrected over all {} tests) favours the better-ranked one and none favours the other; `~`: neither verdict is significant; `≷`: one verdict favours each (one finishes more, the other is faster when both finish); `>`: the only significant verdicts favour the later one (the ranking is by restricted means, which mix failures and speed).\n", an.tests);
    lines
}

/// One block's table of the other measures.
fn other_measures(md: &mut String, a: &Analysis, rows: &[ArmMeans]) {
    let _ = write!(md, "| Strategy |");
    for (_, h, _) in &a.measures {
        let _ = write!(md, " {h} |");
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "|---|{}", "---:|".repeat(a.measures.len()));
    for (arm, means) in rows {
        let _ = write!(md, "| {arm} |");
        for ((_, _, digits), m) in a.measures.iter().zip(means) {
            let _ = write!(md, " {} |", f(*m, *digits));
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);
}

/// E1-E4 in one bar chart; E5 (curves against team size) and the scale
/// mission on their own.
fn plots(dir: &Path, a: &Analysis, md: &mut String) -> Result<(), LabError> {
    let an = &a.comparison;
    let e14: Vec<&Block> = an
        .blocks
        .iter()
        .filter(|b| b.name.starts_with('E') && !b.name.starts_with("E5"))
        .collect();
    if !e14.is_empty() {
        let series = compare::bar_series(&compare::arm_names(&e14), &e14);
        let cats: Vec<String> = e14.iter().map(|b| b.name.clone()).collect();
        plot::bar_chart(
            &dir.join("strategies-e1-e4"),
            &format!("E1-E4: completion time by strategy (mean, {} CI)", level_pct()),
            &cats,
            &series,
            "completion time (simulated s)",
        )?;
        let _ = writeln!(md, "![E1-E4](strategies-e1-e4.svg)\n");
    }
    let rest: Vec<&Block> = an
        .blocks
        .iter()
        .filter(|b| !e14.iter().any(|x| x.name == b.name))
        .collect();
    compare::plot_blocks(dir, &rest, "strategies", md)
}

/// The interference section: the fit per strategy, its table and plots.
fn interference(
    dir: &Path,
    inter: &[Interference],
    md: &mut String,
    lines: &mut Vec<String>,
) -> Result<(), LabError> {
    let _ = writeln!(
        md,
        "## Interference (Lerman & Galstyan 2002): delivery rate against team size on E5\n"
    );
    let _ = writeln!(md, "G(N) is the team's delivery rate (pucks per simulated minute until the last delivery); G(N)/N the per-robot rate. \
The fit is least squares of G(N) = aN / (1 + b(N-1) + c(N-1)²) over every run; N_opt = sqrt(1 + (1-b)/c) maximises it; its 95% \
interval is a percentile bootstrap (500 resamples of the replicates, paired across team sizes when every size has every replicate). \
N_opt *none (still rising)* means the fitted G(N) still rises at the largest team. *Falls* tests that the per-robot rate at the largest team is below that of the smallest (Wilcoxon signed-rank on the replicates, the paired policy; Holm-corrected over strategies).\n");
    let _ = writeln!(md, "| Strategy | a (/min) | b | c | N_opt | 95% CI | per-robot rate, smallest → largest team (/min) | Falls: p (Holm) | |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---|");
    let mut curves = Vec::new();
    let mut fit_curves = Vec::new();
    for i in inter {
        let verdict = match i.falls.time_verdict(i.p_holm) {
            Side::A => "**falls**",
            Side::B => "**rises**",
            Side::Neither => "not resolved",
        };
        let (a, b, c, n_opt, ci) = match &i.fit {
            Some(g) => (
                f(g.fit.a, 3),
                f(g.fit.b, 3),
                f(g.fit.c, 4),
                n_fmt(g.fit.n_opt),
                format!("[{}, {}]", n_fmt(g.n_opt_lo), n_fmt(g.n_opt_hi)),
            ),
            None => ("—".into(), "—".into(), "—".into(), "—".into(), "—".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {a} | {b} | {c} | {n_opt} | {ci} | {} → {} | {} | {verdict} |",
            i.arm,
            f(i.first_rate, 3),
            f(i.last_rate, 3),
            pfmt(i.p_holm)
        );
        lines.push(format!(
            "interference, {}: per-robot rate {} -> {} /min ({}, Holm p = {}); optimum team size {n_opt}, {} CI {ci}",
            i.arm,
            f(i.first_rate, 3),
            f(i.last_rate, 3),
            verdict.trim_matches('*'),
            pfmt(i.p_holm),
            level_pct()
        ));
        curves.push(Curve {
            name: format!("{} (data)", i.arm),
            xs: i.points.iter().map(|p| p.0 as f64).collect(),
            ys: i.summaries.clone(),
        });
        if i.fit.is_some() {
            // The fits, drawn as curves without bands.
            fit_curves.push(Curve {
                name: format!("{}: G(N) fit", i.arm),
                xs: i.fit_curve.iter().map(|p| p.0).collect(),
                ys: i.fit_curve.iter().map(|p| Summary::point(p.1)).collect(),
            });
        }
    }
    let _ = writeln!(md);
    plot::curve_chart(
        &dir.join("strategies-gn"),
        &format!(
            "E5: team delivery rate G(N) against team size (mean, {} CI band)",
            level_pct()
        ),
        &curves,
        None,
        "robots",
        "pucks per simulated minute",
    )?;
    if !fit_curves.is_empty() {
        plot::curve_chart(
            &dir.join("strategies-gn-fit"),
            "E5: fitted G(N) = aN / (1 + b(N-1) + c(N-1)^2) per strategy",
            &fit_curves,
            None,
            "robots",
            "pucks per simulated minute",
        )?;
        let _ = writeln!(
            md,
            "![G(N)](strategies-gn.svg)\n\n![G(N) fits](strategies-gn-fit.svg)\n"
        );
    } else {
        let _ = writeln!(md, "![G(N)](strategies-gn.svg)\n");
    }
    Ok(())
}

/// An optimum team size in words: "none" when the fitted G(N) never
/// turns down, "beyond 1000" when it turns so late that only the order
/// matters.
fn n_fmt(x: f64) -> String {
    if x == f64::INFINITY {
        "none (still rising)".into()
    } else if x > 1000.0 {
        "beyond 1000".into()
    } else {
        f(x, 1)
    }
}

fn short(m: Measure) -> &'static str {
    match m {
        Measure::Completion => "completion time",
        Measure::Throughput => "throughput",
    }
}

/// The sign between two neighbours of a ranking, `better` the index of the
/// better-ranked arm.
fn between(p: &PairResult, better: usize) -> &'static str {
    let (fin, time) = p.verdicts();
    let favours = |s: Side| match s {
        Side::A => Some(p.a == better),
        Side::B => Some(p.b == better),
        Side::Neither => None,
    };
    match (favours(fin), favours(time)) {
        (None, None) => " ~ ",
        (Some(x), Some(y)) if x != y => " ≷ ",
        (Some(true), _) | (_, Some(true)) => " < ",
        // Only verdicts against the ranking's order (the restricted mean
        // ranks it better, a test says worse).
        _ => " > ",
    }
}

/// `a (412.3) < b (450.1) ~ c (455.0)`: the ranking with the measure's
/// mean, `<` where neighbours differ significantly.
pub fn ranking_line(b: &Block) -> String {
    let mut s = String::new();
    let digits = if b.measure == Measure::Throughput { 2 } else { 1 };
    for (k, &ai) in b.ranking.iter().enumerate() {
        let a = &b.arms[ai];
        if k > 0 {
            let prev = b.ranking[k - 1];
            let pair = b
                .pairs
                .iter()
                .find(|p| (p.a == prev && p.b == ai) || (p.a == ai && p.b == prev));
            s.push_str(match pair {
                Some(p) => between(p, prev),
                None => " ~ ",
            });
        }
        let bound = if a.finished < a.obs.len() && b.measure == Measure::Completion {
            "≥"
        } else {
            ""
        };
        let _ = write!(s, "{} ({bound}{})", a.arm, f(a.summary.mean, digits));
    }
    s
}
