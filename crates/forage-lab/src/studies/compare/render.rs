//! A comparison in words and pictures: the terminal's ranking, the
//! report's tables and method, and the plots.

use super::analyse::{Analysis, Block, Measure, PairResult};
use crate::analysis::fmt::{count, level_pct, pfmt, ALPHA, LEVEL};
use crate::analysis::paired::{Paired, Side};
use crate::analysis::plot::{self, BarSeries, Curve};
use crate::analysis::stats::{self, Summary};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

fn num(x: f64, unit: &str) -> String {
    if !x.is_finite() {
        "—".into()
    } else if unit == "/min" {
        format!("{x:.2}")
    } else {
        format!("{x:.1}")
    }
}

/// "a < b" for a significant pair, in the measure's direction.
fn better_word(b: &Block) -> &'static str {
    match b.measure {
        Measure::Completion => "faster than",
        Measure::Throughput => "delivers more than",
    }
}

/// The ranking, the significant differences and a text bar chart, for the
/// terminal.
pub fn render_text(an: &Analysis) -> String {
    let mut s = String::new();
    for b in &an.blocks {
        let u = b.measure.unit();
        let _ = writeln!(s, "{} — {}", b.name, b.measure.what());
        let w = b
            .arms
            .iter()
            .map(|a| a.arm.chars().count())
            .max()
            .unwrap_or(8)
            .max(8);
        let _ = writeln!(
            s,
            "{:>4}  {:<w$}  {:>8}  {:>9}  {:>20}",
            "Rank",
            "Strategy",
            "Finished",
            "Mean",
            format!("{} CI", level_pct())
        );
        let lo = b
            .arms
            .iter()
            .map(|a| a.summary.ci_lo.min(a.summary.mean))
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        let hi = b
            .arms
            .iter()
            .map(|a| a.summary.ci_hi.max(a.summary.mean))
            .filter(|x| x.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        for (rank, &ai) in b.ranking.iter().enumerate() {
            let a = &b.arms[ai];
            let ci = if a.summary.ci_lo.is_finite() {
                format!("[{}, {}]", num(a.summary.ci_lo, u), num(a.summary.ci_hi, u))
            } else {
                "—".into()
            };
            let bound = if b.censored() && a.finished < a.obs.len() {
                ">="
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "{:>4}  {:<w$}  {:>8}  {:>9}  {:>20}  {}",
                rank + 1,
                a.arm,
                format!("{}/{}", a.finished, a.obs.len()),
                format!("{bound}{}", num(a.summary.mean, u)),
                ci,
                bar(a.summary, lo, hi, 30)
            );
        }
        if b.censored() {
            let _ = writeln!(
                s,
                "(some runs did not deliver every puck: means are of min(T, {} s), counting unfinished runs as {} s, so a '>=' mean is a lower bound)",
                num(b.tau, u),
                num(b.tau, u)
            );
        }
        let sig: Vec<&PairResult> = b.pairs.iter().filter(|p| p.significant()).collect();
        if b.arms.len() >= 2 {
            let family = format!(
                "paired tests, Holm-corrected over {}, {}% level",
                count(an.tests, "test"),
                ALPHA * 100.0
            );
            if sig.is_empty() {
                let _ = writeln!(s, "No difference is significant ({family}).");
            } else {
                let _ = writeln!(s, "Significant differences ({family}):");
                for p in sig {
                    let _ = writeln!(s, "  {}", verdict_words(b, p));
                }
            }
            for p in &b.pairs {
                if let Some(w) = p.cmp.stalls_in_words(&b.arms[p.a].arm, &b.arms[p.b].arm) {
                    let _ = writeln!(s, "  note: {w}");
                }
            }
        }
        let _ = writeln!(s);
    }
    s
}

/// "x finishes more runs than y (6 vs 0 of the discordant pairs, Holm p =
/// 0.03); y faster than x (mean difference ..., Holm p = ...)": each
/// significant verdict of a pair in words.
fn verdict_words(b: &Block, p: &PairResult) -> String {
    let (fin, time) = p.verdicts();
    let mut parts = Vec::new();
    let name = |s: Side| match s {
        Side::A => (&b.arms[p.a].arm, &b.arms[p.b].arm, p.cmp),
        _ => (&b.arms[p.b].arm, &b.arms[p.a].arm, p.cmp.swapped()),
    };
    if fin != Side::Neither {
        let (x, y, c) = name(fin);
        parts.push(format!(
            "{x} finishes more runs than {y}: {x} alone finished in {} pairs, {y} alone in {} (McNemar exact p = {}, Holm p = {})",
            c.finishing.only_a,
            c.finishing.only_b,
            pfmt(c.finishing.p),
            pfmt(p.finishing_holm)
        ));
    }
    if time != Side::Neither {
        let (x, y, c) = name(time);
        parts.push(format!(
            "{x} {} {y}: {}",
            better_word(b),
            time_evidence(b, &c, p.time_holm)
        ));
    }
    parts.join("; ")
}

fn time_evidence(b: &Block, c: &Paired, holm: f64) -> String {
    let u = b.measure.unit();
    let t = &c.time;
    format!(
        "on the {} pairs where both finished, mean difference {} {u} ({} CI [{}, {}]), better in {} (worse in {}, tied {}), Wilcoxon p = {}, Holm p = {}",
        t.n,
        num(t.t.diff, u),
        level_pct(),
        num(t.t.ci_lo, u),
        num(t.t.ci_hi, u),
        t.a_better,
        t.b_better,
        t.ties,
        pfmt(t.p()),
        pfmt(holm)
    )
}

/// A text bar from `lo` to `hi`: `=` up to the mean, `|` at the interval's ends.
fn bar(s: Summary, lo: f64, hi: f64, width: usize) -> String {
    if !(s.mean.is_finite() && lo.is_finite() && hi.is_finite()) {
        return String::new();
    }
    let base = if lo > 0.0 { 0.0 } else { lo };
    let span = (hi - base).max(f64::MIN_POSITIVE);
    let pos = |x: f64| {
        (((x - base) / span) * width as f64)
            .round()
            .clamp(0.0, width as f64) as usize
    };
    let mut cells: Vec<char> = vec![' '; width + 1];
    for c in cells.iter_mut().take(pos(s.mean)) {
        *c = '=';
    }
    if s.ci_lo.is_finite() {
        cells[pos(s.ci_lo)] = '|';
        cells[pos(s.ci_hi)] = '|';
    }
    cells.into_iter().collect::<String>().trim_end().to_string()
}

/// `report.md` (and the plots, into `dir`) of a comparison.
pub fn report(dir: &Path, an: &Analysis) -> Result<String, LabError> {
    let mut md = String::new();
    let title = an
        .manifest
        .as_ref()
        .map_or("comparison".to_string(), |m| m.name.clone());
    let _ = writeln!(md, "# forage: {title}\n");
    crate::studies::produced_by(&mut md, an.manifest.as_ref(), an.runs);
    let _ = writeln!(md, "{}", method_text(an.tests));
    write_blocks_md(&mut md, an);
    plot_blocks(dir, &an.blocks.iter().collect::<Vec<_>>(), "compare", &mut md)?;
    let _ = writeln!(md, "Files: `runs.csv` (one row per run), `robots.csv` (one row per robot per run), `manifest.json`, plots as SVG and PNG. Regenerate this report with `forage report DIR`.");
    Ok(md)
}

/// The strategies (arms) of `blocks`, in order of first appearance.
pub fn arm_names(blocks: &[&Block]) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for &b in blocks {
        for a in &b.arms {
            if !v.contains(&a.arm) {
                v.push(a.arm.clone());
            }
        }
    }
    v
}

/// One bar series per arm, one bar per block (an empty summary where the
/// block lacks the arm).
pub fn bar_series(arms: &[String], blocks: &[&Block]) -> Vec<BarSeries> {
    arms.iter()
        .map(|arm| BarSeries {
            name: arm.clone(),
            values: blocks
                .iter()
                .map(|b| {
                    b.arms
                        .iter()
                        .find(|a| &a.arm == arm)
                        .map_or(stats::summary(&[], LEVEL), |a| a.summary)
                })
                .collect(),
        })
        .collect()
}

/// How the statistics were done, for a report.
pub fn method_text(tests: usize) -> String {
    let level = level_pct();
    format!(
        "**Design.** Every strategy runs on the same replicates: a replicate's seed depends only on the scenario and the \
replicate number, so within a replicate every strategy sees the same puck layout and the same robot start poses \
(common random numbers). Comparisons are therefore paired by replicate.\n\n\
**Statistics.** Each table gives the number of runs that finished (delivered every puck), the mean and the t-based {level} \
confidence interval. A run that hit `max_time`, stalled or lost every robot is *censored*, never counted as finished: its \
completion time is only known to exceed the time it stopped. Where a block has censored runs, means are of the restricted \
time min(T, τ) with unfinished runs counted as τ (the longest run of the block) — a lower bound of the true mean. \
Every pair of strategies gets two verdicts, failure judged apart from speed. *Finishing*: on the pairs where exactly one \
of the two finished, McNemar's exact test (the two-sided binomial test at 1/2) of which one it was; no such pair, no test. \
*Time*: on the pairs where both finished, Wilcoxon's signed-rank test of the paired differences (exact for small samples), \
with the mean difference and its t-based {level} interval on the same pairs; a run that did not finish has no time and \
never decides a time verdict. Where a strategy did not finish most of its runs the report says so: its time verdict \
rests on the few pairs where both finished. Every p-value (both verdicts of every pair) is Holm-corrected over all \
{} of the report; a verdict is significant when its corrected p < {ALPHA}.\n",
        count(tests, "test")
    )
}

/// The markdown tables of every block.
pub fn write_blocks_md(md: &mut String, an: &Analysis) {
    for b in &an.blocks {
        let u = b.measure.unit();
        let _ = writeln!(md, "## {}\n", b.name);
        let _ = writeln!(md, "Measure: {}.\n", b.measure.what());
        let _ = writeln!(
            md,
            "| Rank | Strategy | Finished | Mean | SD | {} CI | n |",
            level_pct()
        );
        let _ = writeln!(md, "|---:|---|---:|---:|---:|---:|---:|");
        for (rank, &ai) in b.ranking.iter().enumerate() {
            let a = &b.arms[ai];
            let bound = if b.censored() && a.finished < a.obs.len() {
                "≥ "
            } else {
                ""
            };
            let ci = if a.summary.ci_lo.is_finite() {
                format!("[{}, {}]", num(a.summary.ci_lo, u), num(a.summary.ci_hi, u))
            } else {
                "—".into()
            };
            let _ = writeln!(
                md,
                "| {} | {} | {}/{} | {bound}{} | {} | {ci} | {} |",
                rank + 1,
                a.arm,
                a.finished,
                a.obs.len(),
                num(a.summary.mean, u),
                num(a.summary.sd, u),
                a.summary.n
            );
        }
        let _ = writeln!(md);
        if b.censored() {
            let _ = writeln!(
                md,
                "Some runs did not deliver every puck; means are of min(T, {} s) (a lower bound where marked ≥).\n",
                num(b.tau, u)
            );
        }
        if !b.pairs.is_empty() {
            pairs_md(md, b);
        }
    }
}

/// A verdict in a table cell: the favoured arm, or `—`.
fn side_cell(b: &Block, p: &PairResult, s: Side) -> String {
    match s {
        Side::A => format!("**{}**", b.arms[p.a].arm),
        Side::B => format!("**{}**", b.arms[p.b].arm),
        Side::Neither => "—".into(),
    }
}

/// The pairs of a block: the finishing and the time test of each, and the
/// notes on pairs where one strategy did not finish most runs.
fn pairs_md(md: &mut String, b: &Block) {
    let u = b.measure.unit();
    let _ = writeln!(md, "| Pair | Pairs | Only first / only second finished | Finishing p | Holm p | Finishes more | Both finished | Mean difference | {} CI | Better / worse / tied | Time p | Holm p | {} |", level_pct(), faster_head(b));
    let _ = writeln!(
        md,
        "|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---|"
    );
    let mut notes = Vec::new();
    for p in &b.pairs {
        let (c, t) = (&p.cmp, &p.cmp.time);
        let (fin, time) = p.verdicts();
        let (x, y) = (&b.arms[p.a].arm, &b.arms[p.b].arm);
        let _ = writeln!(
            md,
            "| {x} − {y} | {} | {} / {} | {} | {} | {} | {} | {} {u} | [{}, {}] | {} / {} / {} | {} | {} | {} |",
            c.pairs,
            c.finishing.only_a,
            c.finishing.only_b,
            pfmt(c.finishing.p),
            pfmt(p.finishing_holm),
            side_cell(b, p, fin),
            t.n,
            num(t.t.diff, u),
            num(t.t.ci_lo, u),
            num(t.t.ci_hi, u),
            t.a_better,
            t.b_better,
            t.ties,
            pfmt(t.p()),
            pfmt(p.time_holm),
            side_cell(b, p, time),
        );
        notes.extend(c.stalls_in_words(x, y).map(|w| format!("{x} − {y}: {w}.")));
    }
    let _ = writeln!(md);
    for n in notes {
        let _ = writeln!(md, "- {n}");
    }
    let _ = writeln!(md);
}

fn faster_head(b: &Block) -> &'static str {
    match b.measure {
        Measure::Completion => "Faster",
        Measure::Throughput => "Delivers more",
    }
}

/// One chart per scenario: bars per arm when a scenario has one team size,
/// curves against team size when it has several.
pub fn plot_blocks(dir: &Path, blocks: &[&Block], stem: &str, md: &mut String) -> Result<(), LabError> {
    // Blocks of one scenario: "NAME, N robots" share NAME.
    let mut by_scenario: Vec<(String, Vec<&Block>)> = Vec::new();
    for &b in blocks {
        let sc = b.name.split(", ").next().unwrap_or(&b.name).to_string();
        match by_scenario.iter_mut().find(|(s, _)| *s == sc) {
            Some((_, v)) => v.push(b),
            None => by_scenario.push((sc, vec![b])),
        }
    }
    for (sc, blocks) in by_scenario {
        let measure = blocks[0].measure;
        let ylabel = match measure {
            Measure::Completion => "completion time (simulated s)",
            Measure::Throughput => "deliveries per simulated minute",
        };
        let arms = arm_names(&blocks);
        let file = format!("{stem}-{}", slug(&sc));
        let sized: Vec<(f64, &Block)> = blocks
            .iter()
            .filter_map(|b| b.robots.map(|n| (n as f64, *b)))
            .collect();
        let distinct_sizes = {
            let mut s: Vec<u64> = sized.iter().map(|(n, _)| *n as u64).collect();
            s.sort();
            s.dedup();
            s.len()
        };
        if blocks.len() >= 2 && sized.len() == blocks.len() && distinct_sizes == blocks.len() {
            let curves: Vec<Curve> = arms
                .iter()
                .map(|arm| {
                    let pts: Vec<(f64, Summary)> = sized
                        .iter()
                        .filter_map(|(n, b)| b.arms.iter().find(|a| &a.arm == arm).map(|a| (*n, a.summary)))
                        .collect();
                    Curve {
                        name: arm.clone(),
                        xs: pts.iter().map(|p| p.0).collect(),
                        ys: pts.iter().map(|p| p.1).collect(),
                    }
                })
                .collect();
            plot::curve_chart(
                &dir.join(&file),
                &format!(
                    "{sc}: {} against team size (mean, {} CI band)",
                    measure_short(measure),
                    level_pct()
                ),
                &curves,
                None,
                "robots",
                ylabel,
            )?;
        } else {
            let cats: Vec<String> = blocks.iter().map(|b| b.name.clone()).collect();
            let series = bar_series(&arms, &blocks);
            plot::bar_chart(
                &dir.join(&file),
                &format!(
                    "{sc}: {} by strategy (mean, {} CI)",
                    measure_short(measure),
                    level_pct()
                ),
                &cats,
                &series,
                ylabel,
            )?;
        }
        let _ = writeln!(md, "![{sc}]({file}.svg)\n");
    }
    Ok(())
}

fn measure_short(m: Measure) -> &'static str {
    match m {
        Measure::Completion => "completion time",
        Measure::Throughput => "throughput",
    }
}

/// A file-name-safe version of a name.
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}
